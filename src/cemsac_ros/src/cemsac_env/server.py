"""A Python environment behind the env server contract, for cemsac_trainer (docs/env_contract.md).

EnvServer offers, under the node's private namespace, the four services of the contract:

    ~get_spec    cemsac_msgs/GetSpec     the task: sizes, action box, time limit, slots
    ~reset       cemsac_msgs/Reset       start an episode in a slot from a seed
    ~step        cemsac_msgs/Step        one step of one slot
    ~step_batch  cemsac_msgs/StepBatch   one step of several slots

and the ~episode topic (cemsac_msgs/EpisodeSummary, one message per finished episode). It wraps
one Python env object per slot, made by `make_env()`, with Gym's shape:

    env.reset(seed) -> observation                         seed: an int >= 0
    env.step(action) -> (observation, reward, terminated, truncated, info)

and finds the task's action box in env.action_space.low/high (Gym, Gymnasium) or
env.action_low/action_high, its observation size in env.observation_space.shape or
env.observation_dim, and its time limit in env.max_episode_steps or env.spec.max_episode_steps;
the constructor's arguments override them. A Gymnasium env (reset(seed=...) -> (obs, info))
goes through GymnasiumAdapter.

What the wrapper does for the env, so that every env it serves keeps the contract:
- the status codes: a step before the slot's first reset is NEVER_RESET, a step after its
  episode ended EPISODE_OVER, a wrong-sized or non-finite action or an unknown slot BAD_REQUEST,
  each with a message and the slot unchanged;
- the time limit: the step that reaches max_episode_steps is truncated (unless it terminated:
  exactly one of terminated/truncated ends an episode);
- actions are clipped into the box before env.step sees them (clip_actions=False passes them
  raw, as the MuJoCo server does);
- a non-finite observation or reward ends the episode as DIVERGED (truncated, reward 0, the
  non-finite values sent as 0), as the MuJoCo server does with a diverging simulation;
- an exception raised by env.reset or env.step is answered as a refusal naming it (Reset:
  success false; Step: BAD_REQUEST), so the trainer stops with the env's message instead of
  waiting for a server that is still there; that slot's episode is over;
- seeds: Reset with seed >= 0 calls env.reset(seed); a negative seed draws the next seed from the
  slot's own stream, numpy's default_rng([~seed, slot]) (reseeded with default_rng(seed) by an
  explicit seed), so every initial state depends on seeds alone;
- one client at a time (the MuJoCo server's rule): the first node that resets or steps owns the
  slots until it is gone (the master no longer reaches it); another node's calls are refused
  with a message naming the owner. ~get_spec answers everyone.
"""
import math
import re
import sys
import threading
import xmlrpc.client

import numpy as np
import rosgraph
import rospy
from cemsac_msgs.msg import EpisodeSummary
from cemsac_msgs.srv import (GetSpec, GetSpecResponse, Reset, ResetResponse, Step, StepBatch, StepBatchResponse,
                             StepResponse)

OK = StepResponse.OK
DIVERGED = StepResponse.DIVERGED
BAD_REQUEST = StepResponse.BAD_REQUEST
NEVER_RESET = StepResponse.NEVER_RESET
EPISODE_OVER = StepResponse.EPISODE_OVER

MAX_SLOTS = 256
_SEED_LIMIT = 2 ** 63 - 1  # Reset.seed is an int64; the trainer sends seeds in [0, 2^63)
_ENV_ID = re.compile(r'^[A-Za-z0-9][A-Za-z0-9_.-]*$')


def _attr(obj, *paths):
    """The first of the dotted attribute paths that obj has and that is not None."""
    for path in paths:
        cur = obj
        for part in path.split('.'):
            cur = getattr(cur, part, None)
            if cur is None:
                break
        if cur is not None:
            return cur
    return None


def _number(v):
    return '%.6g' % v


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout):
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self._timeout
        return conn


def node_alive(name, timeout=2.0):
    """Whether the ROS node `name` is alive: the master knows it and it answers on its API (a
    killed node stays registered until another takes its name)."""
    try:
        uri = rosgraph.Master(rospy.get_name()).lookupNode(name)
        xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(timeout)).getPid(rospy.get_name())
        return True
    except Exception:  # unknown to the master, unreachable, timed out
        return False


class _EnvError(Exception):
    """The wrapped env broke the interface (raised, or returned something unusable)."""


