#!/usr/bin/python3
"""render_policy on a real checkpoint (a short CEM run on Hopper-v3, made by make_test_checkpoint):
the video has one frame per rendered state (the reset state, every K-th step and the last one of
each episode) at the asked size, the robot moves between frames, the overlay is drawn, rendering
is deterministic, and a checkpoint of another task, a bad output name or a damaged checkpoint are
refused with a clear message and leave no file."""
import json
import os
import re
import shutil
import subprocess
import tempfile
import unittest

import numpy as np


def exe(name):
    return subprocess.check_output(['catkin_find', '--first-only', 'cemsac_ros', name], text=True).strip()


def run(*args, timeout=300):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


def probe(path):
    out = subprocess.check_output(['ffprobe', '-v', 'error', '-count_frames', '-select_streams', 'v:0',
                                   '-show_entries', 'stream=width,height,nb_read_frames', '-of', 'json', path],
                                  text=True)
    s = json.loads(out)['streams'][0]
    return int(s['nb_read_frames']), int(s['width']), int(s['height'])


def decode(path, w, h):
    raw = subprocess.check_output(['ffmpeg', '-v', 'error', '-i', path, '-f', 'rawvideo', '-pix_fmt', 'rgb24', '-'])
    return np.frombuffer(raw, np.uint8).reshape(-1, h, w, 3).astype(np.int32)


def expected_frames(lengths, every):
    # the reset state, every `every`-th step, and the last step when it is not one of those
    return sum(n // every + 1 + (1 if n % every else 0) for n in lengths)


class RenderPolicy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='render_policy_test_')
        cls.ckpt = os.path.join(cls.tmp, 'hopper.ckpt')
        rc, out = run(exe('make_test_checkpoint'), '--env', 'Hopper-v3', '--algo', 'cem', '--budget', '3000',
                      '-o', cls.ckpt)
        assert rc == 0, out
        cls.render = exe('render_policy')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def render_to(self, name, *extra):
        path = os.path.join(self.tmp, name)
        rc, out = run(self.render, self.ckpt, '--env', 'Hopper-v3', '-o', path, *extra)
        self.assertEqual(rc, 0, out)
        lengths = [int(x) for x in re.findall(r'episode \d+: return [-0-9.]+, length (\d+)', out)]
        return path, lengths, out

    def test_video_has_a_frame_per_rendered_state_at_the_size_asked(self):
        path, lengths, out = self.render_to('two.mp4', '--episodes', '2', '--every', '3', '--width', '160',
                                            '--height', '120')
        self.assertEqual(len(lengths), 2, out)
        frames, w, h = probe(path)
        self.assertEqual((w, h), (160, 120))
        self.assertEqual(frames, expected_frames(lengths, 3), out)
        self.assertIn('wrote %s: %d frames' % (path, frames), out)
        # a GIF of the same: same frames
        gif, lengths_gif, _ = self.render_to('two.gif', '--episodes', '2', '--every', '3', '--width', '160',
                                             '--height', '120')
        self.assertEqual(lengths_gif, lengths)  # the same deterministic episodes
        self.assertEqual(probe(gif)[0], expected_frames(lengths, 3))

    def test_the_robot_moves_and_the_overlay_is_drawn(self):
        size = ['--strip', '4', '--width', '320', '--height', '240']
        a, lengths, _ = self.render_to('a.png', *size)
        b, _, _ = self.render_to('b.png', *size)
        c, _, _ = self.render_to('c.png', *size, '--no-overlay')
        sa, sb, sc = (decode(p, 1280, 240)[0] for p in (a, b, c))
        # deterministic: the same run renders the same pixels (the control for the comparisons below)
        self.assertEqual(np.abs(sa - sb).max(), 0)
        panels = [sc[:, 320 * i:320 * (i + 1)] for i in range(4)]
        # the robot moves: the first and the last state differ well beyond noise (no overlay here)
        self.assertGreater(np.abs(panels[0] - panels[3]).mean(), 1.0)
        self.assertGreater(np.abs(panels[0] - panels[3]).max(), 100)
        # the overlay is drawn at the top left and only there
        top_left = (slice(0, 40), slice(0, 100))
        bottom_right = (slice(160, 240), slice(200, 320))
        pa = sa[:, :320]
        self.assertGreater(np.abs(pa[top_left] - panels[0][top_left]).max(), 100)
        self.assertEqual(np.abs(pa[bottom_right] - panels[0][bottom_right]).max(), 0)

    def test_checkpoint_of_another_task_is_refused(self):
        path = os.path.join(self.tmp, 'wrong.mp4')
        rc, out = run(self.render, self.ckpt, '--env', 'InvertedPendulum-v2', '-o', path)
        self.assertEqual(rc, 1, out)
        self.assertIn('is not a policy for --env InvertedPendulum-v2', out)
        self.assertIn('Hopper-v3', out)
        self.assertFalse(os.path.exists(path))
        self.assertEqual([f for f in os.listdir(self.tmp) if 'wrong' in f], [])  # no temporary file either

    def test_bad_arguments_are_refused_and_leave_no_file(self):
        rc, out = run(self.render, self.ckpt, '--env', 'Hopper-v3', '-o', os.path.join(self.tmp, 'x.avi'))
        self.assertEqual(rc, 1)
        self.assertIn('.mp4 (video), .gif (animation) or .png', out)
        rc, out = run(self.render, self.ckpt, '--env', 'Hopper-v3', '-o', os.path.join(self.tmp, 'x.mp4'),
                      '--policy', 'best')
        self.assertEqual(rc, 1)
        self.assertIn('best', out)
        damaged = os.path.join(self.tmp, 'damaged.ckpt')
        data = bytearray(open(self.ckpt, 'rb').read())
        data[len(data) // 2] ^= 0xFF
        open(damaged, 'wb').write(bytes(data))
        rc, out = run(self.render, damaged, '--env', 'Hopper-v3', '-o', os.path.join(self.tmp, 'x.mp4'))
        self.assertEqual(rc, 1)
        self.assertIn('damaged.ckpt', out)
        rc, out = run(self.render, self.ckpt, '-o', os.path.join(self.tmp, 'x.mp4'))
        self.assertEqual(rc, 1)
        self.assertIn('--env is required', out)
        self.assertEqual([f for f in os.listdir(self.tmp) if f.startswith('x.')], [])


if __name__ == '__main__':
    unittest.main()
