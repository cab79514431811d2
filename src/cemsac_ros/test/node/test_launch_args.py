#!/usr/bin/python3
"""The arguments of train.launch and evaluate.launch.

A typo in algo:=, profile:= or env:= makes roslaunch exit non-zero before it loads anything,
with a message naming the argument and listing the valid values (before: a missing-YAML
RLException naming a file). Every valid value passes, and the launch files still load (the
negative control, through `roslaunch --dump-params`, which loads everything and starts
nothing). `roslaunch --ros-args` lists bag and budget as optional: they have defaults.

No master is needed: a bad argument stops roslaunch while it reads the launch file, before it
would start one (each run gets its own port all the same, in case it did).
"""
import os
import socket
import subprocess
import unittest

import yaml

PKG_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TASKS = sorted(f[:-len('.yaml')] for f in os.listdir(os.path.join(PKG_DIR, 'config', 'tasks')) if f.endswith('.yaml'))
ALGOS = ['cem_sac', 'sac', 'cem', 'cem_td3']
PROFILES = ['paper', 'reference_code']


def free_port():
    with socket.socket() as s:
        s.bind(('localhost', 0))
        return s.getsockname()[1]


def roslaunch(*args, timeout=60):
    env = dict(os.environ, ROS_HOSTNAME='localhost')
    p = subprocess.run(['roslaunch', '-p', str(free_port())] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True, timeout=timeout, env=env)
    return p.returncode, p.stdout


