#!/usr/bin/python3
"""rostest: train.launch over both transports. With transport:=nodelet (the env server and the
trainer as nodelets in one cemsac_nodelet_manager, env steps as in-process calls) a run of a seed
and configuration is the same run as with transport:=service (two processes, the services),
bit for bit, for all four algorithms: the same fitness records, curve, episodes and trainer state
after every generation (state_crc). The nodelet manager ends with the trainer's status: 0 at the
budget, 1 on a bad parameter, and SIGINT stops the run cleanly (bag closed, checkpoint kept)."""
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from run_helpers import Collector, launch, read_bag, stop

HERE = os.path.dirname(os.path.abspath(__file__))
ARGS = ['env:=InvertedPendulum-v2', 'budget:=3000', 'seed:=3', 'num_envs:=2',
        'config:=' + os.path.join(HERE, 'transport_runs.yaml')]
ALGOS = ('cem_sac', 'sac', 'cem', 'cem_td3')
DIED = re.compile(r'process has died \[pid \d+, exit code (-?\d+), cmd (\S+)')


def bits(x):
    """A float as its bytes: NaN equals NaN, -0.0 differs from 0.0."""
    return struct.pack('<d', x)


def records(bag):
    fitness = [(m.generation, m.index, m.origin, bits(m.fitness), m.episode_length, m.total_steps)
               for m in bag.get('/cemsac/fitness', [])]
    curve = [(m.total_steps, m.generation, m.num_episodes) +
             tuple(bits(getattr(m, f)) for f in ('return_mean', 'return_std', 'return_min', 'return_max',
                                                 'best_fitness', 'cem_std_mean', 'critic_loss',
                                                 'actor_loss', 'alpha', 'entropy'))
             for m in bag.get('/cemsac/learning_curve', [])]
    episodes = [(m.env_index, m.episode, bits(m.return_), m.length, m.terminated, m.truncated, m.kind)
                for m in bag.get('/cemsac/episode', [])]
    return fitness, curve, episodes


