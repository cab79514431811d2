#!/usr/bin/python3
"""rostest: rviz started by view.launch with its saved config, under a private Xvfb, shows the
robot that an env server publishes with ~view_slot: a screenshot is not blank and holds the
Hopper's colour, where a screenshot of the same rviz before the env server started does not.
CEMSAC_RVIZ_SCREENSHOT=PATH also saves the screenshot (for docs/viewer.md)."""
import os
import subprocess
import sys
import time
import unittest

import numpy as np
import rosgraph
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from xvfb_helper import Xvfb, model_coloured  # noqa: E402

from cemsac_msgs.srv import Reset, Step  # noqa: E402


def node_running(name):
    try:
        return name in rosgraph.Master('/test').getSystemState().__str__()
    except Exception:
        return False


def stop(proc):
    if proc and proc.poll() is None:
        proc.terminate()  # SIGTERM to roslaunch / the node, by pid
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


class RvizView(unittest.TestCase):
    def setUp(self):
        self.x = Xvfb()
        self.procs = []

    def tearDown(self):
        for p in reversed(self.procs):
            stop(p)
        self.x.stop()

    def wait_for_rviz(self):
        end = time.time() + 60
        while time.time() < end:
            out = subprocess.run(['xwininfo', '-display', self.x.display, '-root', '-tree'],
                                 capture_output=True, text=True).stdout
            if 'RViz' in out or 'rviz' in out:
                return
            time.sleep(0.5)
        self.fail('no rviz window appeared within 60 s')

    def test_rviz_shows_the_robot(self):
        rviz = subprocess.Popen(['roslaunch', 'cemsac_ros', 'view.launch', 'env:=Hopper-v3'], env=self.x.env(),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.procs.append(rviz)
        self.wait_for_rviz()
        time.sleep(8)  # the first frames of a software renderer
        before = self.x.screenshot()
        self.assertIsNone(rviz.poll(), 'rviz exited')

        server = subprocess.Popen(['rosrun', 'mujoco_env_server', 'env_server', '__name:=env', '_env:=Hopper-v3',
                                   '_view_slot:=0'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.procs.append(server)
        rospy.wait_for_service('/env/reset', timeout=30)
        reset = rospy.ServiceProxy('/env/reset', Reset, persistent=True)
        step = rospy.ServiceProxy('/env/step', Step, persistent=True)
        reset(0, 0)
        # a few seconds of motion (zero action, real time), so rviz has TF to place the markers with
        end = time.time() + 10
        while time.time() < end:
            r = step(0, [0.0, 0.0, 0.0])
            if not r.success or r.terminated or r.truncated:
                reset(0, 0)
            time.sleep(0.008)
        after = self.x.screenshot(os.environ.get('CEMSAC_RVIZ_SCREENSHOT') or None)
        self.assertIsNone(rviz.poll(), 'rviz exited')

        # not blank: rviz drew a scene (background, grid, floor, robot), not one flat colour
        self.assertGreater(after.std(), 10.0)
        self.assertGreater(len(np.unique(after.reshape(-1, 3), axis=0)), 50)
        # the model: the Hopper's colour (0.8 0.6 0.4), lit, is on the screen now and was not before
        n_before, n_after = model_coloured(before), model_coloured(after)
        print('model-coloured pixels: before the env server %d, after %d' % (n_before, n_after))
        self.assertLess(n_before, 200)
        self.assertGreater(n_after, n_before + 1000)


if __name__ == '__main__':
    rospy.init_node('test_rviz_view')
    rostest.rosrun('cemsac_ros', 'test_rviz_view', RvizView, sys.argv)
