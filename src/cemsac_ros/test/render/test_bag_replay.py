#!/usr/bin/python3
"""rostest: replay from a bag gives the same TF as live for the same steps.

Steps a live env server (Hopper-v3, every step viewed) with random actions, recording its /tf and
its /env/state (the states carry qpos). Writes the states to a bag as evaluate.launch does (with
/cemsac/evaluated_run naming the task), plays it through replay.launch view:=true (rosbag play,
state_view; no rviz) and compares every replayed transform with the live one of the same stamp:
equal to the last bit. render_bag then renders the bag: one frame per state, and a bag of another
task (by --env) is refused."""
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from tf2_msgs.msg import TFMessage

from cemsac_msgs.msg import EnvState, RunConfig
from cemsac_msgs.srv import Reset, Step


class TfLog:
    def __init__(self):
        self.lock = threading.Lock()
        self.msgs = []

    def __call__(self, m):
        with self.lock:
            self.msgs.append((time.time(), m))

    def since(self, t0):
        with self.lock:
            return [m for (t, m) in self.msgs if t >= t0]


def key(tf_msg):
    return {(t.header.frame_id, t.child_frame_id): (t.transform.translation.x, t.transform.translation.y,
                                                    t.transform.translation.z, t.transform.rotation.w,
                                                    t.transform.rotation.x, t.transform.rotation.y,
                                                    t.transform.rotation.z) for t in tf_msg.transforms}


class BagReplay(unittest.TestCase):
    def test_replay_matches_live_and_renders(self):
        tf_log, states = TfLog(), []
        rospy.Subscriber('/tf', TFMessage, tf_log, queue_size=1000)
        rospy.Subscriber('/env/state', EnvState, states.append, queue_size=1000)
        rospy.wait_for_service('/env/reset', timeout=30)
        reset = rospy.ServiceProxy('/env/reset', Reset, persistent=True)
        step = rospy.ServiceProxy('/env/step', Step, persistent=True)
        end = time.time() + 20  # both subscriptions connected
        while time.time() < end and (rospy.get_published_topics() is None or
                                     not self._connected('/tf') or not self._connected('/env/state')):
            time.sleep(0.1)
        time.sleep(0.5)
        self.assertTrue(reset(0, 5).success)
        rng = random.Random(1)
        n = 0
        while n < 60:
            r = step(0, [rng.uniform(-1, 1) for _ in range(3)])
            self.assertTrue(r.success, r.message)
            n += 1
            if r.terminated or r.truncated:
                break
        time.sleep(1.0)
        states = list(states)  # the live ones (the replay publishes /env/state again)
        self.assertEqual(len(states), n)
        live = {}
        for m in tf_log.since(0):
            if m.transforms:
                live[m.transforms[0].header.stamp] = key(m)
        for s in states:
            self.assertIn(s.header.stamp, live, 'no live TF for a step')
        self.assertEqual(len(states[0].qpos), 6)
        # control: the poses of different steps differ (the comparison below can fail)
        self.assertNotEqual(live[states[0].header.stamp], live[states[-1].header.stamp])

        tmp = tempfile.mkdtemp(prefix='bag_replay_test_')
        try:
            bag_path = os.path.join(tmp, 'states.bag')
            with rosbag.Bag(bag_path, 'w') as bag:
                c = RunConfig(env_id='Hopper-v3', run_id='bag_replay_test', algo='none')
                c.header.stamp = states[0].header.stamp
                bag.write('/cemsac/evaluated_run', c, states[0].header.stamp)
                for s in states:
                    bag.write('/env/state', s, s.header.stamp)

            t0 = time.time()
            log = open(os.path.join(tmp, 'replay.log'), 'w')
            p = subprocess.Popen(['roslaunch', 'cemsac_ros', 'replay.launch', 'bag:=' + bag_path, 'view:=true',
                                  'rviz:=false', 'rate:=5', 'delay:=1'], stdout=log, stderr=subprocess.STDOUT)
            try:
                end = time.time() + 60  # the launch stays up after the bag (keep_alive): wait for the poses
                while time.time() < end and len([m for m in tf_log.since(t0) if m.transforms]) < len(states):
                    self.assertIsNone(p.poll(), 'replay.launch ended early')
                    time.sleep(0.1)
                time.sleep(0.5)
            finally:
                p.send_signal(signal.SIGINT)  # roslaunch by its pid
                p.wait(timeout=30)
                log.close()
            replayed = [m for m in tf_log.since(t0) if m.transforms]
            self.assertEqual(len(replayed), len(states), 'one replayed TF per recorded state: ' +
                             open(os.path.join(tmp, 'replay.log')).read()[-2500:])
            for m in replayed:
                stamp = m.transforms[0].header.stamp
                self.assertIn(stamp, live)
                self.assertEqual(key(m), live[stamp])  # bit for bit

            # render_bag: a frame per state (--every 1), the size asked
            video = os.path.join(tmp, 'states.mp4')
            exe = subprocess.check_output(['catkin_find', '--first-only', 'cemsac_ros', 'render_bag'], text=True).strip()
            r = subprocess.run([exe, bag_path, '-o', video, '--every', '1', '--width', '160', '--height', '120'],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            info = json.loads(subprocess.check_output(
                ['ffprobe', '-v', 'error', '-count_frames', '-select_streams', 'v:0', '-show_entries',
                 'stream=width,height,nb_read_frames', '-of', 'json', video], text=True))['streams'][0]
            self.assertEqual(int(info['nb_read_frames']), len(states))
            self.assertEqual((int(info['width']), int(info['height'])), (160, 120))
            # the same bag as another task: refused, no file
            wrong = os.path.join(tmp, 'wrong.mp4')
            r = subprocess.run([exe, bag_path, '-o', wrong, '--env', 'Ant-v3'], capture_output=True, text=True,
                               timeout=60)
            self.assertEqual(r.returncode, 1)
            self.assertIn('has 6 qpos values but Ant-v3 has nq=15', r.stderr)
            self.assertFalse(os.path.exists(wrong))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    def _connected(self, topic):
        for t, _ in rospy.get_published_topics():
            if t == topic:
                return True
        return False


if __name__ == '__main__':
    rospy.init_node('test_bag_replay')
    rostest.rosrun('cemsac_ros', 'test_bag_replay', BagReplay, sys.argv)
