#!/usr/bin/python3
"""rostest: the trainer refuses a bad configuration at start with a message that names the
parameter and the allowed values, and exits non-zero; likewise without an env server. The YAML
files in config/ hold exactly the compiled defaults."""
import glob
import os
import subprocess
import sys
import time
import unittest

import rospkg
import rostest
import yaml

from run_helpers import node, stop

_runs = [0]


def run_trainer(*params, timeout=60):
    _runs[0] += 1  # a fresh node name per run: private parameters stay on the master
    p = subprocess.run(['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=bad_trainer_%d' % _runs[0],
                        '_env_server:=/env', '_env_timeout:=20'] + list(params),
                       capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


class BadConfig(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = node('mujoco_env_server', 'env_server', '__name:=env', '_env:=InvertedPendulum-v2')

    @classmethod
    def tearDownClass(cls):
        stop(cls.server)

    def test_out_of_range_value_names_parameter_and_range(self):
        rc, out = run_trainer('_alpha:=-1.0')
        self.assertEqual(rc, 1, out)
        self.assertIn("'alpha' = -1", out)
        self.assertIn('[1e-09, ', out)

    def test_wrong_type_and_unknown_choice(self):
        rc, out = run_trainer('_budget:=lots')
        self.assertEqual(rc, 1, out)
        self.assertIn('~budget', out)
        rc, out = run_trainer('_stop_rule:=sometimes')
        self.assertEqual(rc, 1, out)
        self.assertIn("'stop_rule'", out)
        self.assertIn('beat_cem, blocks', out)
        rc, out = run_trainer('_algo:=ppo')
        self.assertEqual(rc, 1, out)
        self.assertIn('cem_sac, sac, cem, cem_td3', out)

    def test_a_configuration_the_machine_cannot_hold_is_refused_with_the_figures(self):
        # before: std::bad_alloc naming no parameter (or 3 GB allocated, then bad_alloc)
        rc, out = run_trainer('_replay_capacity:=2147483647', '_algo:=sac')
        self.assertEqual(rc, 1, out)
        self.assertIn('this configuration needs about', out)
        self.assertIn('the replay buffer', out)
        self.assertIn('replay_capacity 2147483647', out)
        self.assertIn('available: lower replay_capacity', out)
        self.assertNotIn('bad_alloc', out)
        # a list cannot be given as _hidden:= (roscpp reads it as a string): set it for the next run's node
        subprocess.run(['rosparam', 'set', '/bad_trainer_%d/hidden' % (_runs[0] + 1), '[4096, 4096]'], check=True)
        rc, out = run_trainer('_population:=1000', '_replay_capacity:=1000')
        self.assertEqual(rc, 1, out)
        self.assertIn('this configuration needs about', out)
        self.assertNotIn('bad_alloc', out)

    def test_documented_integer_ranges_fit_a_ros_parameter(self):
        # XML-RPC carries 32-bit integers: a larger documented maximum dies in roslaunch
        for algo in ('cem_sac', 'sac', 'cem', 'cem_td3'):
            printed = subprocess.run(['rosrun', 'cemsac_ros', 'cemsac_trainer', '--print-defaults', algo],
                                     capture_output=True, text=True, check=True).stdout
            for line in printed.splitlines():
                if line.startswith('#') and '([' in line:
                    for bound in line.rsplit('([', 1)[1].split(']')[0].split(','):
                        bound = bound.strip()
                        if bound.lstrip('-').isdigit():
                            self.assertLessEqual(abs(int(bound)), 2147483647, line)

    def test_unknown_parameter_is_a_typo(self):
        rc, out = run_trainer('_alpah:=0.1')
        self.assertEqual(rc, 1, out)
        self.assertIn('unknown parameter ~alpah (did you mean ~alpha?)', out)
        # the node's own options are known keys too, and are listed with the configuration's
        rc, out = run_trainer('_bagg:=x')
        self.assertEqual(rc, 1, out)
        self.assertIn('unknown parameter ~bagg (did you mean ~bag?): cemsac_trainer reads ~env, ~env_server, '
                      '~transport, ~bag, ~record, ~resume, ~overwrite, ~checkpoint, ~status_period, '
                      '~keep_checkpoint_every, ~algo, ~profile, ~seed', out)
        self.assertIn('--print-defaults', out)

    def test_node_options_of_the_wrong_type(self):
        # before the strict reader: _bag:=5 and _algo:=5 were ignored (a run with the default bag
        # and algorithm started), _resume:=maybe was refused without saying what it was
        for param, expected in [
                ('_bag:=5', "parameter ~bag is an integer (5) but must be a string (the run bag's path"),
                ('_resume:=maybe', "parameter ~resume is a string ('maybe') but must be true or false (continue"),
                ('_record:=1', 'parameter ~record is an integer (1) but must be true or false (write the run bag)'),
                ('_checkpoint:=7', 'parameter ~checkpoint is an integer (7) but must be a string'),
                ('_status_period:=0', 'parameter ~status_period must be a finite number > 0, got 0 (seconds)'),
                ('_status_period:=often', "parameter ~status_period is a string ('often') but must be a number"),
                ('_algo:=5', 'parameter ~algo is an integer (5) but must be a string (the algorithm: one of cem_sac, '
                             'sac, cem, cem_td3)')]:
            rc, out = run_trainer('_budget:=10', param, timeout=30)
            self.assertEqual(rc, 1, param + ': ' + out)
            self.assertIn(expected, out, param)
            self.assertNotIn('terminate called', out, param)

    def test_wrong_task_for_the_server(self):
        rc, out = run_trainer('_env:=Hopper-v3')
        self.assertEqual(rc, 1, out)
        self.assertIn('serves InvertedPendulum-v2', out)

    def test_no_env_server(self):
        # the start-up wait is env_timeout (documented), not a hidden 60 s; the hint names the task
        t0 = time.time()
        rc, out = run_trainer('_env_server:=/nowhere', '_env_timeout:=1', '_env:=Walker2d-v3')
        self.assertLess(time.time() - t0, 30, 'the start-up wait ignored env_timeout')
        self.assertEqual(rc, 1, out)
        self.assertIn('no env server at /nowhere after 1 s', out)
        self.assertIn('_env:=Walker2d-v3', out)
        self.assertNotIn('Hopper', out)
        rc, out = run_trainer('_connect_timeout:=5')
        self.assertEqual(rc, 1, out)
        self.assertIn('unknown parameter ~connect_timeout', out)

    def test_resume_without_checkpoint(self):
        rc, out = run_trainer('_resume:=true', '_bag:=/tmp/cemsac_no_such_run.bag')
        self.assertEqual(rc, 1, out)
        self.assertIn('does not exist', out)

    def test_config_files_equal_the_compiled_defaults(self):
        cfg = os.path.join(rospkg.RosPack().get_path('cemsac_ros'), 'config')
        files = sorted(glob.glob(os.path.join(cfg, '*_paper.yaml')) + glob.glob(os.path.join(cfg, '*_reference_code.yaml')))
        self.assertEqual(len(files), 8)
        for f in files:
            name = os.path.basename(f)[:-5]
            profile = 'reference_code' if name.endswith('reference_code') else 'paper'
            algo = name[:-len(profile) - 1]
            printed = subprocess.run(['rosrun', 'cemsac_ros', 'cemsac_trainer', '--print-defaults', algo, profile],
                                     capture_output=True, text=True, check=True).stdout
            defaults = yaml.safe_load(printed)
            del defaults['algo'], defaults['profile']
            with open(f) as fh:
                self.assertEqual(yaml.safe_load(fh), defaults, f)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_bad_config', BadConfig, sys.argv)