class _Slot:
    def __init__(self, env, stream):
        self.env = env
        self.stream = stream    # draws the seeds of resets with a negative seed
        self.started = False    # reset at least once
        self.end = None         # None while the episode runs; else why it ended
        self.step = 0           # steps of the current episode
        self.ret = 0.0          # its return so far
        self.episodes = 0       # episodes finished in this slot


class _Outcome:
    __slots__ = ('status', 'message', 'observation', 'reward', 'terminated', 'truncated', 'episode_step',
                 'info_keys', 'info_values')

    def __init__(self, status, message='', observation=(), reward=0.0, terminated=False, truncated=False,
                 episode_step=0, info_keys=(), info_values=()):
        self.status, self.message, self.observation = status, message, observation
        self.reward, self.terminated, self.truncated, self.episode_step = reward, terminated, truncated, episode_step
        self.info_keys, self.info_values = info_keys, info_values


class EnvServer:
    """The contract's services for `num_envs` envs made by `make_env()` (see the module's text).

    env_id: the task's name, as the trainer's bags and file names carry it (letters, digits and
    ._-). seed: the root of the slots' own seed streams (for resets with a negative seed).
    namespace: where the services go ('~': the node's private namespace, as the MuJoCo server).
    Needs an initialised rospy node; rospy.spin() (or serve()) keeps it answering.
    """

    def __init__(self, make_env, env_id, num_envs=1, max_episode_steps=None, action_low=None, action_high=None,
                 observation_dim=None, dt=None, seed=0, clip_actions=True, namespace='~'):
        if not isinstance(env_id, str) or not _ENV_ID.match(env_id):
            raise ValueError('env_id %r: give a name of letters, digits and ._- (it becomes part of file names), '
                             'for example PointReach-v0' % (env_id,))
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or not 1 <= num_envs <= MAX_SLOTS:
            raise ValueError('num_envs is %r: give an integer in [1, %d]' % (num_envs, MAX_SLOTS))
        if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed <= _SEED_LIMIT:
            raise ValueError('seed is %r: give an integer >= 0' % (seed,))
        if not callable(make_env):
            raise ValueError('make_env must be a callable that makes one env per slot (a class or a function), '
                             'got %r' % (make_env,))
        self.env_id = env_id
        self.clip_actions = bool(clip_actions)
        envs = [make_env() for _ in range(num_envs)]
        first = envs[0]

        low = action_low if action_low is not None else _attr(first, 'action_space.low', 'action_low')
        high = action_high if action_high is not None else _attr(first, 'action_space.high', 'action_high')
        if low is None or high is None:
            raise ValueError('the action box of %s is unknown: give the env action_space.low/high or '
                             'action_low/action_high, or pass action_low= and action_high=' % env_id)
        self.low = np.asarray(low, dtype=np.float64).ravel()
        self.high = np.asarray(high, dtype=np.float64).ravel()
        if self.low.size < 1 or self.low.size != self.high.size:
            raise ValueError('the action box has %d low and %d high bounds: give the same number, at least one'
                             % (self.low.size, self.high.size))
        for j in range(self.low.size):
            if not (math.isfinite(self.low[j]) and math.isfinite(self.high[j]) and self.low[j] < self.high[j]):
                raise ValueError('action dimension %d has low = %s, high = %s: the trainer needs finite bounds '
                                 'with low < high' % (j, _number(self.low[j]), _number(self.high[j])))
        self.act_dim = int(self.low.size)

        steps = max_episode_steps if max_episode_steps is not None else \
            _attr(first, 'max_episode_steps', 'spec.max_episode_steps')
        if steps is None or isinstance(steps, bool) or int(steps) != steps or not 1 <= int(steps) <= 2 ** 32 - 1:
            raise ValueError('max_episode_steps is %r: give the time limit, an integer >= 1 (the trainer runs every '
                             'episode until it terminates or is truncated)' % (steps,))
        self.max_episode_steps = int(steps)

        self.dt = float(dt if dt is not None else (_attr(first, 'dt') or 0.0))
        if not math.isfinite(self.dt) or self.dt < 0:
            raise ValueError('dt is %r: give the seconds per env step (>= 0; 0: unknown)' % (dt,))

        dim = observation_dim
        if dim is None:
            shape = _attr(first, 'observation_space.shape')
            dim = int(np.prod(shape)) if shape is not None else _attr(first, 'observation_dim')
        if dim is None:
            # one throwaway reset tells the size; the slot counts as never reset all the same
            try:
                dim = np.asarray(first.reset(0), dtype=np.float64).size
            except Exception as e:
                raise ValueError('the observation size of %s is unknown and reset(0) raised %s: %s; pass '
                                 'observation_dim=' % (env_id, type(e).__name__, e))
        if isinstance(dim, bool) or int(dim) != dim or int(dim) < 1:
            raise ValueError('observation_dim is %r: give an integer >= 1' % (dim,))
        self.obs_dim = int(dim)

        self.slots = [_Slot(env, np.random.default_rng([seed, i])) for i, env in enumerate(envs)]
        self.user = ''
        self.lock = threading.Lock()
        ns = namespace if namespace.endswith('/') or namespace == '~' else namespace + '/'
        self.episode_pub = rospy.Publisher(ns + 'episode', EpisodeSummary, queue_size=100)
        self.services = [rospy.Service(ns + 'get_spec', GetSpec, self.handle_get_spec),
                         rospy.Service(ns + 'reset', Reset, self.handle_reset),
                         rospy.Service(ns + 'step', Step, self.handle_step),
                         rospy.Service(ns + 'step_batch', StepBatch, self.handle_step_batch)]

    def shutdown(self):
        for s in self.services:
            s.shutdown()
        self.episode_pub.unregister()

    # --- the requests' checks -------------------------------------------------------------------

    def _claim(self, req):
        """'' when the caller may use the slots; else why not (another live node owns them)."""
        header = getattr(req, '_connection_header', None) or {}
        caller = header.get('callerid', '')
        if not caller or caller == self.user:
            return ''
        if self.user and node_alive(self.user):
            return ("this env server's slots are in use by %s (a second trainer would step the first one's "
                    "episodes): start an env server of its own for %s and set the client's ~env_server to it"
                    % (self.user, caller))
        if self.user:
            rospy.loginfo('%s: %s is gone; its slots go to %s', rospy.get_name(), self.user, caller)
        self.user = caller
        return ''

    def _check_index(self, index):
        if not 0 <= index < len(self.slots):
            return 'env_index %d is out of range: this server has %d slot(s), 0 .. %d' % (
                index, len(self.slots), len(self.slots) - 1)
        return ''

    def _check_can_step(self, slot):
        """(status, message) of a slot that cannot step, (OK, '') of one that can."""
        if not slot.started:
            return NEVER_RESET, 'env slot was never reset: call reset before the first step'
        if slot.end is not None:
            return EPISODE_OVER, ('the episode already ended (%s) after %d steps: call reset to start a new one'
                                  % (slot.end, slot.step))
        return OK, ''

    def _check_action(self, action):
        if len(action) != self.act_dim:
            return ('action has %d values but %s takes %d (action_dim): send one value per action dimension'
                    % (len(action), self.env_id, self.act_dim))
        for i, v in enumerate(action):
            if not math.isfinite(v):
                return ('action[%d] is %s: every action value must be a finite number (the box is [%s, %s])'
                        % (i, 'NaN' if math.isnan(v) else 'infinite', _number(self.low[i]), _number(self.high[i])))
        return ''

    def _observation(self, obs, what):
        try:
            o = np.asarray(obs, dtype=np.float64).ravel()
        except (TypeError, ValueError) as e:
            raise _EnvError('the env\'s %s returned an observation that is not a vector of numbers (%s)' % (what, e))
        if o.size != self.obs_dim:
            raise _EnvError('the env\'s %s returned %d observation values but %s has observation_dim %d'
                            % (what, o.size, self.env_id, self.obs_dim))
        return o

    # --- reset and step -------------------------------------------------------------------------

    def _reset(self, index, seed):
        """The first observation of a new episode in slot `index` (raises _EnvError)."""
        slot = self.slots[index]
        if seed >= 0:
            slot.stream = np.random.default_rng(seed)
        else:
            seed = int(slot.stream.integers(0, _SEED_LIMIT))
        try:
            try:
                obs = slot.env.reset(seed)
            except Exception as e:
                raise _EnvError('the env\'s reset(%d) raised %s: %s' % (seed, type(e).__name__, e))
            o = self._observation(obs, 'reset(%d)' % seed)
            if not np.all(np.isfinite(o)):
                raise _EnvError('the env\'s reset(%d) returned a non-finite observation %s' % (seed, o.tolist()))
        except _EnvError:
            # the env may have changed its state: the slot's episode (if any) cannot go on
            slot.end, slot.step = 'error: reset failed', 0
            raise
        slot.started, slot.end, slot.step, slot.ret = True, None, 0, 0.0
        return o

    def _step(self, index, action):
        """One step of a slot that can step, with a checked action: an _Outcome (OK, DIVERGED, or
        BAD_REQUEST when the env broke the interface)."""
        slot = self.slots[index]
        a = np.asarray(action, dtype=np.float64)
        if self.clip_actions:
            a = np.clip(a, self.low, self.high)
        slot.step += 1
        try:
            result = slot.env.step(a)
            try:
                obs, reward, terminated, truncated, info = result
            except (TypeError, ValueError):
                raise _EnvError('the env\'s step returned %r, not (observation, reward, terminated, truncated, info)'
                                % (type(result).__name__,))
            o = self._observation(obs, 'step')
            reward = float(reward)
        except Exception as e:
            slot.end = 'error: step raised %s' % type(e).__name__
            why = str(e) if isinstance(e, _EnvError) else 'the env\'s step raised %s: %s' % (type(e).__name__, e)
            return _Outcome(BAD_REQUEST, why + ' (the slot\'s episode is over)')
        keys, values = [], []
        if isinstance(info, dict):
            for k, v in info.items():
                if isinstance(v, (str, bytes)):
                    continue
                try:
                    values.append(float(v))
                except (TypeError, ValueError):
                    continue
                keys.append(str(k))
        if not (math.isfinite(reward) and np.all(np.isfinite(o))):
            # as the MuJoCo server: the transition is meaningless, it earns nothing and ends the
            # episode as truncated
            slot.end = 'diverged: non-finite reward or observation at step %d' % slot.step
            out = _Outcome(DIVERGED, slot.end, np.nan_to_num(o, nan=0.0, posinf=0.0, neginf=0.0), 0.0, False, True,
                           slot.step, keys, values)
        else:
            terminated = bool(terminated)
            truncated = not terminated and (bool(truncated) or slot.step >= self.max_episode_steps)
            if terminated:
                slot.end = 'terminated'
            elif truncated:
                slot.end = 'time_limit' if slot.step >= self.max_episode_steps else 'truncated'
            out = _Outcome(OK, '', o, reward, terminated, truncated, slot.step, keys, values)
        slot.ret += out.reward
        if slot.end is not None:
            self._publish_episode(index)
        return out

    def _publish_episode(self, index):
        slot = self.slots[index]
        m = EpisodeSummary()
        m.header.stamp = rospy.Time.now()
        m.env_index = index
        m.episode = slot.episodes
        m.return_ = slot.ret
        m.length = slot.step
        m.terminated = slot.end == 'terminated'
        m.truncated = not m.terminated
        m.reason = slot.end
        slot.episodes += 1
        self.episode_pub.publish(m)

    # --- the services -----------------------------------------------------------------------------

    def handle_get_spec(self, req):
        r = GetSpecResponse()
        r.env_id = self.env_id
        r.observation_dim = self.obs_dim
        r.action_dim = self.act_dim
        r.action_low = self.low.tolist()
        r.action_high = self.high.tolist()
        r.max_episode_steps = self.max_episode_steps
        r.dt = self.dt
        r.num_envs = len(self.slots)
        # MuJoCo's fields: no physics state to get or set here
        r.nq = r.nv = 0
        r.contact_forces = ''
        r.frame_skip = 1
        r.timestep = self.dt
        return r

    def handle_reset(self, req):
        r = ResetResponse()
        with self.lock:
            r.message = self._claim(req) or self._check_index(req.env_index)
            if r.message:
                return r
            try:
                r.observation = self._reset(req.env_index, req.seed).tolist()
            except _EnvError as e:
                r.message = str(e)
                return r
            r.success = True
        return r

    def handle_step(self, req):
        r = StepResponse()
        r.status = BAD_REQUEST
        with self.lock:
            r.message = self._claim(req) or self._check_index(req.env_index)
            if r.message:
                return r
            status, why = self._check_can_step(self.slots[req.env_index])
            if why:
                r.status, r.message = status, why
                return r
            r.message = self._check_action(req.action)
            if r.message:
                return r
            out = self._step(req.env_index, req.action)
        r.status, r.message = out.status, out.message
        r.success = out.status in (OK, DIVERGED)
        if r.success:
            r.observation = out.observation.tolist()
            r.reward = out.reward
            r.terminated, r.truncated = out.terminated, out.truncated
            r.episode_step = out.episode_step
            r.info_keys, r.info_values = out.info_keys, out.info_values
        return r

    def handle_step_batch(self, req):
        r = StepBatchResponse()
        r.status = BAD_REQUEST
        n, na, no = len(self.slots), self.act_dim, self.obs_dim
        with self.lock:
            r.message = self._claim(req)
            if r.message:
                return r
            if req.active and len(req.active) != n:
                r.message = ('active has %d flags but this server has %d slots: send one flag per slot, or none to '
                             'step every slot' % (len(req.active), n))
                return r
            active = [bool(x) for x in req.active] if req.active else [True] * n
            if len(req.actions) != n * na:
                r.message = ('actions has %d values but the batch needs num_envs x action_dim = %d x %d = %d '
                             '(row-major, slot 0 first)' % (len(req.actions), n, na, n * na))
                return r
            # the whole batch is checked before any slot steps
            for i in range(n):
                if not active[i]:
                    continue
                status, why = self._check_can_step(self.slots[i])
                if not why:
                    status, why = BAD_REQUEST, self._check_action(req.actions[i * na:(i + 1) * na])
                if why:
                    r.status, r.message = status, 'env slot %d: %s' % (i, why)
                    return r
            obs = np.zeros(n * no)
            r.rewards = [0.0] * n
            r.terminated, r.truncated, r.diverged = [False] * n, [False] * n, [False] * n
            r.episode_steps = [0] * n
            diverged = []
            for i in range(n):
                if not active[i]:
                    continue
                out = self._step(i, req.actions[i * na:(i + 1) * na])
                if out.status == BAD_REQUEST:
                    # the env broke the interface: the slots before this one have stepped
                    r.message = 'env slot %d: %s' % (i, out.message)
                    return r
                obs[i * no:(i + 1) * no] = out.observation
                r.rewards[i] = out.reward
                r.terminated[i], r.truncated[i] = out.terminated, out.truncated
                r.episode_steps[i] = out.episode_step
                if out.status == DIVERGED:
                    r.diverged[i] = True
                    diverged.append('env slot %d: %s' % (i, out.message))
        r.observations = obs.tolist()
        r.success = True
        r.status = DIVERGED if diverged else OK
        r.message = '; '.join(diverged)
        return r


