#!/usr/bin/python3
"""rostest: `roslaunch cemsac_ros train.launch` on a small budget, in the default profile
(reference_code: no profile:= given), ends by itself with exit 0, publishes fitness,
learning-curve and status messages, and leaves a self-describing bag holding exactly what was
published."""
import os
import shutil
import sys
import tempfile
import unittest

import rospy
import rostest
import yaml

from run_helpers import Collector, launch, read_bag


def cpuinfo():
    """(`cpu family`, set of flags) of the first CPU in /proc/cpuinfo; -1 for no family."""
    family, flags = -1, set()
    with open('/proc/cpuinfo') as f:
        for line in f:
            if line.startswith('cpu family') and family == -1:
                family = int(line.split(':')[1])
            elif line.startswith('flags') and not flags:
                flags = set(line.split(':')[1].split())
    return family, flags


class TrainLaunch(unittest.TestCase):
    def test_short_cem_sac_run(self):
        rospy.init_node('test_train_launch', anonymous=True)
        collector = Collector()
        work = tempfile.mkdtemp()
        bag_path = os.path.join(work, 'run.bag')
        proc = launch('env:=InvertedPendulum-v2', 'budget:=1200', 'seed:=2', 'num_envs:=3', 'bag:=' + bag_path)
        out, _ = proc.communicate(timeout=600)
        self.assertEqual(proc.returncode, 0, out[-3000:])
        self.assertIn('process has finished cleanly', out)
        self.assertIn('budget reached', out)
        self.assertIn('learning curve of', out)
        self.assertIn(bag_path, out)
        self.assertTrue(collector.wait_for(lambda c: c.curve, 10))

        # topics
        with collector.lock:
            fitness, curve, status = list(collector.fitness), list(collector.curve), list(collector.status)
        self.assertGreater(len(fitness), 10)
        origins = {m.origin for m in fitness}
        self.assertTrue({'cem', 'rl'} <= origins, origins)
        steps = [m.total_steps for m in fitness]
        self.assertEqual(steps, sorted(steps))
        self.assertTrue(all(m.episode_length > 0 for m in fitness))
        self.assertGreater(len(curve), 1)
        for m in curve:
            self.assertEqual(m.num_episodes, 10)
            self.assertLessEqual(m.return_min, m.return_mean)
            self.assertLessEqual(m.return_mean, m.return_max)
        # a subscriber that connects after the trainer's first messages misses them (the first
        # generations of this task take milliseconds): what arrived is contiguous from there on
        first = curve[0].generation
        self.assertEqual([m.generation for m in curve], list(range(first, first + len(curve))))
        self.assertGreaterEqual(curve[-1].total_steps, 1200)
        self.assertTrue(status)
        self.assertEqual(status[-1].budget, 1200)
        self.assertEqual(status[-1].algo, 'cem_sac')

        # the bag: config first, then what was published, then the end marker
        self.assertTrue(os.path.exists(bag_path))
        self.assertTrue(os.path.exists(os.path.join(work, 'run.ckpt')))
        bag = read_bag(bag_path)
        config = bag['/cemsac/config']
        self.assertEqual(len(config), 1)
        self.assertEqual((config[0].env_id, config[0].algo, config[0].profile, config[0].budget, config[0].seed),
                         ('InvertedPendulum-v2', 'cem_sac', 'reference_code', 1200, 2))
        values = dict(zip(config[0].keys, config[0].values))
        # the reference_code profile's values (the paper profile: 0.05, beat_cem, no warm-up)
        self.assertEqual(values['alpha'], '0.2')
        self.assertEqual(values['env_slots'], '3')
        # the bag names the backend `auto` resolved to on this machine, and the CPU that decided
        self.assertEqual(values['gemm_backend'], 'auto')
        # (oneDNN on its AVX-512 ISAs: docs/training.md's backend table)
        isa = values['onednn_isa']
        self.assertEqual(values['gemm_backend_resolved'], 'onednn' if isa.startswith('avx512') else 'openblas')
        family, flags = cpuinfo()
        self.assertEqual(int(values['cpu_family']), family)
        # the CPU named by its AVX-512 flags, not by its family alone (25 came with and without)
        self.assertEqual(values['avx512f'], 'true' if 'avx512f' in flags else 'false')
        self.assertEqual(values['avx512_bf16'], 'true' if 'avx512_bf16' in flags else 'false')
        resolved = yaml.safe_load(config[0].yaml)
        self.assertEqual(resolved['stop_rule'], 'blocks')
        self.assertEqual(resolved['warmup_steps'], 10000)
        self.assertEqual(resolved['budget'], 1200)
        self.assertEqual(resolved['env_id'], 'InvertedPendulum-v2')
        # the bag holds everything that was published, from the first message on; the live
        # messages are its tail (see above)
        bag_fitness = [(m.generation, m.index, m.fitness) for m in bag['/cemsac/fitness']]
        live_fitness = [(m.generation, m.index, m.fitness) for m in fitness]
        self.assertEqual(bag_fitness[len(bag_fitness) - len(live_fitness):], live_fitness)
        bag_curve = bag['/cemsac/learning_curve']
        self.assertEqual([m.generation for m in bag_curve], list(range(len(bag_curve))))
        self.assertEqual([(m.total_steps, m.return_mean) for m in bag_curve[len(bag_curve) - len(curve):]],
                         [(m.total_steps, m.return_mean) for m in curve])
        kinds = {m.kind for m in bag['/cemsac/episode']}
        self.assertTrue({'warmup', 'cem', 'rl_train', 'rl_score', 'eval'} <= kinds, kinds)
        # the 10k random warm-up steps ran first and are not counted
        warmup = [m for m in bag['/cemsac/episode'] if m.kind == 'warmup']
        self.assertGreaterEqual(sum(m.length for m in warmup), 10000)
        counted = sum(m.length for m in bag['/cemsac/episode'] if m.kind in ('cem', 'rl_train', 'rl_score'))
        self.assertEqual(counted, curve[-1].total_steps)
        end = bag['/cemsac/run_end']
        self.assertEqual(len(end), 1)
        self.assertTrue(end[0].finished)
        self.assertEqual(end[0].reason, 'budget_reached')
        shutil.rmtree(work)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_train_launch', TrainLaunch, sys.argv)
