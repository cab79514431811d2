"""The live_plot node: re-renders a PNG of one run as its messages arrive.

Subscribes every run topic (/cemsac/config, /cemsac/learning_curve, /cemsac/fitness,
/cemsac/status, /cemsac/episode, /cemsac/run_end), from a training run or from `rosbag play` of
a run bag; subscribing to all six lets `rosbag play --wait-for-subscribers` (replay.launch)
hold the replay until this node is connected, so that no message is missed. Every ~period s,
if something arrived, it renders plotting.live_figure to ~output (atomically: temporary file,
then os.replace), and once more when the node shuts down, so the file always ends complete.

A /cemsac/config with a new run_id (another run, or a replay started again) clears the plot.

The node subscribes with rospy.AnyMsg and decodes each connection with the message definition
its publisher sends (for `rosbag play`: the one stored in the bag), reading fields by name, as
the offline tools read bags. So a bag recorded with an older or newer cemsac_msgs still replays
(a typed subscriber would be refused for its different md5sum, and rosbag play's
--wait-for-subscribers would then wait forever); a field the plot needs but the messages lack
is logged once per topic and the message skipped.

Parameters:
  ~output (string, default $ROS_HOME/cemsac/live_plot.png)  the PNG to write
  ~period (double, 2.0)    seconds between re-renders (at least 0.1)
  ~dpi (double, 100)       resolution; ~width, ~height (double, 8 x 5) inches
  ~fitness (bool, true)    scatter the individual fitness values (subscribed to either way)
  ~max_fitness (int, 200000) fitness points kept (the oldest are dropped beyond)
"""

import os
import threading

from .plotting import live_figure, save_figure


class Decoder(object):
    """Decode rospy.AnyMsg messages with the definition their connection carries.

    The local class is used when its md5sum matches; otherwise a class is generated from the
    connection header's message_definition (genpy.dynamic, as rosbag does), cached per
    (type, md5sum).
    """

    def __init__(self):
        self.classes = {}

    def decode(self, anymsg):
        header = getattr(anymsg, '_connection_header', None) or {}
        key = (header.get('type', ''), header.get('md5sum', ''))
        cls = self.classes.get(key)
        if cls is None:
            cls = self.classes[key] = self._class(*key, header.get('message_definition', ''))
        msg = cls()
        msg.deserialize(anymsg._buff)
        return msg

    @staticmethod
    def _class(msg_type, md5sum, definition):
        import genpy.dynamic
        import roslib.message
        try:
            local = roslib.message.get_message_class(msg_type)
        except Exception:
            local = None
        if local is not None and (local._md5sum == md5sum or not definition):
            return local
        if not definition:
            raise ValueError('no message definition for %s (md5sum %s) in the connection '
                             'header' % (msg_type, md5sum))
        return genpy.dynamic.generate_dynamic(msg_type, definition)[msg_type]


def default_output():
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(ros_home, 'cemsac', 'live_plot.png')


