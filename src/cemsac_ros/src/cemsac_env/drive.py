"""drive_env: a policy node drives an env server's episodes, with no trainer present
(launch/deploy.launch). It stands where a robot's controller stands: it takes the env's
observation, asks the policy for an action (on policy_node's ~observation -> ~action topics, or
its ~act service), applies it with ~step, and repeats until the episode ends; then it prints the
episode's return and length.

Parameters (private):
  env_server  the env server's namespace (/env)
  policy      policy_node's namespace (/policy)
  mode        topic (~observation -> ~action, matched by header.stamp) or service (~act)
  episodes    how many episodes (3), 1..100000
  seeds       the episodes' reset seeds, as text: "3, 17, 29" or "[3, 17, 29]" (one per episode;
              "" or "[]": 0, 1, 2, ...). Text because a seed is up to 63 bits and the parameter
              server's integers are 32. cemsac_evaluate prints its episodes' seeds: the same seeds
              give the same episodes.
  timeout     seconds to wait for one action or one env call (10)
Exit status: 0 done; 1 a bad parameter, no env server or policy, a refused call or a timeout.
"""
import math
import sys
import threading
import time

import rospy

from cemsac_msgs.msg import Action, Observation
from cemsac_msgs.srv import Act, GetSpec, Reset, Step

KNOWN = ('env_server', 'policy', 'mode', 'episodes', 'seeds', 'timeout')


class DriveError(Exception):
    """What stops the drive; str() says what was wrong and how to fix it."""


def _params():
    ns = rospy.get_name() + '/'
    for name in rospy.get_param_names():
        if name.startswith(ns) and name[len(ns):] not in KNOWN:
            raise DriveError('unknown parameter ~%s: drive_env reads %s'
                             % (name[len(ns):], ', '.join('~' + k for k in KNOWN)))
    p = dict(env_server=rospy.get_param('~env_server', '/env'),
             policy=rospy.get_param('~policy', '/policy'),
             mode=rospy.get_param('~mode', 'topic'),
             episodes=rospy.get_param('~episodes', 3),
             seeds=rospy.get_param('~seeds', []),
             timeout=rospy.get_param('~timeout', 10.0))
    if p['mode'] not in ('topic', 'service'):
        raise DriveError('parameter ~mode is %r: choose topic or service' % (p['mode'],))
    if isinstance(p['episodes'], bool) or not isinstance(p['episodes'], int) \
            or not 1 <= p['episodes'] <= 100000:
        raise DriveError('parameter ~episodes must be an integer in [1, 100000], got %r'
                         % (p['episodes'],))
    seeds = p['seeds']
    if isinstance(seeds, str):
        try:
            seeds = [int(s) for s in seeds.strip().strip('[]').split(',') if s.strip()]
        except ValueError:
            seeds = None
    if not isinstance(seeds, list) or any(isinstance(s, bool) or not isinstance(s, int)
                                          or not 0 <= s < 2 ** 63 for s in seeds):
        raise DriveError('parameter ~seeds is %r: give the seeds as text, integers in [0, 2^63) '
                         'separated by commas ("3, 17, 29")' % (p['seeds'],))
    if seeds and len(seeds) != p['episodes']:
        raise DriveError('parameter ~seeds has %d seeds for %d episodes: give one per episode, '
                         'or none' % (len(seeds), p['episodes']))
    p['seeds'] = seeds or list(range(p['episodes']))
    if isinstance(p['timeout'], bool) or not isinstance(p['timeout'], (int, float)) \
            or not 0 < p['timeout'] <= 86400:
        raise DriveError('parameter ~timeout must be a number of seconds in (0, 86400], got %r'
                         % (p['timeout'],))
    return p


