"""Helpers shared by the sweep tool's tests: paths, the tools as subprocesses, bag checks, and a
decoy ROS master that proves the runs never use the master ROS_MASTER_URI names."""
import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client

TEST_DIR = os.path.dirname(os.path.abspath(__file__))
PKG_DIR = os.path.dirname(os.path.dirname(TEST_DIR))
SCRIPTS_DIR = os.path.join(PKG_DIR, 'scripts')
SRC_DIR = os.path.join(PKG_DIR, 'src')
TINY_SPEC = os.path.join(TEST_DIR, 'tiny.yaml')

# the tools' tests library completes PYTHONPATH for ctest's cached environment
sys.path.insert(0, os.path.join(PKG_DIR, 'test', 'tools'))
import tools_testlib  # noqa: E402,F401

if SRC_DIR not in sys.path:
    sys.path.insert(0, SRC_DIR)


def tool_env(extra=None):
    env = dict(os.environ)
    env['PYTHONPATH'] = SRC_DIR + os.pathsep + env.get('PYTHONPATH', '')
    env['PATH'] = '/usr/bin:' + env.get('PATH', '')
    env['ROS_HOSTNAME'] = 'localhost'
    env.update(extra or {})
    return env


def tool_cmd(name, *args):
    return [sys.executable, os.path.join(SCRIPTS_DIR, name)] + [str(a) for a in args]


def run_tool(name, *args, timeout=300, env=None):
    return subprocess.run(tool_cmd(name, *args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True, env=env or tool_env(), timeout=timeout)


def sha256(path):
    with open(path, 'rb') as f:
        return hashlib.sha256(f.read()).hexdigest()


def free_port():
    s = socket.socket()
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


class DecoyMaster:
    """A rosmaster on a free port that ROS_MASTER_URI points at during a test: a run that used
    the environment's master instead of its own would register its nodes here."""

    def __init__(self):
        self.port = free_port()
        self.uri = 'http://localhost:%d' % self.port
        self.proc = subprocess.Popen(['rosmaster', '--core', '-p', str(self.port)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     start_new_session=True)
        proxy = xmlrpc.client.ServerProxy(self.uri)
        end = time.time() + 30
        while time.time() < end:
            try:
                if proxy.getPid('/test')[0] == 1:
                    return
            except OSError:
                time.sleep(0.1)
        raise RuntimeError('the decoy master did not start')

    def nodes(self):
        """Every node that ever registered a topic or service on the decoy."""
        code, _, state = xmlrpc.client.ServerProxy(self.uri).getSystemState('/test')
        names = set()
        for group in state:
            for _, nodes in group:
                names.update(nodes)
        return names - {'/test'}

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)


def generations(bag_path):
    """(fitness (generation, index) pairs, learning-curve generations) of a run bag."""
    import rosbag
    fit, curve = [], []
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _ in bag.read_messages(topics=['/cemsac/fitness',
                                                       '/cemsac/learning_curve']):
            if topic == '/cemsac/fitness':
                fit.append((int(msg.generation), int(msg.index)))
            else:
                curve.append(int(msg.generation))
    return fit, curve


def sessions(bag_path):
    path = bag_path[:-4] + '.run/sessions.jsonl'
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def wait_for(predicate, timeout, period=0.2):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(period)
    return False
