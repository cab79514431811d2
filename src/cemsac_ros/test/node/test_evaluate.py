#!/usr/bin/python3
"""rostest: evaluate.launch loads a trained policy from a run's checkpoint, runs it in the env
server, records the env server's topics and prints the returns, which match the bag."""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rostest

from run_helpers import launch, read_bag


class Evaluate(unittest.TestCase):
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


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_evaluate', Evaluate, sys.argv)