class LivePlot(object):
    """The plot's state; callbacks may run on any thread, render() on the main one."""

    def __init__(self, output, dpi=100.0, figsize=(8.0, 5.0), with_fitness=True,
                 max_fitness=200000):
        self.output = output
        self.dpi = dpi
        self.figsize = figsize
        self.with_fitness = with_fitness
        self.max_fitness = max_fitness
        self.lock = threading.Lock()
        self.config = None
        self.curve = []
        self.fitness = []
        self.end = None
        self.status = None
        self.episodes = 0
        self.dirty = True   # render an empty "waiting" plot at once
        self.renders = 0

    def _reset(self):
        self.curve, self.fitness, self.end, self.status, self.episodes = [], [], None, None, 0

    def on_config(self, msg):
        with self.lock:
            if self.config is not None and getattr(msg, 'run_id', '') != self.config['run_id']:
                self._reset()
            self.config = {'run_id': getattr(msg, 'run_id', ''),
                           'env_id': getattr(msg, 'env_id', '?'),
                           'algo': getattr(msg, 'algo', ''),
                           'profile': getattr(msg, 'profile', ''),
                           'seed': getattr(msg, 'seed', '?'),
                           'budget': int(getattr(msg, 'budget', 0))}
            self.dirty = True

    def on_curve(self, msg):
        with self.lock:
            self.curve.append((int(msg.total_steps), float(msg.return_mean),
                               float(getattr(msg, 'return_std', 0.0))))
            self.dirty = True

    def on_fitness(self, msg):
        if not self.with_fitness:
            return
        with self.lock:
            self.fitness.append((int(msg.total_steps), float(msg.fitness),
                                 str(getattr(msg, 'origin', ''))))
            if len(self.fitness) > self.max_fitness:
                del self.fitness[:len(self.fitness) - self.max_fitness]
            self.dirty = True

    def on_status(self, msg):
        with self.lock:
            self.status = {'phase': str(getattr(msg, 'phase', '')),
                           'total_steps': int(getattr(msg, 'total_steps', 0)),
                           'steps_per_second': float(getattr(msg, 'steps_per_second', 'nan')),
                           'eta_seconds': float(getattr(msg, 'eta_seconds', 'nan'))}
            self.dirty = True

    def on_episode(self, msg):
        with self.lock:
            self.episodes += 1

    def on_end(self, msg):
        with self.lock:
            self.end = {'finished': bool(msg.finished), 'reason': str(getattr(msg, 'reason', '')),
                        'total_steps': int(getattr(msg, 'total_steps', 0))}
            self.dirty = True

    def render(self, force=False):
        """Write the PNG if anything changed (or force). Returns True when it wrote."""
        with self.lock:
            if not (self.dirty or force):
                return False
            config = dict(self.config) if self.config else None
            curve = list(self.curve)
            fitness = list(self.fitness) if self.with_fitness else []
            end = dict(self.end) if self.end else None
            status = dict(self.status) if self.status else None
            if status is not None:
                status['episodes'] = self.episodes
            self.dirty = False
        fig = live_figure(config, curve, fitness, end, status=status, figsize=self.figsize)
        save_figure(fig, self.output, self.dpi)
        self.renders += 1
        return True


def main(argv=None):
    import rospy

    rospy.init_node('live_plot', argv=argv)
    output = os.path.expanduser(str(rospy.get_param('~output', default_output())))
    period = max(0.1, float(rospy.get_param('~period', 2.0)))
    dpi = float(rospy.get_param('~dpi', 100.0))
    figsize = (float(rospy.get_param('~width', 8.0)), float(rospy.get_param('~height', 5.0)))
    with_fitness = bool(rospy.get_param('~fitness', True))
    max_fitness = int(rospy.get_param('~max_fitness', 200000))
    if dpi <= 0 or figsize[0] <= 0 or figsize[1] <= 0:
        rospy.logfatal('live_plot: ~dpi, ~width and ~height must be positive')
        return 1
    try:
        os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    except OSError as e:
        rospy.logfatal('live_plot: cannot create the folder of ~output %s: %s', output, e)
        return 1

    plot = LivePlot(output, dpi=dpi, figsize=figsize, with_fitness=with_fitness,
                    max_fitness=max_fitness)
    decoder = Decoder()
    reported = set()

    def subscriber(topic, handler, queue_size):
        def callback(anymsg):
            try:
                handler(decoder.decode(anymsg))
            except Exception as e:  # a message of another layout: say so once per topic
                if topic not in reported:
                    reported.add(topic)
                    rospy.logerr('live_plot: cannot use the %s messages (%s: %s); they are '
                                 'skipped', topic, type(e).__name__, e)
        return rospy.Subscriber(topic, rospy.AnyMsg, callback, queue_size=queue_size)

    # the topics the plot needs first; status and episode (only subscribed so that
    # `rosbag play --wait-for-subscribers` waits for this node) last
    subs = [subscriber('/cemsac/config', plot.on_config, 10),
            subscriber('/cemsac/learning_curve', plot.on_curve, 1000),
            subscriber('/cemsac/fitness', plot.on_fitness, 10000),
            subscriber('/cemsac/run_end', plot.on_end, 10),
            subscriber('/cemsac/status', plot.on_status, 10),
            subscriber('/cemsac/episode', plot.on_episode, 10000)]
    rospy.loginfo('live_plot: writing %s every %.1f s while messages arrive', output, period)

    def render():
        try:
            plot.render()
        except Exception as e:  # keep running: a full disk may clear up
            rospy.logerr_throttle(30.0, 'live_plot: cannot write %s: %s' % (output, e))

    while not rospy.is_shutdown():
        try:
            rospy.sleep(period)
        except rospy.ROSInterruptException:
            break
        render()
    # the last messages may have arrived after the last render
    for sub in subs:
        sub.unregister()
    plot.dirty = True
    render()
    with plot.lock:
        n_curve, n_fit = len(plot.curve), len(plot.fitness)
    rospy.loginfo('live_plot: wrote %s (%d learning-curve points, %d fitness values)',
                  output, n_curve, n_fit)
    return 0
