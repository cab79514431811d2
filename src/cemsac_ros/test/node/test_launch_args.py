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
import shutil
import socket
import subprocess
import tempfile
import unittest

import yaml

PKG_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# the per-task trainer overrides that train.launch loads for a built-in task
TASK_CONFIGS = sorted(f[:-len('.yaml')] for f in os.listdir(os.path.join(PKG_DIR, 'config', 'tasks'))
                      if f.endswith('.yaml'))
ENV_SERVER = subprocess.check_output(['catkin_find', '--first-only', 'mujoco_env_server', 'env_server'],
                                     universal_newlines=True).strip()
# the task ids, from the env server's registry (their one source)
TASKS = subprocess.check_output([ENV_SERVER, '--list-tasks'], universal_newlines=True).split()
EXAMPLE = os.path.join(subprocess.check_output(['rospack', 'find', 'mujoco_env_server'], universal_newlines=True).strip(),
                       'models', 'examples', 'wheeled_cart.yaml')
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

    def test_bad_task_file_is_named_with_the_loaders_message(self):
        work = tempfile.mkdtemp()
        try:
            bad = os.path.join(work, 'robot.yaml')
            with open(bad, 'w') as f:
                f.write('model: %s\nreward:\n  forward: {body: chassis, axes: x}\n'
                        % EXAMPLE.replace('.yaml', '.xml'))
            rc, out = roslaunch('cemsac_ros', 'train.launch', 'env:=' + bad)
            self.assertNotEqual(rc, 0, out)
            self.assertIn('train.launch: env:=%s: task file %s, line 3: reward.forward.axes: unknown key '
                          '(did you mean reward.forward.axis?)' % (bad, bad), out)
            # relative to the directory roslaunch was started in
            p = subprocess.run(['roslaunch', '-p', str(free_port()), 'cemsac_ros', 'evaluate.launch',
                                'env:=missing.yaml', 'checkpoint:=/x.ckpt'], cwd=work,
                               env=dict(os.environ, ROS_HOSTNAME='localhost', PWD=work), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
            self.assertNotEqual(p.returncode, 0, p.stdout)
            self.assertIn('task file %s/missing.yaml not found' % work, p.stdout)
        finally:
            shutil.rmtree(work)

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
        # train.launch loads the trainer overrides of every built-in task
        self.assertEqual(sorted(TASKS), TASK_CONFIGS)
        exe = os.path.join(PKG_DIR, 'scripts', 'check_launch_args')
        trainer = subprocess.check_output(['catkin_find', '--first-only', 'cemsac_ros', 'cemsac_trainer'],
                                          universal_newlines=True).strip()
        # every algo with every profile, every task (with one algo: the checks are independent),
        # and a task file
        cases = [(a, p, 'Hopper-v3') for a in ALGOS for p in PROFILES] + [('cem_sac', 'paper', e) for e in TASKS]
        cases.append(('sac', 'reference_code', EXAMPLE))
        for algo, profile, env in cases:
            p = subprocess.run([exe, 'train.launch', '--env-server', ENV_SERVER, '--trainer', trainer, 'algo:=' + algo,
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

    def test_train_launch_takes_a_task_file(self):
        rc, out, err = dump_params('train.launch', 'env:=' + EXAMPLE, 'algo:=sac')
        self.assertEqual(rc, 0, err)
        params = yaml.safe_load(out)
        # the server reads the file; the trainer takes the task id from the server
        self.assertEqual(params['/env/task_file'], EXAMPLE)
        self.assertNotIn('/env/env', params)
        self.assertEqual(params['/cemsac_trainer/env'], '')
        # no per-task overrides are loaded: the budget is the algorithm file's
        self.assertEqual(params['/cemsac_trainer/budget'], 1000000)
        # a relative path is taken from the directory roslaunch runs in
        p = subprocess.run(['roslaunch', '--dump-params', 'cemsac_ros', 'evaluate.launch',
                            'env:=' + os.path.basename(EXAMPLE), 'checkpoint:=/tmp/run.ckpt'],
                           cwd=os.path.dirname(EXAMPLE), env=dict(os.environ, PWD=os.path.dirname(EXAMPLE)),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True, timeout=60)
        self.assertEqual(p.returncode, 0, p.stderr)
        params = yaml.safe_load(p.stdout)
        self.assertEqual(params['/env/task_file'], EXAMPLE)
        self.assertEqual(params['/cemsac_evaluate/env'], '')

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
