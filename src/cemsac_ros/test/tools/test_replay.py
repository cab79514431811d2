#!/usr/bin/python3
"""rostest: replay a generated run bag through replay.launch and watch the topics and the PNG.

Runs `roslaunch cemsac_ros replay.launch bag:=...` on the test's master and checks that
  - /cemsac/config, /cemsac/fitness, /cemsac/learning_curve and /cemsac/run_end are
    re-published with the bag's messages (count, order, values),
  - the launch ends by itself when the bag has played (the player is required), exit code 0,
  - live_plot has written the PNG (expected size, not blank, the run's colour) and logged
    that it drew every learning-curve point and fitness value;
  - the same for a bag recorded with other message definitions (other md5sums) than the
    built cemsac_msgs: live_plot decodes them with the bag's definitions.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tools_testlib as lib  # noqa: E402

PKG = 'cemsac_ros'
LAUNCH_TIMEOUT = 90.0


class ReplayTest(unittest.TestCase):

    def setUp(self):
        from cemsac_analysis.testing import write_run_bag
        self.dir = tempfile.mkdtemp(prefix='cemsac_replay_')
        # 15 generations of CEM-SAC over 20000 steps, spanning about 1 s of bag time
        self.info = write_run_bag(os.path.join(self.dir, 'run.bag'), algo='cem_sac',
                                  env_id='Hopper-v3', seed=5, budget=20000, num_points=15,
                                  population=6, steps_per_second=20000.0)
        self.png = os.path.join(self.dir, 'out', 'replay.png')
        self.lock = threading.Lock()
        self.got = {'config': [], 'fitness': [], 'curve': [], 'end': []}

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def _cb(self, key):
        def cb(msg):
            with self.lock:
                self.got[key].append(msg)
        return cb

    def _replay(self, bag, typed=True):
        """Run replay.launch on bag; returns (messages received per topic, launch log)."""
        import rospy as rp
        from cemsac_msgs.msg import Fitness, LearningCurve, RunConfig, RunEnd
        types = {'config': RunConfig, 'fitness': Fitness, 'curve': LearningCurve,
                 'end': RunEnd}
        topics = {'config': '/cemsac/config', 'fitness': '/cemsac/fitness',
                  'curve': '/cemsac/learning_curve', 'end': '/cemsac/run_end'}
        subs = [rp.Subscriber(topics[k], types[k] if typed else rp.AnyMsg, self._cb(k),
                              queue_size=1000) for k in topics]
        log_path = os.path.join(self.dir, 'roslaunch.log')
        cmd = ['roslaunch', PKG, 'replay.launch', 'bag:=' + bag, 'output:=' + self.png,
               'rate:=2.0', 'period:=0.3', 'play_args:=-q']
        with open(log_path, 'w') as log:
            proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                    env=lib.tool_env())
            try:
                rc = proc.wait(timeout=LAUNCH_TIMEOUT)
            except subprocess.TimeoutExpired:
                proc.terminate()
                proc.wait(timeout=30)
                rc = None
        log_text = open(log_path).read()
        self.assertIsNotNone(rc, 'replay.launch did not end within %.0f s:\n%s'
                             % (LAUNCH_TIMEOUT, log_text))
        self.assertEqual(rc, 0, log_text)
        deadline = time.time() + 5.0
        while time.time() < deadline:
            with self.lock:
                if len(self.got['curve']) >= len(self.info['steps']) and self.got['end']:
                    break
            time.sleep(0.1)
        for sub in subs:
            sub.unregister()
        with self.lock:
            return {k: list(v) for k, v in self.got.items()}, log_text

    def assertPlotted(self, log_text):
        """live_plot wrote the PNG, the last time with every message."""
        self.assertTrue(os.path.isfile(self.png), log_text)
        w, h, nonwhite, distinct = lib.png_stats(self.png)
        self.assertEqual((w, h), (800, 500))
        self.assertGreater(nonwhite, 0.02)
        self.assertGreater(distinct, 50)
        self.assertGreater(lib.colour_pixels(self.png, '#d62728'), 50)   # CEM-SAC's colour
        self.assertEqual(os.listdir(os.path.dirname(self.png)), ['replay.png'])
        self.assertIn('live_plot: wrote %s (%d learning-curve points, %d fitness values)'
                      % (self.png, len(self.info['steps']), self.info['num_fitness']),
                      log_text)
        self.assertNotIn('cannot use', log_text)

    def test_replay_launch(self):
        got, log_text = self._replay(self.info['path'])
        # every message of the bag was re-published, in order, with its values
        self.assertEqual(len(got['config']), 1)
        self.assertEqual(got['config'][0].run_id, self.info['run_id'])
        self.assertEqual([m.total_steps for m in got['curve']], self.info['steps'], log_text)
        self.assertEqual([m.return_mean for m in got['curve']], self.info['returns'])
        self.assertEqual(len(got['fitness']), self.info['num_fitness'])
        self.assertEqual(len(got['end']), 1)
        self.assertTrue(got['end'][0].finished)
        self.assertPlotted(log_text)

    def test_replay_bag_of_another_msgs_version(self):
        # the bag's LearningCurve, TrainerStatus, EpisodeSummary and RunConfig definitions
        # differ from the built ones (other md5sums): the replay must still run through
        from cemsac_analysis.testing import other_version_definitions, rewrite_bag
        bag = rewrite_bag(self.info['path'], os.path.join(self.dir, 'other.bag'),
                          other_version_definitions())
        got, log_text = self._replay(bag, typed=False)
        self.assertEqual(len(got['curve']), len(self.info['steps']), log_text)
        self.assertEqual(len(got['fitness']), self.info['num_fitness'])
        self.assertPlotted(log_text)


if __name__ == '__main__':
    rospy.init_node('test_replay', anonymous=True)
    rostest.rosrun(PKG, 'replay', ReplayTest)
