#!/usr/bin/python3
"""rostest: an env server of our own, in Python, keeps the contract (docs/env_contract.md) and
cemsac_trainer trains on it with nothing of the MuJoCo server's task list.

The server is examples/point_reach_env (PointReach-v0, a 2-D point mass pushed to a target, pure
numpy) behind cemsac_env.EnvServer. Checked here:
- its answers: the spec, NEVER_RESET / EPISODE_OVER / BAD_REQUEST with messages and the slot left
  unchanged, the time limit, the ~episode topic, initial states that depend on the Reset seed
  alone (default_rng(seed)), one client at a time;
- the wrapper with envs that break their interface (non-finite results, exceptions, wrong sizes)
  and a Gymnasium-shaped env;
- learning: SAC over ~step, CEM-SAC over ~step_batch (5 slots), each a few thousand steps,
  reach a mean evaluation return that a random policy does not reach (random: about -46; the
  threshold: -15); a one-slot server without ~step_batch is enough for the trainer.
"""
import importlib.machinery
import importlib.util
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from cemsac_msgs.msg import EpisodeSummary
from cemsac_msgs.srv import (GetSpec, GetSpecResponse, Reset, ResetResponse, Step, StepBatch, StepBatchResponse,
                              StepResponse)

from run_helpers import read_bag, stop

HERE = os.path.dirname(os.path.realpath(__file__))
PKG = os.path.normpath(os.path.join(HERE, '..', '..'))
EXAMPLE = os.path.join(PKG, 'examples', 'point_reach_env')
try:
    from cemsac_env import EnvServer, GymnasiumAdapter
except ImportError:  # a source checkout whose devel space predates the package
    sys.path.insert(0, os.path.join(PKG, 'src'))
    from cemsac_env import EnvServer, GymnasiumAdapter

OK, DIVERGED, BAD_REQUEST = StepResponse.OK, StepResponse.DIVERGED, StepResponse.BAD_REQUEST
NEVER_RESET, EPISODE_OVER = StepResponse.NEVER_RESET, StepResponse.EPISODE_OVER

RANDOM_BELOW = -30.0   # a random policy's mean return stays below this (measured: about -46)
LEARNED_ABOVE = -15.0  # the trained policy's last evaluation is above this (measured: -5 to -8)


