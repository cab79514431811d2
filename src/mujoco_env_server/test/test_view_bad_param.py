#!/usr/bin/python3
"""rostest: the env server's view parameters are checked strictly: ~view_slot must be an integer
slot of the server (or -1), ~view_rate a finite number >= 0; a wrong one stops the node with a
message naming the parameter. A good one (the control) starts the server. state_view, which
replays recorded states with the same view, reads its parameters with the same strict reader:
a wrong type, a negative slot or an unknown key stops it with the same wording."""
import os
import signal
import subprocess
import sys
import unittest

import rostest

_runs = [0]


def exe(name):
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), name)
    if not os.path.exists(path):
        path = subprocess.check_output(['catkin_find', '--first-only', 'mujoco_env_server', name], text=True).strip()
    return path


def run_node(name, *params, wait=30):
    """Runs a node with fresh private parameters; returns (rc or None if still running, output)."""
    _runs[0] += 1
    p = subprocess.Popen([exe(name), '__name:=view_param_%d' % _runs[0], '_env:=Hopper-v3'] + list(params),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = p.communicate(timeout=wait)
        return p.returncode, out
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)  # a clean shutdown flushes the node's output
        out, _ = p.communicate(timeout=10)
        return None, out


def run_server(*params, wait=30):
    return run_node('env_server', *params, wait=wait)


class ViewParams(unittest.TestCase):
    def assertStopped(self, rc, out, expected):
        self.assertIsNotNone(rc, out)
        self.assertEqual(rc, 1, out)
        self.assertIn(expected, out)

    def test_view_slot_of_the_wrong_type(self):
        for value, expected in [('zero', "parameter ~view_slot is a string ('zero') but must be an integer"),
                                ('0.5', 'parameter ~view_slot is a number (0.5) but must be an integer'),
                                ('true', 'parameter ~view_slot is a boolean (true) but must be an integer')]:
            rc, out = run_server('_view_slot:=%s' % value)
            self.assertStopped(rc, out, expected)
            self.assertIn('for example _view_slot:=0', out, value)

    def test_view_slot_out_of_range(self):
        rc, out = run_server('_view_slot:=3')
        self.assertStopped(rc, out, 'parameter ~view_slot must be in [-1, 0], got 3 (-1 = no view; this server has '
                                    '1 slot(s))')

    def test_view_rate(self):
        rc, out = run_server('_view_slot:=0', '_view_rate:=fast')
        self.assertStopped(rc, out, "parameter ~view_rate is a string ('fast') but must be a number (TF messages "
                                    "per second at most")
        rc, out = run_server('_view_slot:=0', '_view_rate:=-5')
        self.assertStopped(rc, out, 'parameter ~view_rate must be a finite number >= 0, got -5')

    def test_unknown_view_parameter(self):
        rc, out = run_server('_view_slott:=0')
        self.assertStopped(rc, out, 'unknown parameter ~view_slott (did you mean ~view_slot?)')

    def test_good_values_start_the_server(self):
        # control: the same command with good values serves (still running after 5 s, says so)
        rc, out = run_server('_view_slot:=0', '_view_rate:=30', wait=5)
        self.assertIsNone(rc, out)
        self.assertIn('publishing slot 0 to rviz', out)

    def test_state_view_parameters(self):
        # before the strict reader: each of these was ignored, and state_view showed slot 0
        rc, out = run_node('state_view', '_slot:=first')
        self.assertStopped(rc, out, "parameter ~slot is a string ('first') but must be an integer (the env slot")
        rc, out = run_node('state_view', '_slot:=-1')
        self.assertStopped(rc, out, 'parameter ~slot must be >= 0, got -1')
        rc, out = run_node('state_view', '_state_topic:=5')
        self.assertStopped(rc, out, 'parameter ~state_topic is an integer (5) but must be a string')
        rc, out = run_node('state_view', '_slott:=1')
        self.assertStopped(rc, out, 'unknown parameter ~slott (did you mean ~slot?): state_view reads ~env, ~bag, '
                                    '~state_topic, ~slot, ~world_frame (see `roslaunch cemsac_ros replay.launch '
                                    '--ros-args`)')
        # control: good values of every type keep it running (waiting for rviz)
        rc, out = run_node('state_view', '_slot:=1', '_state_topic:=/env/state', '_world_frame:=map', wait=5)
        self.assertIsNone(rc, out)


if __name__ == '__main__':
    rostest.rosrun('mujoco_env_server', 'test_view_bad_param', ViewParams, sys.argv)