def dump_params(launch, *args):
    p = subprocess.run(['roslaunch', '--dump-params', 'cemsac_ros', launch] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, universal_newlines=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


class TypoInAnArgument(unittest.TestCase):
    def assertNamesArgument(self, rc, out, argument, valid):
        self.assertNotEqual(rc, 0, out)
        self.assertIn(argument, out)
        for v in valid:
            self.assertIn(v, out)
        self.assertNotIn('file does not exist', out, 'the check must come before the YAML files are loaded')

    def test_algo(self):
        rc, out = roslaunch('cemsac_ros', 'train.launch', 'algo:=cemsac')
        self.assertNamesArgument(rc, out, 'train.launch: algo:=cemsac is not an algo', ALGOS)

    def test_profile(self):
        rc, out = roslaunch('cemsac_ros', 'train.launch', 'profile:=papr')
        self.assertNamesArgument(rc, out, 'train.launch: profile:=papr is not a profile', PROFILES)

    def test_env(self):
        rc, out = roslaunch('cemsac_ros', 'train.launch', 'env:=Hopper-v9')
        self.assertNamesArgument(rc, out, 'train.launch: env:=Hopper-v9 is not a task; valid values:', TASKS)
        rc, out = roslaunch('cemsac_ros', 'evaluate.launch', 'env:=hopper-v3', 'checkpoint:=/nonexistent.ckpt')
        self.assertNamesArgument(rc, out, 'evaluate.launch: env:=hopper-v3 is not a task; valid values:', TASKS)

    def test_transport(self):
        rc, out = roslaunch('cemsac_ros', 'train.launch', 'transport:=nodlet')
        self.assertNamesArgument(rc, out, 'train.launch: transport:=nodlet is not a transport', ('nodelet', 'service'))
        rc, out = roslaunch('cemsac_ros', 'evaluate.launch', 'env:=Hopper-v3', 'checkpoint:=/nonexistent.ckpt',
                            'transport:=tcp')
        self.assertNamesArgument(rc, out, 'evaluate.launch: transport:=tcp is not a transport', ('nodelet', 'service'))


class ValidArguments(unittest.TestCase):
    """The negative control: every valid value passes and the launch files load."""

    def test_every_algo_profile_and_task_passes_the_check(self):
        self.assertEqual(len(TASKS), 8)
        exe = os.path.join(PKG_DIR, 'scripts', 'check_launch_args')
        trainer = subprocess.check_output(['catkin_find', '--first-only', 'cemsac_ros', 'cemsac_trainer'],
                                          universal_newlines=True).strip()
        tasks = os.path.join(PKG_DIR, 'config', 'tasks')
        # every algo with every profile, every task (with one algo: the checks are independent)
        cases = [(a, p, 'Hopper-v3') for a in ALGOS for p in PROFILES] + [('cem_sac', 'paper', e) for e in TASKS]
        for algo, profile, env in cases:
            p = subprocess.run([exe, 'train.launch', '--tasks', tasks, '--trainer', trainer, 'algo:=' + algo,
                                'profile:=' + profile, 'env:=' + env], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertEqual(p.stdout, 'algo:=%s env:=%s profile:=%s' % (algo, env, profile))
            # the files train.launch loads for them exist
            self.assertTrue(os.path.exists(os.path.join(PKG_DIR, 'config', '%s_%s.yaml' % (algo, profile))))

    def test_train_launch_loads_with_valid_arguments(self):
        rc, out, err = dump_params('train.launch', 'algo:=sac', 'profile:=reference_code', 'env:=Hopper-v3')
        self.assertEqual(rc, 0, err)
        params = yaml.safe_load(out)
        self.assertEqual(params['/cemsac_trainer/algo'], 'sac')
        self.assertEqual(params['/cemsac_trainer/profile'], 'reference_code')
        self.assertEqual(params['/env/env'], 'Hopper-v3')
        self.assertEqual(params['/cemsac/launch_arguments'],
                         'algo:=sac env:=Hopper-v3 profile:=reference_code transport:=nodelet')
        # the default transport: the trainer reaches its env server in-process
        self.assertEqual(params['/cemsac_trainer/transport'], 'in_process')
        rc, out, err = dump_params('train.launch', 'env:=Hopper-v3', 'transport:=service')
        self.assertEqual(rc, 0, err)
        self.assertEqual(yaml.safe_load(out)['/cemsac_trainer/transport'], 'service')

    def test_evaluate_launch_loads_with_a_valid_env(self):
        rc, out, err = dump_params('evaluate.launch', 'env:=Ant-v3', 'checkpoint:=/tmp/run.ckpt')
        self.assertEqual(rc, 0, err)
        params = yaml.safe_load(out)
        self.assertEqual(params['/env/env'], 'Ant-v3')
        self.assertEqual(params['/cemsac_evaluate/bag'], '')


class OptionalArguments(unittest.TestCase):
    def test_ros_args_lists_bag_and_budget_as_optional(self):
        out = subprocess.check_output(['roslaunch', 'cemsac_ros', 'train.launch', '--ros-args'],
                                      universal_newlines=True)
        self.assertNotIn('Required Arguments', out)
        optional = out.split('Optional Arguments:')[1]
        self.assertIn('bag (default "auto")', optional)
        self.assertIn('budget (default "config")', optional)
        out = subprocess.check_output(['roslaunch', 'cemsac_ros', 'evaluate.launch', '--ros-args'],
                                      universal_newlines=True)
        required, optional = out.split('Optional Arguments:')
        self.assertIn('checkpoint', required)  # these two have no default
        self.assertIn('env', required)
        self.assertIn('bag (default "auto")', optional)

    def test_the_defaults_mean_what_the_empty_values_meant(self):
        # budget: the configuration's (the parameter is not set), bag: the trainer's own name
        rc, out, err = dump_params('train.launch')
        self.assertEqual(rc, 0, err)
        params = yaml.safe_load(out)
        self.assertEqual(params['/cemsac_trainer/bag'], '')
        # the default profile is reference_code, and its file is the one loaded
        self.assertEqual(params['/cemsac_trainer/profile'], 'reference_code')
        self.assertEqual(params['/cemsac_trainer/alpha'], 0.2)
        self.assertEqual(params['/cemsac_trainer/stop_rule'], 'blocks')
        with open(os.path.join(PKG_DIR, 'config', 'tasks', 'InvertedPendulum-v2.yaml')) as f:
            task = yaml.safe_load(f)
        self.assertEqual(params['/cemsac_trainer/budget'], task['budget'])
        # an empty value, as before, and an explicit one
        for budget in ('', 'config'):
            rc, out, err = dump_params('train.launch', 'budget:=' + budget, 'bag:=')
            self.assertEqual(rc, 0, err)
            self.assertEqual(yaml.safe_load(out)['/cemsac_trainer/budget'], task['budget'])
        rc, out, err = dump_params('train.launch', 'budget:=1200', 'bag:=/tmp/run.bag')
        self.assertEqual(rc, 0, err)
        params = yaml.safe_load(out)
        self.assertEqual(params['/cemsac_trainer/budget'], 1200)
        self.assertEqual(params['/cemsac_trainer/bag'], '/tmp/run.bag')


if __name__ == '__main__':
    unittest.main()