class GymnasiumAdapter:
    """A Gymnasium env (reset(seed=...) -> (observation, info)) in the shape EnvServer expects:

        serve(lambda: GymnasiumAdapter(gymnasium.make('Pendulum-v1')), env_id='Pendulum-v1')
    """

    def __init__(self, env):
        self.env = env
        self.action_space = env.action_space
        self.observation_space = env.observation_space
        self.max_episode_steps = _attr(env, 'spec.max_episode_steps')
        self.dt = _attr(env, 'unwrapped.dt', 'dt') or 0.0

    def reset(self, seed):
        observation, _info = self.env.reset(seed=int(seed))
        return observation

    def step(self, action):
        return self.env.step(action)


def _int_param(name, default, low, high):
    value = rospy.get_param(name, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ValueError('parameter %s is %r: give an integer in [%d, %d]' % (rospy.resolve_name(name), value, low,
                                                                             high))
    return value


def serve(make_env, env_id, node_name='env', num_envs=1, seed=0, **kwargs):
    """Start a node (unless one is started; __name:= renames it) serving make_env()'s envs as
    env_id with the contract's services, and answer until shutdown. ~num_envs and ~seed override
    the defaults given here; the other arguments are EnvServer's. A bad argument or parameter
    ends the process with exit status 1 and the reason."""
    if not rospy.core.is_initialized():
        rospy.init_node(node_name)
    try:
        num_envs = _int_param('~num_envs', num_envs, 1, MAX_SLOTS)
        seed = _int_param('~seed', seed, 0, 2 ** 31 - 1)
        server = EnvServer(make_env, env_id, num_envs=num_envs, seed=seed, **kwargs)
    except ValueError as e:
        rospy.logfatal('%s: %s', rospy.get_name(), e)
        sys.exit(1)
    rospy.loginfo('%s: serving %s (%d slot(s), observation_dim %d, action_dim %d, time limit %d steps)',
                  rospy.get_name(), env_id, num_envs, server.obs_dim, server.act_dim, server.max_episode_steps)
    rospy.spin()
    return server
