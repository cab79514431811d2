#!/usr/bin/python3
"""rostest: a trained policy as a node (policy_node) and deploy.launch.

- deploy.launch (policy_node + env server + drive_env, no trainer) gives evaluate.launch's returns
  and lengths on the same seeds, over the topics and over the ~act service;
- policy_node refuses a wrong-sized or non-finite observation (a message on ~act, its log for the
  topic, no action) and keeps serving; an action answers its observation's header;
- a checkpoint without the task's action box (an older format) needs ~env_server, which must serve
  the checkpoint's task;
- the nodelet cemsac_ros/Policy serves the same actions as the executable;
- it loads a Humanoid-v3 policy without the run's replay buffer (3 GB at the default capacity),
  from a checkpoint that holds none and from one that holds it inline;
- bad parameters stop it at start with the parameter's name.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from cemsac_msgs.msg import Action, Observation
from cemsac_msgs.srv import Act

from run_helpers import launch, node, stop

EPISODE = re.compile(r'episode (\d+): return (-?[\d.]+), length (\d+), seed (\d+)')


def exe(name):
    return subprocess.check_output(['catkin_find', '--first-only', 'cemsac_ros', name], text=True).strip()


def episodes(text):
    return [(float(r), int(n), int(s)) for _, r, n, s in EPISODE.findall(text)]


def wait_service(name, timeout=30):
    try:
        rospy.wait_for_service(name, timeout)
        return True
    except rospy.ROSException:
        return False


def vm_peak_bytes(pid):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith('VmPeak:'):
                return int(line.split()[1]) * 1024
    return None


class Deploy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_deploy', anonymous=True)
        cls.work = tempfile.mkdtemp(prefix='cemsac_deploy_')
        # a real run's checkpoint (train.launch), of the current format: it holds the action box
        bag = os.path.join(cls.work, 'run.bag')
        train = launch('env:=Hopper-v3', 'algo:=cem', 'budget:=1500', 'seed:=3', 'bag:=' + bag)
        out, _ = train.communicate(timeout=300)
        assert train.returncode == 0, out[-3000:]
        cls.ckpt = os.path.join(cls.work, 'run.ckpt')
        assert os.path.exists(cls.ckpt), out[-3000:]
        cls.procs = []

    @classmethod
    def tearDownClass(cls):
        for p in cls.procs:
            stop(p)
        shutil.rmtree(cls.work, ignore_errors=True)

    def policy_node(self, name, *params):
        p = node('cemsac_ros', 'policy_node', '__name:=' + name, *params)
        self.procs.append(p)
        return p

    def refused(self, name, *params):
        """policy_node's output when it exits 1 at start, as it must here."""
        p = self.policy_node(name, *params)
        self.assertEqual(p.wait(60), 1, params)
        return p.stdout.read()

    def env_server(self, name, env):
        self.procs.append(node('mujoco_env_server', 'env_server', '__name:=' + name, '_env:=' + env))
        self.assertTrue(wait_service('/%s/get_spec' % name), name)

    def test_deploy_gives_evaluate_returns_on_the_same_seeds(self):
        ev = subprocess.run(['roslaunch', 'cemsac_ros', 'evaluate.launch', 'checkpoint:=' + self.ckpt,
                             'env:=Hopper-v3', 'episodes:=3', 'record:=false'],
                            capture_output=True, text=True, timeout=180)
        self.assertEqual(ev.returncode, 0, ev.stdout[-2000:] + ev.stderr[-2000:])
        expected = episodes(ev.stdout)
        self.assertEqual(len(expected), 3, ev.stdout)
        seeds = [s for _, _, s in expected]
        self.assertEqual(len(set(seeds)), 3, seeds)   # three initial states, not one
        for mode in ('topic', 'service'):
            d = subprocess.run(['roslaunch', 'cemsac_ros', 'deploy.launch', 'checkpoint:=' + self.ckpt,
                                'env:=Hopper-v3', 'episodes:=3', 'mode:=' + mode,
                                'seeds:=[%s]' % ', '.join(str(s) for s in seeds)],
                               capture_output=True, text=True, timeout=180)
            got = episodes(d.stdout)
            self.assertEqual(got, expected, '%s:\n%s\n%s' % (mode, d.stdout[-3000:], d.stderr[-2000:]))
            self.assertIn('mean return', d.stdout)
        # the returns depend on the seeds: the default seeds give other episodes
        d = subprocess.run(['roslaunch', 'cemsac_ros', 'deploy.launch', 'checkpoint:=' + self.ckpt,
                            'env:=Hopper-v3', 'episodes:=3'], capture_output=True, text=True, timeout=180)
        self.assertEqual([s for _, _, s in episodes(d.stdout)], [0, 1, 2], d.stdout[-2000:])

    def test_bad_observations_are_refused_and_it_keeps_serving(self):
        p = self.policy_node('pn_bad', '_checkpoint:=' + self.ckpt, '_report_every:=1.0')
        self.assertTrue(wait_service('/pn_bad/act'), 'no ~act')
        act = rospy.ServiceProxy('/pn_bad/act', Act)
        r = act([0.1] * 3)
        self.assertFalse(r.success)
        self.assertIn('an observation of 3 values, the policy (Hopper-v3) takes 11', r.message)
        self.assertEqual(list(r.action), [])
        r = act([0.0] * 5 + [float('nan')] + [0.0] * 5)
        self.assertFalse(r.success)
        self.assertIn('observation[5] is nan: every value must be finite', r.message)
        r = act([0.0] * 11)
        self.assertTrue(r.success, r.message)
        self.assertEqual(len(r.action), 3)
        self.assertTrue(all(-1.0 <= a <= 1.0 for a in r.action), r.action)   # Hopper's box
        self.assertGreater(r.compute_seconds, 0.0)
        # the same observation, the same action (deterministic)
        self.assertEqual(list(act([0.0] * 11).action), list(r.action))

        # topics: a bad observation gets no action; a good one gets one with its header
        got = []
        cond = threading.Condition()

        def on_action(m):
            with cond:
                got.append(m)
                cond.notify_all()
        sub = rospy.Subscriber('/pn_bad/action', Action, on_action)
        pub = rospy.Publisher('/pn_bad/observation', Observation, queue_size=10)
        end = time.time() + 20
        while (pub.get_num_connections() == 0 or sub.get_num_connections() == 0) and time.time() < end:
            time.sleep(0.05)
        bad = Observation()
        bad.header.stamp = rospy.Time(77, 5)
        bad.observation = [1.0] * 4
        pub.publish(bad)
        time.sleep(1.0)
        with cond:
            self.assertEqual(got, [])
        good = Observation()
        good.header.stamp = rospy.Time(123, 456)
        good.header.frame_id = 'hopper'
        good.observation = [0.0] * 11
        pub.publish(good)
        with cond:
            cond.wait_for(lambda: got, 10)
            self.assertEqual(len(got), 1)
            a = got[0]
        self.assertEqual(a.header.stamp, rospy.Time(123, 456))
        self.assertEqual(a.header.frame_id, 'hopper')
        self.assertEqual(list(a.action), list(r.action))
        sub.unregister()
        pub.unregister()
        # still alive, and its log names the refused observation and reports its latency
        time.sleep(1.5)
        self.assertIsNone(p.poll())
        stop(p)
        log = p.stdout.read()
        self.assertRegex(log, r'no action for the observation on /pn_bad/observation \(stamp 77\.000000005\): an '
                              r'observation of 4 values, the policy \(Hopper-v3\) takes 11')
        self.assertRegex(log, r'policy_node: \d+ actions, compute median [\d.]+ us, p99 [\d.]+ us')

    def test_the_nodelet_serves_the_node_s_actions(self):
        # cemsac_ros/Policy in a nodelet manager of its own (nodelet standalone) and the node
        for name, cmd in (('pn_exe', ['rosrun', 'cemsac_ros', 'policy_node']),
                          ('pn_nodelet', ['rosrun', 'nodelet', 'nodelet', 'standalone', 'cemsac_ros/Policy'])):
            p = subprocess.Popen(cmd + ['__name:=' + name, '_checkpoint:=' + self.ckpt], stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, start_new_session=True)
            self.procs.append(p)
            self.assertTrue(wait_service('/%s/act' % name, 60), '%s did not start' % name)
        obs = [0.01 * i for i in range(11)]
        a = rospy.ServiceProxy('/pn_exe/act', Act)(obs)
        b = rospy.ServiceProxy('/pn_nodelet/act', Act)(obs)
        self.assertTrue(a.success and b.success, (a.message, b.message))
        self.assertEqual(list(a.action), list(b.action))

    def test_a_checkpoint_without_the_action_box_needs_an_env_server_of_its_task(self):
        old = os.path.join(self.work, 'nospec.ckpt')
        mk = subprocess.run([exe('make_test_checkpoint'), '--env', 'Hopper-v3', '--algo', 'cem', '--budget',
                             '500', '--spec', '0', '-o', old], capture_output=True, text=True, timeout=120)
        self.assertEqual(mk.returncode, 0, mk.stderr)
        self.assertIn("does not hold its task's action box: set ~env_server",
                      self.refused('pn_nospec', '_checkpoint:=' + old))
        # an env server of another task is refused; one of its task gives the box
        self.env_server('env_walker', 'Walker2d-v3')
        self.assertIn('Hopper-v3', self.refused('pn_nospec2', '_checkpoint:=' + old, '_env_server:=/env_walker'))
        self.env_server('env_hopper', 'Hopper-v3')
        self.policy_node('pn_nospec3', '_checkpoint:=' + old, '_env_server:=/env_hopper')
        self.assertTrue(wait_service('/pn_nospec3/act'), 'policy_node did not start')
        r = rospy.ServiceProxy('/pn_nospec3/act', Act)([0.0] * 11)
        self.assertTrue(r.success, r.message)
        self.assertEqual(len(r.action), 3)
        # a new-format checkpoint with the env server of another task is refused too
        self.assertIn('is a policy for Hopper-v3 (11 observations, 3 actions) but the env server serves '
                      'Walker2d-v3', self.refused('pn_mismatch', '_checkpoint:=' + self.ckpt,
                                                  '_env_server:=/env_walker'))

    def test_a_humanoid_policy_loads_without_the_replay_buffer(self):
        # SAC on Humanoid-v3 with the default capacity of 1e6 transitions: its buffer is
        # 1e6 x ((2 x 376 + 17) x 4 + 6) bytes, about 3.1 GB, allocated whole by a trainer
        buffer_bytes = 10 ** 6 * ((2 * 376 + 17) * 4 + 6)
        for replay in ('none', 'inline'):
            ckpt = os.path.join(self.work, 'humanoid_%s.ckpt' % replay)
            mk = subprocess.run([exe('make_test_checkpoint'), '--env', 'Humanoid-v3', '--algo', 'sac', '--budget',
                                 '300', '--capacity', '1000000', '--replay', replay, '-o', ckpt],
                                capture_output=True, text=True, timeout=300)
            self.assertEqual(mk.returncode, 0, mk.stderr)
            name = 'pn_humanoid_' + replay
            p = self.policy_node(name, '_checkpoint:=' + ckpt)
            self.assertTrue(wait_service('/%s/act' % name, 60), 'policy_node did not start')
            r = rospy.ServiceProxy('/%s/act' % name, Act)([0.0] * 376)
            self.assertTrue(r.success, r.message)
            self.assertEqual(len(r.action), 17)
            self.assertTrue(all(-0.4 <= a <= 0.4 for a in r.action), r.action)   # Humanoid's box
            peak = vm_peak_bytes(p.pid)
            if peak is None:   # rosrun execs the node: the pid is the node's
                self.fail('no VmPeak for policy_node')
            self.assertLess(peak, buffer_bytes / 3, 'policy_node reserved %.2f GB' % (peak / 1e9))
            stop(p)

    def test_bad_parameters_stop_it_at_start(self):
        for params, expected in [
                ((), 'parameter ~checkpoint is required'),
                (('_checkpoint:=/nonexistent/run.ckpt',), 'checkpoint /nonexistent/run.ckpt cannot be read'),
                (('_checkpoint:=' + self.ckpt, '_polcy:=mean'), 'unknown parameter ~polcy (did you mean ~policy?)'),
                (('_checkpoint:=' + self.ckpt, '_policy:=actor'), "unknown policy 'actor' for cem"),
                (('_checkpoint:=' + self.ckpt, '_policy:=mean_stochastic'),
                 'policy mean_stochastic samples its actions: policy_node serves deterministic policies'),
                (('_checkpoint:=' + self.ckpt, '_queue_size:=0'), 'parameter ~queue_size must be in [1, 10000]'),
                (('_checkpoint:=' + self.ckpt, '_report_every:=-1'), 'report_every')]:
            out = self.refused('pn_param_%d' % len(self.procs), *params)
            self.assertIn(expected, out, params)
            self.assertNotIn('terminate called', out, params)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_deploy', Deploy, sys.argv)