def load_example():
    """examples/point_reach_env as a module (its task class, without starting a node)."""
    loader = importlib.machinery.SourceFileLoader('point_reach_env', EXAMPLE)
    spec = importlib.util.spec_from_loader('point_reach_env', loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def start_server(name, *params, log=None):
    return subprocess.Popen([EXAMPLE, '__name:=' + name] + list(params), stdout=log or subprocess.DEVNULL,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def wait_for_service(name, timeout=60):
    rospy.wait_for_service(name, timeout)


class Proxies:
    def __init__(self, ns, persistent=True):
        wait_for_service(ns + '/get_spec')
        self.get_spec = rospy.ServiceProxy(ns + '/get_spec', GetSpec)
        self.reset = rospy.ServiceProxy(ns + '/reset', Reset, persistent=persistent)
        self.step = rospy.ServiceProxy(ns + '/step', Step, persistent=persistent)
        self.step_batch = rospy.ServiceProxy(ns + '/step_batch', StepBatch)


class Episodes:
    """Keeps the EpisodeSummary messages of a server's ~episode topic."""

    def __init__(self, topic):
        self.lock = threading.Lock()
        self.msgs = []
        self.sub = rospy.Subscriber(topic, EpisodeSummary, self._add, queue_size=1000)

    def _add(self, msg):
        with self.lock:
            self.msgs.append(msg)

    def wait(self, count, timeout=30):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                if len(self.msgs) >= count:
                    return list(self.msgs)
            time.sleep(0.05)
        with self.lock:
            return list(self.msgs)


class PythonEnvContract(unittest.TestCase):
    """The example server's answers, the test node as its client (slot 2 is never reset)."""

    @classmethod
    def setUpClass(cls):
        cls.server = start_server('pr_contract', '_num_envs:=3')
        cls.env = Proxies('/pr_contract')
        cls.episodes = Episodes('/pr_contract/episode')

    @classmethod
    def tearDownClass(cls):
        stop(cls.server)

    def test_spec(self):
        s = self.env.get_spec()
        self.assertEqual(s.env_id, 'PointReach-v0')
        self.assertEqual((s.observation_dim, s.action_dim, s.num_envs, s.max_episode_steps), (6, 2, 3, 50))
        self.assertEqual(list(s.action_low), [-1.0, -1.0])
        self.assertEqual(list(s.action_high), [1.0, 1.0])
        self.assertAlmostEqual(s.dt, 0.1)

    def test_initial_state_depends_on_the_seed_alone(self):
        a = self.env.reset(0, 42).observation
        self.env.step(0, [0.5, -0.5])
        b = self.env.reset(0, 42).observation
        self.assertEqual(list(a), list(b))
        self.assertEqual(list(self.env.reset(1, 42).observation), list(a), 'another slot, the same seed')
        self.assertNotEqual(list(self.env.reset(0, 43).observation), list(a))
        # it is the task's own reset(seed), default_rng(seed)
        self.assertEqual(list(load_example().PointReach().reset(42)), list(a))
        # a negative seed continues the slot's stream, which an explicit seed reseeds
        self.env.reset(0, 7)
        c = self.env.reset(0, -1).observation
        self.env.reset(0, 7)
        self.assertEqual(list(self.env.reset(0, -1).observation), list(c))
        # the same actions from the same seed: the same steps, bit for bit
        runs = []
        for _ in range(2):
            self.env.reset(0, 5)
            runs.append([tuple(self.env.step(0, [0.3, 0.9]).observation) for _ in range(10)])
        self.assertEqual(runs[0], runs[1])

    def test_refusals_name_the_problem_and_change_nothing(self):
        r = self.env.step(2, [0.0, 0.0])
        self.assertEqual((r.success, r.status), (False, NEVER_RESET), r)
        self.assertIn('never reset', r.message)
        r = self.env.reset(3, 0)
        self.assertFalse(r.success)
        self.assertIn('env_index 3 is out of range', r.message)
        r = self.env.step(-1, [0.0, 0.0])
        self.assertEqual(r.status, BAD_REQUEST)
        self.assertIn('out of range', r.message)

        self.env.reset(1, 11)
        first = self.env.step(1, [0.1, 0.2])
        self.assertEqual((first.success, first.status, first.episode_step), (True, OK, 1))
        self.assertEqual(list(first.info_keys), ['distance'])
        self.assertAlmostEqual(first.info_values[0], -first.reward)
        for action, expected in [([0.1], 'action has 1 values but PointReach-v0 takes 2'),
                                 ([0.1, 0.2, 0.3], 'action has 3 values'),
                                 ([float('nan'), 0.0], 'action[0] is NaN'),
                                 ([0.0, float('inf')], 'action[1] is infinite'),
                                 ([], 'action has 0 values')]:
            r = self.env.step(1, action)
            self.assertEqual((r.success, r.status), (False, BAD_REQUEST), action)
            self.assertIn(expected, r.message)
            self.assertEqual(list(r.observation), [])
        # the refusals left the slot where it was: the next step is its second
        r = self.env.step(1, [0.1, 0.2])
        self.assertEqual((r.status, r.episode_step), (OK, 2))
        # an action outside the box is clipped into it, as a force of 1 in each direction
        self.env.reset(0, 3)
        big = self.env.step(0, [50.0, -50.0]).observation
        self.env.reset(0, 3)
        self.assertEqual(list(self.env.step(0, [1.0, -1.0]).observation), list(big))

        # the 50th step is truncated (time limit), and the episode is over
        count = len(self.episodes.wait(0, 0))
        self.env.reset(1, 12)
        ret = 0.0
        for k in range(1, 51):
            r = self.env.step(1, [0.0, 0.0])
            ret += r.reward
            self.assertEqual(r.episode_step, k)
            self.assertFalse(r.terminated)
            self.assertEqual(r.truncated, k == 50)
        r = self.env.step(1, [0.0, 0.0])
        self.assertEqual((r.success, r.status), (False, EPISODE_OVER))
        self.assertIn('the episode already ended (time_limit) after 50 steps', r.message)
        summaries = [m for m in self.episodes.wait(count + 1) if m.env_index == 1][-1:]
        self.assertEqual(len(summaries), 1)
        m = summaries[0]
        self.assertEqual((m.length, m.terminated, m.truncated, m.reason), (50, False, True, 'time_limit'))
        self.assertAlmostEqual(m.return_, ret, places=9)
        self.assertTrue(self.env.reset(1, 12).success)
        self.assertEqual(self.env.step(1, [0.0, 0.0]).status, OK)

    def test_step_batch(self):
        self.env.reset(0, 1)
        self.env.reset(1, 2)
        r = self.env.step_batch([0.1, 0.2] * 3, [True, True, True])
        self.assertEqual((r.success, r.status), (False, NEVER_RESET))
        self.assertIn('env slot 2: env slot was never reset', r.message)
        r = self.env.step_batch([0.1, 0.2] * 2, [])
        self.assertEqual(r.status, BAD_REQUEST)
        self.assertIn('actions has 4 values but the batch needs num_envs x action_dim = 3 x 2 = 6', r.message)
        r = self.env.step_batch([0.0] * 6, [True, False])
        self.assertEqual(r.status, BAD_REQUEST)
        self.assertIn('active has 2 flags but this server has 3 slots', r.message)
        r = self.env.step_batch([0.0, 0.0, float('nan'), 0.0, 0.0, 0.0], [True, True, False])
        self.assertEqual(r.status, BAD_REQUEST)
        self.assertIn('env slot 1: action[0] is NaN', r.message)
        # nothing stepped so far: slot 0's next step is its first, and equals a single ~step's
        r = self.env.step_batch([0.1, 0.2, 0.3, 0.4, 9.0, 9.0], [True, True, False])
        self.assertEqual((r.success, r.status, r.message), (True, OK, ''))
        self.assertEqual(list(r.episode_steps), [1, 1, 0])
        self.assertEqual(list(r.observations[12:]), [0.0] * 6, 'an inactive slot answers zeros')
        self.assertEqual(list(r.diverged), [False] * 3)
        self.env.reset(0, 1)
        single = self.env.step(0, [0.1, 0.2])
        self.assertEqual(list(r.observations[:6]), list(single.observation))
        self.assertEqual(r.rewards[0], single.reward)

    def test_random_policy_return(self):
        rng = np.random.default_rng(0)
        returns = []
        for seed in range(50):
            self.env.reset(0, 1000 + seed)
            ret, done = 0.0, False
            while not done:
                r = self.env.step(0, rng.uniform(-1.0, 1.0, 2).tolist())
                ret += r.reward
                done = r.terminated or r.truncated
            returns.append(ret)
        mean = float(np.mean(returns))
        print('random policy on PointReach-v0: mean return %.1f over 50 episodes (min %.1f, max %.1f)'
              % (mean, min(returns), max(returns)))
        self.assertLess(mean, RANDOM_BELOW)


# --- the wrapper, in this process, with envs that misbehave -----------------------------------------

class Scripted:
    """An env whose k-th step since it was made (1-based, over all its episodes) does what
    script[k - 1] says: 'nan', 'inf_reward', 'raise', 'short', 'tuple', 'end', 'truncate' or
    'ok' (the default after the script)."""

    script = []
    action_low, action_high, observation_dim, max_episode_steps = [-2.0], [2.0], 3, 20

    def __init__(self):
        self.k = 0
        self.actions = []

    def reset(self, seed):
        return np.full(3, float(seed % 1000))

    def step(self, action):
        self.actions.append(np.array(action))
        self.k += 1
        what = self.script[self.k - 1] if self.k <= len(self.script) else 'ok'
        obs = np.full(3, float(self.k))
        if what == 'nan':
            return np.array([1.0, math.nan, 0.0]), 1.0, False, False, {}
        if what == 'inf_reward':
            return obs, math.inf, False, False, {}
        if what == 'raise':
            raise RuntimeError('the simulator broke')
        if what == 'short':
            return obs[:2], 1.0, False, False, {}
        if what == 'tuple':
            return obs, 1.0, False, {}
        return obs, 1.0, what == 'end', what == 'truncate', {'k': self.k, 'label': 'x', 'vec': [1, 2]}


_names = [0]


def fresh_name(prefix):
    _names[0] += 1
    return '/%s_%d' % (prefix, _names[0])


class Wrapper(unittest.TestCase):
    """EnvServer in this process (the test node is its client)."""

    def serve(self, script, **kwargs):
        Scripted.script = script
        ns = fresh_name('wrapped')
        server = EnvServer(Scripted, 'Scripted-v0', namespace=ns, **kwargs)
        self.servers.append(server)
        return server, Proxies(ns, persistent=False)

    def setUp(self):
        self.servers = []

    def tearDown(self):
        for s in self.servers:
            s.shutdown()

    def test_non_finite_results_are_a_divergence(self):
        for what in ('nan', 'inf_reward'):
            server, env = self.serve(['ok', what])
            env.reset(0, 1)
            self.assertEqual(env.step(0, [0.0]).status, OK)
            r = env.step(0, [0.0])
            self.assertEqual((r.success, r.status, r.terminated, r.truncated, r.reward), (True, DIVERGED, False, True, 0.0))
            self.assertTrue(all(math.isfinite(v) for v in r.observation), r.observation)
            self.assertIn('diverged: non-finite reward or observation at step 2', r.message)
            self.assertEqual(env.step(0, [0.0]).status, EPISODE_OVER)

    def test_an_env_that_breaks_its_interface_is_refused_with_its_error(self):
        for what, expected in [('raise', "the env's step raised RuntimeError: the simulator broke"),
                               ('short', "the env's step returned 2 observation values but Scripted-v0 has "
                                         'observation_dim 3'),
                               ('tuple', "the env's step returned 'tuple', not (observation, reward, terminated, "
                                         'truncated, info)')]:
            server, env = self.serve([what])
            env.reset(0, 1)
            r = env.step(0, [0.0])
            self.assertEqual((r.success, r.status), (False, BAD_REQUEST), what)
            self.assertIn(expected, r.message)
            self.assertEqual(env.step(0, [0.0]).status, EPISODE_OVER, 'the episode is over after an env error')
            r = env.step_batch([0.0], [])
            self.assertEqual(r.status, EPISODE_OVER)
            env.reset(0, 2)
            r = env.step_batch([0.0], [])
            self.assertEqual((r.success, r.status), (True, OK), 'a reset starts afresh')

    def test_termination_truncation_and_info(self):
        server, env = self.serve(['ok', 'end'])
        env.reset(0, 1)
        r = env.step(0, [5.0])
        self.assertEqual(list(r.info_keys), ['k'], 'only the numeric scalars of info')
        self.assertEqual(list(r.info_values), [1.0])
        self.assertEqual(server.slots[0].env.actions[0].tolist(), [2.0], 'clipped into the box')
        r = env.step(0, [0.0])
        self.assertEqual((r.terminated, r.truncated), (True, False))
        server, env = self.serve(['truncate'], clip_actions=False)
        env.reset(0, 1)
        r = env.step(0, [5.0])
        self.assertEqual((r.terminated, r.truncated), (False, True), "the env's own truncation")
        self.assertEqual(server.slots[0].env.actions[0].tolist(), [5.0], 'clip_actions=False passes it raw')
        # the time limit is the wrapper's when the env has none
        server, env = self.serve([], max_episode_steps=3)
        env.reset(0, 1)
        self.assertEqual([env.step(0, [0.0]).truncated for _ in range(3)], [False, False, True])
        self.assertEqual(env.get_spec().max_episode_steps, 3)

    def test_bad_construction_is_refused_naming_the_fix(self):
        for kwargs, expected in [(dict(action_low=[-math.inf]), 'the trainer needs finite bounds'),
                                 (dict(action_low=[1.0], action_high=[1.0]), 'low = 1, high = 1'),
                                 (dict(action_low=[0.0, 0.0]), 'the action box has 2 low and 1 high bounds'),
                                 (dict(max_episode_steps=0), 'max_episode_steps is 0'),
                                 (dict(num_envs=0), 'num_envs is 0'),
                                 (dict(seed=-1), 'seed is -1')]:
            with self.assertRaises(ValueError) as c:
                EnvServer(Scripted, 'Scripted-v0', namespace='/never', **kwargs)
            self.assertIn(expected, str(c.exception))
        with self.assertRaises(ValueError) as c:
            EnvServer(Scripted, 'my task/1', namespace='/never')
        self.assertIn('letters, digits and ._-', str(c.exception))

        class NoBox:
            def reset(self, seed):
                return [0.0]

            def step(self, action):
                return [0.0], 0.0, False, False, {}
        with self.assertRaises(ValueError) as c:
            EnvServer(NoBox, 'NoBox-v0', namespace='/never', max_episode_steps=5)
        self.assertIn('the action box of NoBox-v0 is unknown', str(c.exception))
        # the observation size from one reset when the env does not say
        ns = fresh_name('nobox')
        server = EnvServer(NoBox, 'NoBox-v0', namespace=ns, max_episode_steps=5, action_low=[-1], action_high=[1])
        self.servers.append(server)
        self.assertEqual(server.obs_dim, 1)
        self.assertEqual(Proxies(ns, False).step(0, [0.0]).status, NEVER_RESET, 'that reset is not an episode')

    def test_gymnasium_shaped_env(self):
        class Box:
            def __init__(self, low, high):
                self.low, self.high = np.array(low), np.array(high)
                self.shape = self.low.shape

        class GymnasiumLike:
            action_space = Box([-1.0, -1.0], [1.0, 1.0])
            observation_space = Box([-5.0] * 4, [5.0] * 4)

            class spec:
                max_episode_steps = 7

            def reset(self, seed=None, options=None):
                self.rng = np.random.default_rng(seed)
                return self.rng.normal(size=4), {}

            def step(self, action):
                return self.rng.normal(size=4), 0.5, False, False, {}

        ns = fresh_name('like')
        server = EnvServer(lambda: GymnasiumAdapter(GymnasiumLike()), 'Like-v1', namespace=ns)
        self.servers.append(server)
        env = Proxies(ns, False)
        s = env.get_spec()
        self.assertEqual((s.observation_dim, s.action_dim, s.max_episode_steps), (4, 2, 7))
        self.assertEqual(list(env.reset(0, 3).observation), np.random.default_rng(3).normal(size=4).tolist())
        self.assertEqual([env.step(0, [0.0, 0.0]).truncated for _ in range(7)], [False] * 6 + [True])


class ContractBreakingServer(unittest.TestCase):
    """A server that answers observations of the wrong size: the trainer stops naming it, and
    never reads or writes past its buffers."""

    def test_the_trainer_refuses_a_wrong_sized_answer(self):
        ns = fresh_name('broken')

        def spec(_):
            return GetSpecResponse(env_id='Broken-v0', observation_dim=3, action_dim=1, action_low=[-1.0],
                                   action_high=[1.0], max_episode_steps=10, dt=0.05, num_envs=1)

        def reset(_):
            return ResetResponse(success=True, observation=[0.0, 0.0])  # 2 values, the spec says 3

        services = [rospy.Service(ns + '/get_spec', GetSpec, spec), rospy.Service(ns + '/reset', Reset, reset),
                    rospy.Service(ns + '/step', Step, lambda _: StepResponse()),
                    rospy.Service(ns + '/step_batch', StepBatch, lambda _: StepBatchResponse())]
        work = tempfile.mkdtemp()
        try:
            p = subprocess.run(['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=broken_trainer',
                                '_env_server:=' + ns, '_algo:=cem', '_budget:=100', '_transport:=service',
                                '_bag:=' + os.path.join(work, 'run.bag')],
                               capture_output=True, text=True, timeout=120)
        finally:
            for srv in services:
                srv.shutdown()
            shutil.rmtree(work, ignore_errors=True)
        out = p.stdout + p.stderr
        self.assertEqual(p.returncode, 1, out)
        self.assertIn(ns + '/reset answered 2 observation values where its spec (get_spec) makes 3', out)


# --- cemsac_trainer on it -----------------------------------------------------------------------------

class TrainerOnPythonEnv(unittest.TestCase):
    """cemsac_trainer learns PointReach-v0 from the example server (5 slots) over the services."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp()
        cls.server_log = open(os.path.join(cls.work, 'server.log'), 'w')
        cls.server = start_server('pr_train', '_num_envs:=5', log=cls.server_log)
        wait_for_service('/pr_train/get_spec')
        cls.episodes = Episodes('/pr_train/episode')

    @classmethod
    def tearDownClass(cls):
        stop(cls.server)
        cls.server_log.close()
        shutil.rmtree(cls.work, ignore_errors=True)

    def train(self, name, algo, *params, check_claim=False, server='/pr_train'):
        bag = os.path.join(self.work, name + '.bag')
        # a list cannot be given as _hidden:= (roscpp reads it as a string)
        rospy.set_param('/%s/hidden' % name, [64, 64])
        log_path = os.path.join(self.work, name + '.log')
        first_episode = len(self.episodes.wait(0, 0))
        with open(log_path, 'w') as log:
            t0 = time.time()
            proc = subprocess.Popen(['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=' + name,
                                     '_env_server:=' + server, '_env:=PointReach-v0', '_algo:=' + algo,
                                     '_transport:=service', '_env_timeout:=20', '_bag:=' + bag] + list(params),
                                    stdout=log, stderr=subprocess.STDOUT, text=True, start_new_session=True)
            try:
                if check_claim:
                    self.check_claimed_by(name, proc, first_episode)
                rc = proc.wait(240)
            finally:
                stop(proc)
            wall = time.time() - t0
        with open(log_path) as f:
            out = f.read()
        self.assertEqual(rc, 0, out)
        runs = read_bag(bag)
        self.assertEqual(runs['/cemsac/config'][0].env_id, 'PointReach-v0')
        self.assertTrue(runs['/cemsac/run_end'][0].finished, out)
        curve = [(c.total_steps, c.return_mean) for c in runs['/cemsac/learning_curve']]
        print('%s on PointReach-v0: learning curve %s, %.1f s wall'
              % (algo, ', '.join('%d: %.1f' % c for c in curve), wall))
        return curve, self.episodes.wait(0, 0)[first_episode:]

    def check_claimed_by(self, name, proc, first_episode):
        """While the trainer runs, the server's slots are its own."""
        end = time.time() + 60
        while len(self.episodes.wait(0, 0)) <= first_episode and proc.poll() is None and time.time() < end:
            time.sleep(0.05)
        self.assertIsNone(proc.poll(), 'the trainer ended before its first episode')
        r = rospy.ServiceProxy('/pr_train/reset', Reset)(0, 0)
        if proc.poll() is None:  # (had it ended meanwhile, the slots would be free again)
            self.assertFalse(r.success)
            self.assertIn("this env server's slots are in use by /%s" % name, r.message)

    def test_sac_learns(self):
        # ~step for training, the 10 evaluation episodes over ~step_batch
        curve, episodes = self.train('py_sac', 'sac', '_budget:=3000', '_warmup_steps:=500', '_eval_every:=500',
                                     check_claim=True)
        self.assertEqual(curve[-1][0], 3000)
        self.assertGreater(curve[-1][1], LEARNED_ABOVE)
        self.assertGreater(len(episodes), 60)

    def test_cem_sac_learns_over_step_batch(self):
        curve, episodes = self.train('py_cem_sac', 'cem_sac', '_budget:=3000', '_warmup_steps:=500',
                                     '_actor_step_budget:=250')
        self.assertGreaterEqual(curve[-1][0], 3000)
        self.assertGreater(curve[-1][1], LEARNED_ABOVE)
        # the population was spread over the slots: ~step_batch
        self.assertEqual({m.env_index for m in episodes}, set(range(5)))

    def test_one_slot_needs_no_step_batch(self):
        # the trainer batches only over several slots: a one-slot server may leave ~step_batch out
        server = EnvServer(load_example().PointReach, 'PointReach-v0', namespace='/pr_single')
        try:
            server.services[3].shutdown()  # ~step_batch
            curve, _ = self.train('py_cem_single', 'cem', '_budget:=1000', server='/pr_single')
            self.assertEqual(curve[-1][0], 1000)
        finally:
            server.shutdown()


def all_tests():
    loader = unittest.TestLoader()
    cases = (PythonEnvContract, Wrapper, ContractBreakingServer, TrainerOnPythonEnv)
    return unittest.TestSuite(loader.loadTestsFromTestCase(c) for c in cases)


if __name__ == '__main__':
    rospy.init_node('test_python_env')
    rostest.rosrun('cemsac_ros', 'test_python_env', '__main__.all_tests', sys.argv)
