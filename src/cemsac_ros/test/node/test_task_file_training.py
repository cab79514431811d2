#!/usr/bin/python3
"""rostest: a robot of one's own, from a task file, trained with `roslaunch cemsac_ros
train.launch env:=TASK_FILE` (the README's example, on a CI budget) and replayed with
evaluate.launch.

The robot is WheeledCart-v0 (mujoco_env_server's models/examples/wheeled_cart.yaml, a planar
two-wheeled cart paid for driving forward). A random policy scores about 110 on it (110.0, the
mean of 5 episodes of uniform random torques, test_task_file.cpp, which also measures full
torque on both wheels at 514); CEM-SAC with config/examples/wheeled_cart.yaml reaches 413 at
12,500 steps on this project's 2-core VM (471 at 18,750, 492 at 25,000). The threshold, 350,
is three times the random return: the run must have learned to drive.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import rostest

from run_helpers import launch, read_bag

PKG_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(PKG_DIR, 'config', 'examples', 'wheeled_cart.yaml')
CART = os.path.join(subprocess.check_output(['rospack', 'find', 'mujoco_env_server'], text=True).strip(),
                    'models', 'examples', 'wheeled_cart.yaml')

BUDGET = 12500
RANDOM_RETURN = 110.0   # measured: uniform random torques, mean of 5 episodes
LEARNED_ABOVE = 350.0   # the last evaluation's mean return must exceed this


class TaskFileTraining(unittest.TestCase):
    def test_cem_sac_learns_the_example_robot(self):
        work = tempfile.mkdtemp()
        try:
            bag = os.path.join(work, 'cart.bag')
            t0 = time.time()
            proc = launch('env:=' + CART, 'algo:=cem_sac', 'budget:=%d' % BUDGET, 'config:=' + CONFIG,
                          'bag:=' + bag)
            out, _ = proc.communicate(timeout=360)
            wall = time.time() - t0
            self.assertEqual(proc.returncode, 0, out[-3000:])
            self.assertIn('budget reached', out)
            runs = read_bag(bag)
            config = runs['/cemsac/config'][0]
            # the task's id is the task file's, taken from the server
            self.assertEqual((config.env_id, config.algo), ('WheeledCart-v0', 'cem_sac'))
            values = dict(zip(config.keys, config.values))
            self.assertEqual(values['hidden'], '[64, 64]')
            curve = [(c.total_steps, c.return_mean) for c in runs['/cemsac/learning_curve']]
            print('CEM-SAC on WheeledCart-v0: %s; %.0f s wall' % (', '.join('%d: %.1f' % c for c in curve), wall))
            self.assertGreaterEqual(curve[-1][0], BUDGET)
            self.assertGreater(curve[-1][1], LEARNED_ABOVE)
            self.assertGreater(LEARNED_ABOVE, 3 * RANDOM_RETURN)
            self.assertTrue(runs['/cemsac/run_end'][0].finished)

            # the policy replayed from the run's checkpoint, with the task file given again
            eval_bag = os.path.join(work, 'eval.bag')
            p = subprocess.run(['roslaunch', 'cemsac_ros', 'evaluate.launch', 'checkpoint:=' + bag[:-4] + '.ckpt',
                                'env:=' + CART, 'episodes:=2', 'bag:=' + eval_bag],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
            returns = [float(r) for r in re.findall(r'episode \d+: return (-?[\d.]+)', p.stdout)]
            self.assertEqual(len(returns), 2, p.stdout)
            self.assertGreater(min(returns), LEARNED_ABOVE)
            episodes = read_bag(eval_bag)['/env/episode']
            self.assertEqual([e.length for e in episodes], [250, 250])  # the task file's limit
        finally:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_task_file_training', TaskFileTraining, sys.argv)
