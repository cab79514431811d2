#!/usr/bin/python3
"""rostest: an env server with an unknown or missing ~env, or a bad parameter, exits non-zero
with a message naming the problem (and, for the task id, the valid ids)."""
import os
import subprocess
import sys
import unittest

import rostest

VALID = ['Hopper-v3', 'Walker2d-v3', 'HalfCheetah-v3', 'Ant-v3', 'Humanoid-v3', 'HumanoidStandup-v2',
         'InvertedPendulum-v2', 'InvertedDoublePendulum-v2']


_runs = [0]


def run_server(*params):
    # a fresh node name per run: private parameters set with _name:=value stay on the master
    _runs[0] += 1
    exe = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'env_server')
    if not os.path.exists(exe):
        exe = subprocess.check_output(['catkin_find', '--first-only', 'mujoco_env_server', 'env_server'],
                                      text=True).strip()
    p = subprocess.run([exe, '__name:=bad_env_server_%d' % _runs[0]] + list(params), capture_output=True, text=True, timeout=30)
    return p.returncode, p.stdout + p.stderr


class BadConfig(unittest.TestCase):
    def test_unknown_env_lists_valid_ids(self):
        rc, out = run_server('_env:=Hopper-v9')
        self.assertNotEqual(rc, 0)
        self.assertIn("unknown task id 'Hopper-v9'", out)
        for tid in VALID:
            self.assertIn(tid, out)

    def test_missing_env_is_required(self):
        rc, out = run_server()
        self.assertNotEqual(rc, 0)
        self.assertIn('~env is required', out)

    def test_bad_num_envs_and_contact_mode(self):
        rc, out = run_server('_env:=Hopper-v3', '_num_envs:=0')
        self.assertNotEqual(rc, 0)
        self.assertIn('~num_envs must be in [1, 1024]', out)
        rc, out = run_server('_env:=Hopper-v3', '_contact_forces:=sometimes')
        self.assertNotEqual(rc, 0)
        self.assertIn('contact_forces', out)
        self.assertIn("'sometimes'", out)


if __name__ == '__main__':
    rostest.rosrun('mujoco_env_server', 'test_env_server_bad_config', BadConfig, sys.argv)
