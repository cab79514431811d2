#!/usr/bin/python3
"""rostest: an env server with an unknown or missing ~env, a bad parameter, a parameter of the
wrong type, an unknown parameter or a bad task file exits non-zero with a message naming the
problem (the parameter and the type it must have; for the task id, the valid ids; for a task
file, the key and its line). A task file (~task_file) is served under its own id. A server given every
parameter with the right type starts and serves what it was given (the negative control)."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
from cemsac_msgs.srv import GetSpec, Reset, Step

VALID = ['Hopper-v3', 'Walker2d-v3', 'HalfCheetah-v3', 'Ant-v3', 'Humanoid-v3', 'HumanoidStandup-v2',
         'InvertedPendulum-v2', 'InvertedDoublePendulum-v2']


# the example robot (models/examples/)
MODELS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'models', 'examples')
CART = os.path.join(MODELS, 'wheeled_cart.yaml')
CART_XML = os.path.join(MODELS, 'wheeled_cart.xml')

_runs = [0]


def server_exe():
    exe = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'env_server')
    if not os.path.exists(exe):
        exe = subprocess.check_output(['catkin_find', '--first-only', 'mujoco_env_server', 'env_server'],
                                      text=True).strip()
    return exe


def fresh_name():
    # a fresh node name per run: private parameters set with _name:=value stay on the master
    _runs[0] += 1
    return 'bad_env_server_%d' % _runs[0]


def run_server(*params):
    p = subprocess.run([server_exe(), '__name:=' + fresh_name()] + list(params), capture_output=True, text=True,
                       timeout=30)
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


    def assertRefused(self, param, expected, *params):
        rc, out = run_server(*params)
        self.assertNotEqual(rc, 0, out)
        self.assertIn(param, out)
        self.assertIn(expected, out)

    def test_wrong_types_are_refused_naming_parameter_and_type(self):
        # before: abc served 1 slot, 2.5 served 3, seed abc and publish_state maybe fell back to
        # the defaults, all silently
        self.assertRefused("parameter ~num_envs is a string ('abc') but must be an integer", '1..1024',
                           '_env:=Hopper-v3', '_num_envs:=abc')
        self.assertRefused('parameter ~num_envs is a number (2.5) but must be an integer', '1..1024',
                           '_env:=Hopper-v3', '_num_envs:=2.5')
        self.assertRefused("parameter ~seed is a string ('abc') but must be an integer", '>= 0',
                           '_env:=Hopper-v3', '_seed:=abc')
        self.assertRefused("parameter ~publish_state is a string ('maybe') but must be true or false", '~state',
                           '_env:=Hopper-v3', '_publish_state:=maybe')
        self.assertRefused('parameter ~threads is a number (1.5) but must be an integer', '0..256',
                           '_env:=Hopper-v3', '_threads:=1.5')
        self.assertRefused('parameter ~contact_forces is an integer (1) but must be a string', 'benchmark or computed',
                           '_env:=Hopper-v3', '_contact_forces:=1')
        self.assertRefused('parameter ~env is an integer (3) but must be a string', 'Hopper-v3', '_env:=3')
        self.assertRefused('parameter ~seed must be >= 0, got -1', '', '_env:=Hopper-v3', '_seed:=-1')

    def test_unknown_parameter_is_refused(self):
        # the message guesses the key meant and lists every key the server reads (the view's too)
        self.assertRefused('unknown parameter ~num_env (did you mean ~num_envs?): env_server reads ~env, ~task_file, ~num_envs, '
                           '~seed, ~contact_forces, ~publish_state, ~threads, ~view_slot, ~view_rate', '--ros-args',
                           '_env:=Hopper-v3', '_num_env:=4')
        # a typo of the required key is named as a typo, not as a missing ~env
        self.assertRefused('unknown parameter ~evn (did you mean ~env?)', '', '_evn:=Hopper-v3')

    def test_list_tasks_prints_the_registry(self):
        out = subprocess.run([server_exe(), '--list-tasks'], capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(out.stdout.split(), VALID)

    def test_bad_task_file_stops_the_node_naming_key_and_line(self):
        work = tempfile.mkdtemp()
        try:
            path = os.path.join(work, 'robot.yaml')
            with open(path, 'w') as f:
                f.write('model: %s\nreward:\n  healthy: {body: chassis, angle_range: [1, -1]}\n' % CART_XML)
            self.assertRefused('task file %s, line 3: reward.healthy.angle_range: is the range [1, -1] but must '
                               'have lo < hi' % path, '', '_task_file:=' + path)
            # the same through ~env
            self.assertRefused('reward.healthy.angle_range', '', '_env:=' + path)
            self.assertRefused('~env (Hopper-v3) and ~task_file (%s) are both set' % path, '',
                               '_env:=Hopper-v3', '_task_file:=' + path)
            self.assertRefused('~task_file must name a .yaml or .yml file', '', '_task_file:=Hopper-v3')
        finally:
            shutil.rmtree(work)

    def test_task_file_is_served_under_its_own_id(self):
        name = fresh_name()
        proc = subprocess.Popen([server_exe(), '__name:=' + name, '_task_file:=' + CART, '_num_envs:=2'],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            rospy.wait_for_service('/%s/get_spec' % name, timeout=20)
            spec = rospy.ServiceProxy('/%s/get_spec' % name, GetSpec)()
            self.assertEqual((spec.env_id, spec.observation_dim, spec.action_dim), ('WheeledCart-v0', 9, 2))
            self.assertEqual((spec.max_episode_steps, spec.frame_skip, spec.num_envs), (250, 4, 2))
            self.assertAlmostEqual(spec.dt, 0.02)
            self.assertEqual((list(spec.action_low), list(spec.action_high)), ([-1.0, -1.0], [1.0, 1.0]))
            reset = rospy.ServiceProxy('/%s/reset' % name, Reset)
            step = rospy.ServiceProxy('/%s/step' % name, Step)
            self.assertTrue(reset(0, 3).success)
            r = step(0, [1.0, 1.0])
            self.assertTrue(r.success, r.message)
            self.assertEqual(list(r.info_keys), ['reward_forward', 'reward_ctrl', 'reward_survive', 'x_position',
                                                 'x_velocity'])
            info = dict(zip(r.info_keys, r.info_values))
            self.assertAlmostEqual(r.reward, info['reward_forward'] + info['reward_survive'] + info['reward_ctrl'],
                                   places=12)
            self.assertAlmostEqual(info['reward_ctrl'], -0.05 * 2)
        finally:
            proc.send_signal(signal.SIGINT)
            out = proc.communicate(timeout=20)[0]
        self.assertIn('serving WheeledCart-v0 from task file ' + CART, out)

    def test_good_parameters_of_every_type_are_served(self):
        # the negative control: the strict getters accept every parameter given with its type
        # (an integral float and a seed beyond 32 bits included), and the server uses them
        name = fresh_name()
        proc = subprocess.Popen([server_exe(), '__name:=' + name, '_env:=Hopper-v3', '_num_envs:=2.0',
                                 '_seed:=5000000000', '_contact_forces:=computed', '_publish_state:=false',
                                 '_threads:=1'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            rospy.wait_for_service('/%s/get_spec' % name, timeout=20)
            spec = rospy.ServiceProxy('/%s/get_spec' % name, GetSpec)()
            self.assertEqual(spec.num_envs, 2)
            self.assertEqual(spec.contact_forces, 'computed')
            self.assertIsNone(proc.poll())
        finally:
            proc.send_signal(signal.SIGINT)  # a clean exit flushes its log lines into the pipe
            out = proc.communicate(timeout=20)[0]
        self.assertIn('seed 5000000000', out)


if __name__ == '__main__':
    rostest.rosrun('mujoco_env_server', 'test_env_server_bad_config', BadConfig, sys.argv)
