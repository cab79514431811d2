#!/usr/bin/python3
"""rostest: a run's files and its env server are its own. An env server lends its slots to one
trainer at a time. Resume refuses a bag older than its checkpoint and
another run's checkpoint beside a bag. A fresh run refuses to destroy an earlier run's bag,
checkpoint and replay log at its paths (resume:=true or overwrite:=true say what to do); two
trainers never write one run (the second refuses while the first holds the run's lock); SIGINT
stops a trainer that waits for its env server at once; SIGINT before the first generation ends
says that there is no checkpoint to resume from."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rostest

from run_helpers import node, read_bag, stop

_runs = [0]


def trainer_cmd(*params):
    _runs[0] += 1  # a fresh node name per run: private parameters stay on the master
    return ['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=own_trainer_%d' % _runs[0], '_env_server:=/env',
            '_env_timeout:=20'] + list(params)


def run_trainer(*params, timeout=120):
    p = subprocess.run(trainer_cmd(*params), capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def snapshot(paths):
    return {p: (os.path.getsize(p), os.path.getmtime(p)) for p in paths if os.path.exists(p)}


class RunOwnership(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = node('mujoco_env_server', 'env_server', '__name:=env', '_env:=InvertedPendulum-v2',
                          '_num_envs:=2')

    @classmethod
    def tearDownClass(cls):
        stop(cls.server)

    def setUp(self):
        self.work = tempfile.mkdtemp()
        self.bag = os.path.join(self.work, 'run.bag')

    def tearDown(self):
        shutil.rmtree(self.work, ignore_errors=True)

    def test_a_fresh_run_never_destroys_an_earlier_runs_files(self):
        rc, out = run_trainer('_algo:=cem', '_budget:=1500', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        files = [self.bag, self.bag[:-4] + '.ckpt']
        before = snapshot(files)
        self.assertEqual(len(before), 2, out)
        time.sleep(1.1)  # a rewrite would show in the modification times
        rc, out = run_trainer('_algo:=cem', '_budget:=1500', '_seed:=9', '_bag:=' + self.bag)
        self.assertEqual(rc, 1, out)
        self.assertIn("an earlier run's files are at this run's paths", out)
        self.assertIn('resume:=true continues that run, overwrite:=true replaces it', out)
        self.assertEqual(snapshot(files), before, 'the refused run touched the earlier run')
        self.assertEqual(read_bag(self.bag)['/cemsac/config'][0].seed, 0)
        # asked for, it replaces them
        rc, out = run_trainer('_algo:=cem', '_budget:=1500', '_seed:=9', '_overwrite:=true', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        self.assertEqual(read_bag(self.bag)['/cemsac/config'][0].seed, 9)

    def test_two_trainers_never_write_one_run(self):
        first = subprocess.Popen(trainer_cmd('_algo:=sac', '_budget:=200000', '_bag:=' + self.bag),
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        try:
            end = time.time() + 60
            while not os.path.exists(self.bag) and time.time() < end:
                time.sleep(0.2)
            self.assertTrue(os.path.exists(self.bag), 'the first trainer did not start its run')
            for extra in (['_overwrite:=true'], ['_resume:=true']):
                rc, out = run_trainer('_algo:=sac', '_budget:=200000', '_bag:=' + self.bag, *extra)
                self.assertEqual(rc, 1, out)
                self.assertIn('another process is running the run ' + self.bag, out)
            self.assertIsNone(first.poll(), 'the first trainer was disturbed')
        finally:
            rc = stop(first, signal.SIGINT, timeout=120)
        self.assertEqual(rc, 0)
        end = read_bag(self.bag)['/cemsac/run_end']
        self.assertEqual(len(end), 1)
        self.assertEqual(end[-1].reason, 'interrupted')

    def test_sigint_while_waiting_for_the_env_server_stops_at_once(self):
        proc = subprocess.Popen(['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=own_waiting',
                                 '_env_server:=/nowhere', '_env_timeout:=120', '_bag:=' + self.bag],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        time.sleep(3)
        t0 = time.time()
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        self.assertLess(time.time() - t0, 5, 'the trainer took %.1f s to stop' % (time.time() - t0))
        self.assertEqual(proc.returncode, 0, out)
        self.assertIn('the run did not start and wrote nothing', out)
        self.assertFalse(os.path.exists(self.bag))

    def test_sigint_before_the_first_generation_ends_names_no_checkpoint(self):
        # SAC's first generation is 5,000 counted steps of updates after a 10,000-step warm-up
        proc = subprocess.Popen(trainer_cmd('_algo:=sac', '_budget:=200000', '_bag:=' + self.bag),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        end = time.time() + 60
        while not os.path.exists(self.bag) and time.time() < end:
            time.sleep(0.2)
        time.sleep(1)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        self.assertEqual(proc.returncode, 0, out)
        self.assertFalse(os.path.exists(self.bag[:-4] + '.ckpt'), 'a generation ended after all; the test is void')
        self.assertIn('before the first generation ended: no checkpoint was written', out)
        self.assertNotIn('the checkpoint of generation', out)

    def test_a_bag_older_than_its_checkpoint_is_refused(self):
        rc, out = run_trainer('_algo:=cem', '_budget:=800', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        old = self.bag + '.old-copy'
        shutil.copy(self.bag, old)
        rc, out = run_trainer('_algo:=cem', '_budget:=2000', '_resume:=true', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        # an older copy of the bag put back (a sync that restored one file)
        shutil.copy(old, self.bag)
        before = snapshot([self.bag])
        rc, out = run_trainer('_algo:=cem', '_budget:=3000', '_resume:=true', '_bag:=' + self.bag)
        self.assertEqual(rc, 1, out)
        self.assertIn('it is not the bag this checkpoint was written with', out)
        self.assertEqual(snapshot([self.bag]), before, 'the refused resume changed the bag')

    def test_another_runs_checkpoint_beside_a_bag_is_refused(self):
        other = os.path.join(self.work, 'other', 'run.bag')
        rc, out = run_trainer('_algo:=cem', '_budget:=800', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        time.sleep(1.1)  # run ids name the second a run started
        rc, out = run_trainer('_algo:=cem', '_budget:=800', '_bag:=' + other)
        self.assertEqual(rc, 0, out)
        shutil.copy(other[:-4] + '.ckpt', self.bag[:-4] + '.ckpt')
        before = snapshot([self.bag])
        rc, out = run_trainer('_algo:=cem', '_budget:=2000', '_resume:=true', '_bag:=' + self.bag)
        self.assertEqual(rc, 1, out)
        self.assertIn('but its checkpoint is of the run', out)
        self.assertEqual(snapshot([self.bag]), before)

    def test_an_env_server_serves_one_trainer_at_a_time(self):
        first = subprocess.Popen(trainer_cmd('_algo:=sac', '_budget:=200000', '_bag:=' + self.bag),
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
        first_name = '/own_trainer_%d' % _runs[0]
        other = os.path.join(self.work, 'other.bag')
        try:
            end = time.time() + 60
            while not os.path.exists(self.bag) and time.time() < end:
                time.sleep(0.2)
            time.sleep(1)  # its first episode has begun
            rc, out = run_trainer('_algo:=cem', '_budget:=1500', '_bag:=' + other)
            self.assertEqual(rc, 1, out)
            self.assertIn("this env server's slots are in use by " + first_name, out)
            self.assertIsNone(first.poll(), 'the first trainer was disturbed')
        finally:
            rc = stop(first, signal.SIGINT, timeout=120)
        self.assertEqual(rc, 0)
        self.assertEqual(read_bag(self.bag)['/cemsac/run_end'][-1].reason, 'interrupted')
        # the first trainer is gone: the slots are free for the next
        rc, out = run_trainer('_algo:=cem', '_budget:=1500', '_overwrite:=true', '_bag:=' + other)
        self.assertEqual(rc, 0, out)

    def test_resume_of_a_bag_cut_inside_its_index_keeps_every_generation(self):
        from cemsac_analysis.reindex import header_index_pos
        rc, out = run_trainer('_algo:=cem', '_budget:=800', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        points = [(m.generation, m.total_steps) for m in read_bag(self.bag)['/cemsac/learning_curve']]
        index_pos = header_index_pos(self.bag)
        self.assertTrue(index_pos and index_pos < os.path.getsize(self.bag))
        with open(self.bag, 'r+b') as f:  # every chunk intact, the index cut
            f.truncate(index_pos + 20)
        rc, out = run_trainer('_algo:=cem', '_budget:=1600', '_resume:=true', '_bag:=' + self.bag)
        self.assertEqual(rc, 0, out)
        curve = read_bag(self.bag)['/cemsac/learning_curve']
        # rosbag reindex would drop the last chunk (or all): every curve point before the cut is there
        self.assertEqual([(m.generation, m.total_steps) for m in curve][:len(points)], points)
        self.assertGreater(len(curve), len(points))


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_run_ownership', RunOwnership, sys.argv)