class TopicPolicy:
    """policy_node's topics: one Observation out, the Action with the same header.stamp back
    (not header.seq: every ROS 1 publisher renumbers it)."""

    def __init__(self, ns, timeout):
        self.timeout = timeout
        self.cond = threading.Condition()
        self.latest = None
        self.pub = rospy.Publisher(ns + '/observation', Observation, queue_size=1)
        self.sub = rospy.Subscriber(ns + '/action', Action, self._on_action, tcp_nodelay=True)
        end = time.time() + timeout
        while (self.pub.get_num_connections() == 0 or self.sub.get_num_connections() == 0) \
                and time.time() < end and not rospy.is_shutdown():
            time.sleep(0.02)
        if self.pub.get_num_connections() == 0 or self.sub.get_num_connections() == 0:
            raise DriveError('no policy node on %s/observation and %s/action within %g s: start '
                             'policy_node in namespace %s' % (ns, ns, timeout, ns))
        self.seq = 0
        self.last_stamp = rospy.Time(0)

    def _on_action(self, msg):
        with self.cond:
            self.latest = msg
            self.cond.notify_all()

    def __call__(self, obs):
        self.seq += 1
        m = Observation()
        # a stamp of its own for each observation (the clock may not move between two)
        stamp = rospy.Time.now()
        if stamp <= self.last_stamp:
            stamp = self.last_stamp + rospy.Duration(0, 1)
        self.last_stamp = m.header.stamp = stamp
        m.observation = obs
        with self.cond:
            self.pub.publish(m)
            end = time.time() + self.timeout
            while self.latest is None or self.latest.header.stamp != stamp:
                left = end - time.time()
                if left <= 0 or rospy.is_shutdown():
                    raise DriveError('no action for observation %d within %g s (see policy_node\'s '
                                     'log: it refuses observations of the wrong size)'
                                     % (self.seq, self.timeout))
                self.cond.wait(left)
            return list(self.latest.action)


class ServicePolicy:
    """policy_node's ~act service, over one persistent connection."""

    def __init__(self, ns, timeout):
        try:
            rospy.wait_for_service(ns + '/act', timeout)
        except rospy.ROSException:
            raise DriveError('no policy node serves %s/act within %g s: start policy_node in '
                             'namespace %s' % (ns, timeout, ns))
        self.act = rospy.ServiceProxy(ns + '/act', Act, persistent=True)

    def __call__(self, obs):
        r = self.act(obs)
        if not r.success:
            raise DriveError('the policy refused the observation: %s' % r.message)
        return list(r.action)


def drive(p):
    env = p['env_server']
    try:
        rospy.wait_for_service(env + '/get_spec', p['timeout'])
    except rospy.ROSException:
        raise DriveError('no env server answers %s/get_spec within %g s: start one (roslaunch '
                         'mujoco_env_server env_server.launch) or set ~env_server'
                         % (env, p['timeout']))
    spec = rospy.ServiceProxy(env + '/get_spec', GetSpec)()
    reset = rospy.ServiceProxy(env + '/reset', Reset, persistent=True)
    step = rospy.ServiceProxy(env + '/step', Step, persistent=True)
    policy = (TopicPolicy if p['mode'] == 'topic' else ServicePolicy)(p['policy'], p['timeout'])
    print('driving %s with the policy at %s (%s) for %d episodes'
          % (spec.env_id, p['policy'], p['mode'], p['episodes']), flush=True)
    returns = []
    for i, seed in enumerate(p['seeds']):
        r = reset(0, seed)
        if not r.success:
            raise DriveError('%s/reset refused: %s' % (env, r.message))
        obs, ret, length = list(r.observation), 0.0, 0
        while not rospy.is_shutdown():
            s = step(0, policy(obs))
            if not s.success:
                raise DriveError('%s/step refused the action: %s' % (env, s.message))
            ret += s.reward
            length += 1
            obs = list(s.observation)
            if s.terminated or s.truncated:
                break
        print('episode %d: return %.3f, length %d, seed %d' % (i, ret, length, seed), flush=True)
        returns.append(ret)
    mean = sum(returns) / len(returns)
    sd = math.sqrt(sum((r - mean) ** 2 for r in returns) / len(returns))
    print('mean return %.3f +- %.3f over %d episodes' % (mean, sd, len(returns)), flush=True)


def main(argv=None):
    rospy.init_node('drive_env', argv=argv)
    try:
        drive(_params())
    except DriveError as e:
        rospy.logfatal('drive_env: %s', e)
        return 1
    except rospy.ServiceException as e:
        rospy.logfatal('drive_env: a service call failed: %s (did the env server or the policy '
                       'node stop?)', e)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
