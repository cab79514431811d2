#!/usr/bin/python3
"""rostest: faults of the disk under a run.

- bag:=/dev/full: the trainer stops at once with a message naming the file and the cause, exits
  non-zero, and does not abort (no SIGABRT, no `terminate called`).
- A disk that fills up mid-run (a small tmpfs of the test's own, filled after two generations):
  the trainer stops cleanly with "no space left on the device" naming the file, exits non-zero,
  leaves no temporary file; the bag opens without reindexing and holds every generation from 0
  in order; once space is freed, resume:=true finishes the run from the last good checkpoint
  and the bag holds the whole run once.
- A checkpoint with 64 flipped bytes inside it is refused before anything is loaded.
- The console shows each generation's line while the run goes on (line-buffered under a pipe).
Mounting a tmpfs needs root (CI runs as root); elsewhere that case is skipped with the reason."""
import glob
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosbag
import rostest

from run_helpers import node, stop

BUDGET = 6000
_runs = [0]


def trainer(*params, budget=BUDGET):
    """The trainer as a child process (stdout piped, read line by line by the caller)."""
    _runs[0] += 1
    cmd = ['rosrun', 'cemsac_ros', 'cemsac_trainer', '__name:=disk_trainer_%d' % _runs[0], '_env_server:=/env',
           '_env_timeout:=30', '_env:=InvertedPendulum-v2', '_seed:=3', '_budget:=%d' % budget,
           # as short as before reference_code finished its last generation (short_runs.yaml; CI time)
           '_budget_rule:=cut_generation', '_late_trigger:=never'] + list(params)
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


class Lines:
    """Reads a process's output in a thread, remembering when each line arrived."""

    def __init__(self, proc):
        self.proc, self.lines, self.lock = proc, [], threading.Lock()
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for line in self.proc.stdout:
            with self.lock:
                self.lines.append((time.time(), line))

    def wait_for(self, needle, count, timeout):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                if sum(needle in l for _, l in self.lines) >= count:
                    return True
            if self.proc.poll() is not None:
                time.sleep(0.5)
                with self.lock:
                    return sum(needle in l for _, l in self.lines) >= count
            time.sleep(0.1)
        return False

    def text(self):
        self.thread.join(10)
        with self.lock:
            return ''.join(l for _, l in self.lines)


def bag_generations(path):
    """Opens the bag as a user would (no reindexing) and returns the learning-curve generations."""
    with rosbag.Bag(path) as bag:
        return [m.generation for _, m, _ in bag.read_messages(topics=['/cemsac/learning_curve'])]


