#!/usr/bin/python3
"""rostest: a run killed with SIGKILL leaves a bag (readable, after `rosbag reindex` at worst)
with every generation completed before the kill; resume:=true continues where the checkpoint
stopped, and the final bag holds the whole run once. A run stopped with SIGINT exits 0 with its
bag closed and its checkpoint written, and resumes as well."""
import os
import shutil
import signal
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from run_helpers import Collector, launch, pid_of, read_bag, stop

# short_runs.yaml: the run as short as before reference_code finished its last generation (CI time)
ARGS = ['env:=InvertedPendulum-v2', 'budget:=6000', 'seed:=5', 'num_envs:=2',
        'config:=' + os.path.join(os.path.dirname(os.path.abspath(__file__)), 'short_runs.yaml')]


def check_whole_run(test, bag, budget):
    curve = bag['/cemsac/learning_curve']
    test.assertEqual([m.generation for m in curve], list(range(len(curve))), 'each generation exactly once')
    steps = [m.total_steps for m in curve]
    test.assertEqual(steps, sorted(set(steps)))
    test.assertGreaterEqual(steps[-1], budget)
    fit = bag['/cemsac/fitness']
    gens = [m.generation for m in fit]
    test.assertEqual(gens, sorted(gens))
    test.assertEqual(set(gens), set(range(len(curve))))
    # the indices of each generation appear once: no generation was recorded twice
    for g in set(gens):
        idx = [m.index for m in fit if m.generation == g]
        test.assertEqual(len(idx), len(set(idx)), 'generation %d recorded twice' % g)
    test.assertEqual(len(bag['/cemsac/config']), 1)
    test.assertTrue(bag['/cemsac/run_end'][-1].finished)


class Resume(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp()
        self.bag = os.path.join(self.work, 'run.bag')
        self.ckpt = os.path.join(self.work, 'run.ckpt')

    def tearDown(self):
        shutil.rmtree(self.work, ignore_errors=True)

    def run_until_generations(self, collector, n, extra=()):
        proc = launch(*(ARGS + ['bag:=' + self.bag] + list(extra)), log=open(os.path.join(self.work, 'log'), 'a'))
        ok = collector.wait_for(lambda c: len(c.curve) >= n, 300)
        self.assertTrue(ok, 'the run did not reach %d generations' % n)
        # the checkpoint of that generation is written right after its curve point
        time.sleep(0.5)
        return proc

    def test_sigkill_then_resume(self):
        rospy.init_node('test_resume', anonymous=True)
        collector = Collector()
        proc = self.run_until_generations(collector, 2)
        # the process the trainer runs in: with train.launch's default transport (nodelet), the
        # nodelet manager that holds it and the env server
        pid = pid_of('cemsac_nodelet_manager __name:=cemsac_manager', proc)
        self.assertIsNotNone(pid)
        self.assertIsNone(proc.poll(), 'the run ended before it could be killed')
        os.kill(pid, signal.SIGKILL)
        stop(proc)
        self.assertTrue(os.path.exists(self.ckpt))
        before = read_bag(self.bag)
        done = [m.generation for m in before['/cemsac/learning_curve']]
        self.assertGreaterEqual(len(done), 2)
        self.assertEqual(done, list(range(len(done))))
        self.assertNotIn('/cemsac/run_end', before)

        resumed = launch(*(ARGS + ['bag:=' + self.bag, 'resume:=true']))
        out, _ = resumed.communicate(timeout=600)
        self.assertEqual(resumed.returncode, 0, out[-3000:])
        self.assertIn('resuming', out)
        after = read_bag(self.bag)
        check_whole_run(self, after, 6000)
        self.assertTrue(os.path.exists(self.bag + '.before-resume'))

    def test_sigint_stops_cleanly_then_resume(self):
        rospy.init_node('test_resume', anonymous=True)
        collector = Collector()
        proc = self.run_until_generations(collector, 1)
        rc = stop(proc, signal.SIGINT)
        self.assertEqual(rc, 0)
        bag = read_bag(self.bag)  # readable as is: closed cleanly
        end = bag['/cemsac/run_end']
        self.assertEqual((end[-1].finished, end[-1].reason), (False, 'interrupted'))
        self.assertTrue(os.path.exists(self.ckpt))
        resumed = launch(*(ARGS + ['bag:=' + self.bag, 'resume:=true']))
        out, _ = resumed.communicate(timeout=600)
        self.assertEqual(resumed.returncode, 0, out[-3000:])
        check_whole_run(self, read_bag(self.bag), 6000)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_resume', Resume, sys.argv)
