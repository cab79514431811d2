#!/usr/bin/python3
"""rostest: if the env server dies mid-run, the trainer waits for it, repeats the interrupted
episode and finishes the run; if it does not come back within env_timeout, the trainer exits
non-zero with a message that says so."""
import os
import shutil
import signal
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from run_helpers import Collector, node, pid_of, read_bag, stop

SERVER = ['__name:=env', '_env:=InvertedPendulum-v2', '_num_envs:=2']


def trainer(bag, *extra):
    # budget_rule, late_trigger: as short as before reference_code finished its last generation
    return node('cemsac_ros', 'cemsac_trainer', '_env_server:=/env', '_budget:=1500', '_seed:=3',
                '_budget_rule:=cut_generation', '_late_trigger:=never', '_bag:=' + bag, *extra)


class EnvDeath(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.work, ignore_errors=True)

    def test_server_restarts_and_the_run_goes_on(self):
        rospy.init_node('test_env_death', anonymous=True)
        collector = Collector()
        server = node('mujoco_env_server', 'env_server', *SERVER)
        bag = os.path.join(self.work, 'run.bag')
        t = trainer(bag, '_env_timeout:=60')
        self.assertTrue(collector.wait_for(lambda c: len(c.fitness) >= 3, 120))
        os.kill(pid_of('env_server __name:=env', server), signal.SIGKILL)
        stop(server)
        time.sleep(2.0)
        server = node('mujoco_env_server', 'env_server', *SERVER)
        out, _ = t.communicate(timeout=600)
        stop(server)
        self.assertEqual(t.returncode, 0, out[-3000:])
        self.assertIn('is back; repeating the interrupted episode', out)
        b = read_bag(bag)
        self.assertTrue(b['/cemsac/run_end'][-1].finished)
        counted = sum(m.length for m in b['/cemsac/episode'] if m.kind in ('cem', 'rl_train', 'rl_score'))
        self.assertEqual(counted, b['/cemsac/learning_curve'][-1].total_steps)

    def test_server_gone_for_good_is_a_clear_error(self):
        rospy.init_node('test_env_death', anonymous=True)
        collector = Collector()
        server = node('mujoco_env_server', 'env_server', *SERVER)
        bag = os.path.join(self.work, 'gone.bag')
        t = trainer(bag, '_env_timeout:=3')
        self.assertTrue(collector.wait_for(lambda c: len(c.fitness) >= 1, 120))
        os.kill(pid_of('env_server __name:=env', server), signal.SIGKILL)
        stop(server)
        start = time.time()
        out, _ = t.communicate(timeout=120)
        self.assertNotEqual(t.returncode, 0)
        self.assertIn('did not come back within 3 s', out)
        self.assertLess(time.time() - start, 60)
        b = read_bag(bag)
        self.assertFalse(b['/cemsac/run_end'][-1].finished)
        self.assertTrue(b['/cemsac/run_end'][-1].reason.startswith('error:'))


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_env_death', EnvDeath, sys.argv)