class DiskFull(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = node('mujoco_env_server', 'env_server', '__name:=env', '_env:=InvertedPendulum-v2',
                          '_num_envs:=2')
        time.sleep(2)

    @classmethod
    def tearDownClass(cls):
        stop(cls.server)

    def test_dev_full_stops_cleanly(self):
        work = tempfile.mkdtemp()
        try:
            p = trainer('_bag:=/dev/full', '_checkpoint:=' + os.path.join(work, 'run.ckpt'))
            out = Lines(p)
            rc = p.wait(120)
            text = out.text()
            self.assertEqual(rc, 1, text[-3000:])
            self.assertNotIn('terminate called', text)
            self.assertIn('/dev/full', text)
            self.assertIn('no space left on the device', text)
            self.assertEqual(glob.glob(os.path.join(work, '*.tmp')), [])
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def test_damaged_checkpoint_is_refused(self):
        work = tempfile.mkdtemp()
        try:
            bag = os.path.join(work, 'run.bag')
            p = trainer('_bag:=' + bag)
            out = Lines(p)
            self.assertTrue(out.wait_for('InvertedPendulum-v2 gen ', 1, 300), out.text()[-3000:])
            os.killpg(p.pid, signal.SIGINT)
            self.assertEqual(p.wait(120), 0, out.text()[-3000:])
            ckpt = os.path.join(work, 'run.ckpt')
            size = os.path.getsize(ckpt)
            with open(ckpt, 'r+b') as f:  # 64 bytes in the middle: inside the network weights
                f.seek(size // 2)
                data = bytearray(f.read(64))
                f.seek(size // 2)
                f.write(bytes(b ^ 0xA5 for b in data))
            before = open(bag, 'rb').read()
            p = trainer('_bag:=' + bag, '_resume:=true')
            text = p.communicate(timeout=120)[0]
            self.assertEqual(p.returncode, 1, text[-3000:])
            self.assertIn('fails its checksum', text)
            self.assertIn(ckpt, text)
            self.assertEqual(open(bag, 'rb').read(), before, 'the bag changed although nothing was loaded')
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def test_disk_fills_up_mid_run_then_resume(self):
        if os.geteuid() != 0:
            self.skipTest('mounting a tmpfs needs root (CI runs as root)')
        mnt = tempfile.mkdtemp()
        subprocess.check_call(['mount', '-t', 'tmpfs', '-o', 'size=64m', 'tmpfs', mnt])
        try:
            bag = os.path.join(mnt, 'run.bag')
            # twice the budget of the other cases: the disk fills after generation 2, and the run
            # must still have generations to write then (at 6,000 steps it once finished its last
            # one in the space that a 64 KiB filler leaves, and exited 0)
            p = trainer('_bag:=' + bag, budget=2 * BUDGET)
            out = Lines(p)
            # line-buffered: the generation lines arrive while the run goes on
            self.assertTrue(out.wait_for('InvertedPendulum-v2 gen ', 2, 300), out.text()[-3000:])
            self.assertIsNone(p.poll(), 'the run ended before the disk could fill up')
            fd = os.open(os.path.join(mnt, 'filler'), os.O_WRONLY | os.O_CREAT, 0o644)
            try:
                chunk = 1 << 16
                while chunk:  # down to single bytes: no room is left for the run's next write
                    try:
                        os.write(fd, b'\0' * chunk)
                    except OSError:
                        chunk //= 2  # ENOSPC at this size
            finally:
                os.close(fd)
            rc = p.wait(300)
            text = out.text()
            self.assertEqual(rc, 1, text[-3000:])
            self.assertNotIn('terminate called', text)
            self.assertIn('no space left on the device', text)
            self.assertTrue(bag in text or os.path.join(mnt, 'run.ckpt') in text or
                            os.path.join(mnt, 'run.replay') in text, text[-3000:])
            self.assertEqual(glob.glob(os.path.join(mnt, '*.tmp')), [], 'a temporary file was left behind')
            gens = bag_generations(bag)
            self.assertGreaterEqual(len(gens), 2)
            self.assertEqual(gens, list(range(len(gens))), 'the bag must hold each committed generation once')
            # free the space: the run resumes from its last good checkpoint and finishes
            os.remove(os.path.join(mnt, 'filler'))
            p = trainer('_bag:=' + bag, '_resume:=true', budget=2 * BUDGET)
            text = p.communicate(timeout=600)[0]
            self.assertEqual(p.returncode, 0, text[-3000:])
            self.assertIn('resuming', text)
            with rosbag.Bag(bag) as b:
                curve = [m for _, m, _ in b.read_messages(topics=['/cemsac/learning_curve'])]
                ends = [m for _, m, _ in b.read_messages(topics=['/cemsac/run_end'])]
            self.assertEqual([m.generation for m in curve], list(range(len(curve))))
            self.assertGreaterEqual(curve[-1].total_steps, 2 * BUDGET)
            self.assertTrue(ends[-1].finished)
        finally:
            subprocess.call(['umount', '-l', mnt])
            shutil.rmtree(mnt, ignore_errors=True)


if __name__ == '__main__':
    rostest.rosrun('cemsac_ros', 'test_disk_full', DiskFull, sys.argv)
