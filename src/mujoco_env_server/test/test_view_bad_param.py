#!/usr/bin/python3
"""rostest: the env server's view parameters are checked strictly: ~view_slot must be an integer
slot of the server (or -1), ~view_rate a finite number >= 0; a wrong one stops the node with a
message naming the parameter. A good one (the control) starts the server."""
import os
import signal
import subprocess
import sys
import unittest

import rostest

_runs = [0]


def server_exe():
    exe = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'env_server')
    if not os.path.exists(exe):
        exe = subprocess.check_output(['catkin_find', '--first-only', 'mujoco_env_server', 'env_server'],
                                      text=True).strip()
    return exe


def run_server(*params, wait=30):
    """Runs a server with fresh private parameters; returns (rc or None if still running, output)."""
    _runs[0] += 1
    p = subprocess.Popen([server_exe(), '__name:=view_param_%d' % _runs[0], '_env:=Hopper-v3'] + list(params),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = p.communicate(timeout=wait)
        return p.returncode, out
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)  # a clean shutdown flushes the node's output
        out, _ = p.communicate(timeout=10)
        return None, out


class ViewParams(unittest.TestCase):
    def test_view_slot_of_the_wrong_type(self):
        for value in ['zero', '0.5', 'true']:
            rc, out = run_server('_view_slot:=%s' % value)
            self.assertNotEqual(rc, 0, value)
            self.assertIsNotNone(rc, value)
            self.assertIn('~view_slot must be an integer', out, value)

    def test_view_slot_out_of_range(self):
        rc, out = run_server('_view_slot:=3')
        self.assertIsNotNone(rc)
        self.assertNotEqual(rc, 0)
        self.assertIn('~view_slot is 3 but this server has 1 slot(s)', out)

    def test_view_rate(self):
        rc, out = run_server('_view_slot:=0', '_view_rate:=fast')
        self.assertIsNotNone(rc)
        self.assertNotEqual(rc, 0)
        self.assertIn('~view_rate must be a number', out)
        rc, out = run_server('_view_slot:=0', '_view_rate:=-5')
        self.assertIsNotNone(rc)
        self.assertIn('~view_rate must be a finite number >= 0', out)

    def test_good_values_start_the_server(self):
        # control: the same command with good values serves (still running after 5 s, says so)
        rc, out = run_server('_view_slot:=0', '_view_rate:=30', wait=5)
        self.assertIsNone(rc, out)
        self.assertIn('publishing slot 0 to rviz', out)


if __name__ == '__main__':
    rostest.rosrun('mujoco_env_server', 'test_view_bad_param', ViewParams, sys.argv)