class Transport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_transport', anonymous=True)

    def setUp(self):
        self.work = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.work, ignore_errors=True)

    def run_to_end(self, name, extra, timeout=400):
        bag = os.path.join(self.work, name + '.bag')
        log_path = os.path.join(self.work, name + '.log')
        with open(log_path, 'w') as log:
            proc = launch(*(ARGS + ['bag:=' + bag] + list(extra)), log=log)
            try:
                proc.wait(timeout)
            except Exception:
                stop(proc, signal.SIGKILL)
                raise
        with open(log_path) as f:
            text = f.read()
        return bag, text

    def assert_clean_end(self, text, what):
        died = DIED.findall(text)
        self.assertEqual(died, [], '%s: a process died: %s\n%s' % (what, died, text[-3000:]))

    def test_same_run_over_both_transports(self):
        for algo in ALGOS:
            with self.subTest(algo=algo):
                runs = {}
                for transport in ('service', 'nodelet'):
                    bag, text = self.run_to_end('%s_%s' % (algo, transport),
                                                ['algo:=' + algo, 'transport:=' + transport])
                    what = '%s over %s' % (algo, transport)
                    self.assert_clean_end(text, what)
                    self.assertIn('env transport %s' % ('in_process' if transport == 'nodelet' else 'service'),
                                  text, what + ': the trainer did not use the transport asked for')
                    b = read_bag(bag)
                    self.assertTrue(b['/cemsac/run_end'][-1].finished, what)
                    self.assertTrue(os.path.exists(bag[:-4] + '.ckpt'), what + ': no checkpoint')
                    crcs = re.findall(r'state_crc=([0-9a-f]{8})', text)
                    self.assertGreaterEqual(len(crcs), 1, what + ': no generation')
                    updates = sum(int(u) for u in re.findall(r'steps (\d+) updates in', text))
                    runs[transport] = (records(b), crcs, updates)
                (fit_s, curve_s, ep_s), crc_s, updates_s = runs['service']
                (fit_n, curve_n, ep_n), crc_n, updates_n = runs['nodelet']
                self.assertGreater(len(fit_s), 0)
                self.assertEqual(fit_s, fit_n, algo + ': fitness records differ between the transports')
                self.assertEqual(curve_s, curve_n, algo + ': learning curves differ')
                self.assertEqual(ep_s, ep_n, algo + ': episodes differ')
                self.assertEqual(crc_s, crc_n, algo + ': trainer state differs after a generation')
                self.assertEqual(updates_s, updates_n)
                if algo != 'cem':
                    # the update code ran (past the warm-up), so the networks' bits were compared
                    self.assertGreater(updates_s, 0, algo + ': no update ran in the test budget')

    def test_bad_parameter_ends_the_manager_with_status_1(self):
        bag, text = self.run_to_end('bad', ['algo:=sac', 'transport:=nodelet', 'threads:=-3'], timeout=120)
        died = DIED.findall(text)
        self.assertTrue(any('cemsac_nodelet_manager' in cmd and code == '1' for code, cmd in died),
                        'the nodelet manager did not exit with status 1:\n' + text[-3000:])
        self.assertIn('threads', text, 'the message does not name the parameter')
        self.assertFalse(os.path.exists(bag), 'a bag was written for a run that could not start')

    def test_sigint_stops_a_nodelet_run_cleanly(self):
        collector = Collector()
        bag = os.path.join(self.work, 'sigint.bag')
        log_path = os.path.join(self.work, 'sigint.log')
        with open(log_path, 'w') as log:
            proc = launch(*(['env:=InvertedPendulum-v2', 'budget:=200000', 'seed:=4', 'num_envs:=2', 'algo:=cem',
                             'transport:=nodelet', 'bag:=' + bag]), log=log)
            self.assertTrue(collector.wait_for(lambda c: len(c.curve) >= 1, 300), 'no generation finished')
            time.sleep(0.5)
            stop(proc, signal.SIGINT, timeout=60)
        with open(log_path) as f:
            text = f.read()
        self.assert_clean_end(text, 'SIGINT of a nodelet run')
        b = read_bag(bag)
        end = b['/cemsac/run_end'][-1]
        self.assertFalse(end.finished)
        self.assertEqual(end.reason, 'interrupted')
        self.assertTrue(os.path.exists(bag[:-4] + '.ckpt'))

    def test_an_unloaded_env_server_nodelet_is_waited_for_and_the_run_goes_on(self):
        collector = Collector()
        bag = os.path.join(self.work, 'unload.bag')
        log_path = os.path.join(self.work, 'unload.log')
        with open(log_path, 'w') as log:
            proc = launch(*(['env:=InvertedPendulum-v2', 'budget:=6000', 'seed:=4', 'num_envs:=2', 'algo:=sac',
                             'transport:=nodelet', 'bag:=' + bag,
                             'config:=' + os.path.join(HERE, 'transport_runs.yaml')]), log=log)
            try:
                self.assertTrue(collector.wait_for(lambda c: c.status and c.status[-1].total_steps > 1000, 300),
                                'the run did not start')
                # the server goes away under the running trainer, as a killed env_server would
                out = subprocess.run(['rosrun', 'nodelet', 'nodelet', 'unload', '/env', 'cemsac_manager'],
                                     capture_output=True, text=True, timeout=60)
                self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
                time.sleep(2)
                again = subprocess.Popen(['rosrun', 'nodelet', 'nodelet', 'load', 'mujoco_env_server/EnvServer',
                                          'cemsac_manager', '__name:=env'], stdout=log, stderr=subprocess.STDOUT,
                                         start_new_session=True)
                proc.wait(400)
            finally:
                stop(proc, signal.SIGKILL, timeout=10)
                if 'again' in locals():
                    stop(again, signal.SIGKILL, timeout=10)
        with open(log_path) as f:
            text = f.read()
        self.assertIn('waiting up to', text)
        self.assertIn('is back; repeating the interrupted episode', text)
        end = read_bag(bag)['/cemsac/run_end'][-1]
        self.assertTrue(end.finished, 'the run did not finish after its server came back: %s\n%s'
                        % (end.reason, text[-3000:]))


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_transport', Transport, sys.argv)
