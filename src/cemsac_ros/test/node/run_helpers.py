"""Helpers for the trainer rostests: launching train.launch or the nodes as child processes,
collecting the trainer's topics, and reading run bags."""
import os
import signal
import subprocess
import tempfile
import threading
import time

import rosbag
import rospy
from cemsac_msgs.msg import Fitness, LearningCurve, TrainerStatus


class Collector:
    """Subscribes to the trainer's topics and keeps every message."""

    def __init__(self):
        self.lock = threading.Lock()
        self.fitness, self.curve, self.status = [], [], []
        rospy.Subscriber('/cemsac/fitness', Fitness, self._add(self.fitness), queue_size=1000)
        rospy.Subscriber('/cemsac/learning_curve', LearningCurve, self._add(self.curve), queue_size=1000)
        rospy.Subscriber('/cemsac/status', TrainerStatus, self._add(self.status), queue_size=1000)

    def _add(self, store):
        def cb(msg):
            with self.lock:
                store.append(msg)
        return cb

    def wait_for(self, predicate, timeout):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                if predicate(self):
                    return True
            time.sleep(0.1)
        return False


def launch(*args, log=None):
    """roslaunch cemsac_ros train.launch ARGS... in its own process group."""
    cmd = ['roslaunch', '--wait', 'cemsac_ros', 'train.launch'] + list(args)
    return subprocess.Popen(cmd, stdout=log or subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def node(pkg, exe, *args, log=None):
    return subprocess.Popen(['rosrun', pkg, exe] + list(args), stdout=log or subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def _parent(pid):
    try:
        with open('/proc/%d/stat' % pid) as f:
            return int(f.read().rsplit(')', 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return 0


def pid_of(pattern, ancestor):
    """The pid of the process matching pattern (pgrep -f) that descends from the process
    `ancestor` (a Popen), so that another run on the same machine is never picked."""
    out = subprocess.run(['pgrep', '-f', pattern], capture_output=True, text=True).stdout.split()
    for p in (int(x) for x in out):
        q = p
        while q > 1:
            if q == ancestor.pid:
                return p
            q = _parent(q)
    return None


def stop(proc, sig=signal.SIGINT, timeout=60):
    if proc.poll() is None:
        os.killpg(proc.pid, sig)
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        return proc.wait()


def read_bag(path):
    """{topic: [messages]} of a run bag; reindexes a copy first if needed (as a user would)."""
    try:
        bag = rosbag.Bag(path)
    except rosbag.ROSBagUnindexedException:
        tmp = tempfile.mkdtemp()
        subprocess.check_call(['rosbag', 'reindex', '--output-dir', tmp, path], stdout=subprocess.DEVNULL)
        bag = rosbag.Bag(os.path.join(tmp, os.path.basename(path)))
    out = {}
    with bag:
        for topic, msg, _ in bag.read_messages():
            out.setdefault(topic, []).append(msg)
    return out
