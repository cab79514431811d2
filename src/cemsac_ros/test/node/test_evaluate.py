#!/usr/bin/python3
"""rostest: evaluate.launch loads a trained policy from a run's checkpoint, runs it in the env
server, records the env server's topics and prints the returns, which match the bag."""
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rostest

from run_helpers import launch, read_bag


_runs = [0]


def run_evaluate(*params):
    _runs[0] += 1  # a fresh node name per run: private parameters stay on the master
    p = subprocess.run(['rosrun', 'cemsac_ros', 'cemsac_evaluate', '__name:=bad_evaluate_%d' % _runs[0]] + list(params),
                       capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout + p.stderr


class Evaluate(unittest.TestCase):
    def test_bad_parameters_stop_it_at_start(self):
        # refused before the checkpoint is opened (it need not exist) and before any env server is
        # looked for; before the strict reader, each was ignored and the defaults were used
        ckpt = '_checkpoint:=/nonexistent/run.ckpt'
        for params, expected in [
                ((ckpt, '_episodes:=abc'), "parameter ~episodes is a string ('abc') but must be an integer (the "
                                           "number of deterministic episodes, 1..100000)"),
                ((ckpt, '_episodes:=2.5'), 'parameter ~episodes is a number (2.5) but must be an integer'),
                ((ckpt, '_episodes:=0'), 'parameter ~episodes must be in [1, 100000], got 0'),
                ((ckpt, '_record:=maybe'), "parameter ~record is a string ('maybe') but must be true or false"),
                ((ckpt, '_realtime:=1'), 'parameter ~realtime is an integer (1) but must be true or false'),
                ((ckpt, '_connect_timeout:=soon'), "parameter ~connect_timeout is a string ('soon') but must be a "
                                                   "number"),
                ((ckpt, '_policy:=3'), 'parameter ~policy is an integer (3) but must be a string (mean, elite or '
                                       'actor; actor_stochastic, mean_stochastic: sampled actions)'),
                (('_checkpoint:=5',), 'parameter ~checkpoint is an integer (5) but must be a string'),
                ((ckpt, '_episode:=3'), 'unknown parameter ~episode (did you mean ~episodes?): cemsac_evaluate reads '
                                        '~checkpoint, ~env_server, ~env, ~policy, ~episodes, ~record, '
                                        '~connect_timeout, ~realtime, ~bag, ~transport (see `roslaunch cemsac_ros '
                                        'evaluate.launch --ros-args`)'),
                (('_checkpiont:=/x.ckpt',), 'unknown parameter ~checkpiont (did you mean ~checkpoint?)'),
                ((), 'parameter ~checkpoint is required')]:
            rc, out = run_evaluate(*params)
            self.assertEqual(rc, 1, '%s: %s' % (params, out))
            self.assertIn(expected, out, params)
            self.assertNotIn('terminate called', out, params)
        # the control: good values of every type get as far as the checkpoint
        rc, out = run_evaluate(ckpt, '_episodes:=3', '_record:=false', '_connect_timeout:=1.5', '_policy:=elite',
                               '_env:=InvertedPendulum-v2')
        self.assertEqual(rc, 1, out)
        self.assertIn('checkpoint /nonexistent/run.ckpt cannot be read', out)

    def test_policy_replay_from_a_checkpoint(self):
        work = tempfile.mkdtemp()
        bag = os.path.join(work, 'run.bag')
        train = launch('env:=InvertedPendulum-v2', 'budget:=400', 'seed:=4', 'bag:=' + bag)
        out, _ = train.communicate(timeout=300)
        self.assertEqual(train.returncode, 0, out[-2000:])
        ckpt = os.path.join(work, 'run.ckpt')
        self.assertTrue(os.path.exists(ckpt))

        for policy, slots in (('mean', 1), ('elite', 3), ('actor', 1)):
            eval_bag = os.path.join(work, 'eval_%s.bag' % policy)
            p = subprocess.run(['roslaunch', 'cemsac_ros', 'evaluate.launch', 'checkpoint:=' + ckpt,
                                'env:=InvertedPendulum-v2', 'episodes:=3', 'policy:=' + policy, 'bag:=' + eval_bag,
                                'num_envs:=%d' % slots],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
            printed = [float(r) for r in re.findall(r'episode \d+: return (-?[\d.]+)', p.stdout)]
            self.assertEqual(len(printed), 3, p.stdout)
            self.assertIn('mean return', p.stdout)
            b = read_bag(eval_bag)
            episodes = b['/env/episode']
            self.assertEqual(len(episodes), 3)
            # with several slots the episodes end in any order
            self.assertEqual(sorted(round(e.return_, 3) for e in episodes), sorted(printed))
            self.assertEqual(len(b['/env/state']), sum(e.length for e in episodes))

        # a checkpoint of another task is refused with the reason
        p = subprocess.run(['roslaunch', 'cemsac_ros', 'evaluate.launch', 'checkpoint:=' + ckpt,
                            'env:=InvertedDoublePendulum-v2', 'episodes:=1'], capture_output=True, text=True,
                           timeout=120)
        self.assertIn('the checkpoint is of InvertedPendulum-v2', p.stdout + p.stderr)
        shutil.rmtree(work)

    def test_kept_checkpoints_are_policies_along_the_run(self):
        work = tempfile.mkdtemp()
        bag = os.path.join(work, 'run.bag')
        train = launch('env:=InvertedPendulum-v2', 'budget:=600', 'seed:=5', 'bag:=' + bag,
                       'keep_checkpoint_every:=200')
        out, _ = train.communicate(timeout=300)
        self.assertEqual(train.returncode, 0, out[-2000:])
        kept = sorted(glob.glob(os.path.join(work, 'run.policies', 'steps_*.ckpt')))
        steps = [int(os.path.basename(k)[6:13]) for k in kept]
        # one per multiple of 200 counted steps: the first generation end at or past it
        self.assertGreaterEqual(len(kept), 2, out[-2000:])
        self.assertEqual(len(set(s // 200 for s in steps)), len(steps), steps)
        self.assertTrue(all(s >= 200 for s in steps), steps)
        # a kept one is a policy: evaluate.launch runs it
        p = subprocess.run(['roslaunch', 'cemsac_ros', 'evaluate.launch', 'checkpoint:=' + kept[0],
                            'env:=InvertedPendulum-v2', 'episodes:=2', 'record:=false'],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stdout[-2000:] + p.stderr[-2000:])
        self.assertIn('%d steps) for 2 deterministic episodes' % steps[0], p.stdout)
        # (resuming one is refused: test_run_files)
        # a fresh run at the same bag names them among the earlier run's files
        # (roslaunch's own exit status is 0 when a required node fails; the message is the check)
        r = launch('env:=InvertedPendulum-v2', 'budget:=200', 'seed:=5', 'bag:=' + bag)
        out, _ = r.communicate(timeout=300)
        self.assertIn('run.policies (%d kept checkpoints)' % len(kept), out)
        shutil.rmtree(work)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_evaluate', Evaluate, sys.argv)
