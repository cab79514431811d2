"""A private X server for the tests that need a display (rviz): Xvfb on a free display number,
started and stopped by pid; and screenshots as numpy arrays (ImageMagick's import)."""
import os
import random
import subprocess
import time

import numpy as np


class Xvfb:
    def __init__(self, width=1080, height=720):
        self.proc = None
        for _ in range(50):
            n = random.randint(100, 900)
            if os.path.exists('/tmp/.X%d-lock' % n) or os.path.exists('/tmp/.X11-unix/X%d' % n):
                continue
            proc = subprocess.Popen(['Xvfb', ':%d' % n, '-screen', '0', '%dx%dx24' % (width, height),
                                     '-nolisten', 'tcp', '+extension', 'GLX'],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            end = time.time() + 10
            while time.time() < end and proc.poll() is None and not os.path.exists('/tmp/.X11-unix/X%d' % n):
                time.sleep(0.05)
            if proc.poll() is None and os.path.exists('/tmp/.X11-unix/X%d' % n):
                self.proc, self.display, self.size = proc, ':%d' % n, (width, height)
                return
            proc.kill()
            proc.wait()
        raise RuntimeError('no free X display for Xvfb (is xvfb installed? apt-get install xvfb)')

    def env(self):
        e = dict(os.environ)
        e['DISPLAY'] = self.display
        return e

    def screenshot(self, path=None):
        """The whole screen as an (h, w, 3) uint8 array; also saved as `path` (a PNG) if given."""
        raw = subprocess.check_output(['import', '-display', self.display, '-window', 'root', '-depth', '8', 'rgb:-'])
        w, h = self.size
        img = np.frombuffer(raw, np.uint8).reshape(h, w, 3)
        if path:
            subprocess.run(['convert', '-size', '%dx%d' % (w, h), '-depth', '8', 'rgb:-', path], input=raw, check=True)
        return img

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def model_coloured(img, rgb=(0.8, 0.6, 0.4)):
    """Pixels of the hue of a model colour (r > g > b in its proportions), lit or shaded."""
    x = img.astype(np.float64)
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    tr, tg, tb = rgb
    mask = (r > 40) & (r > g) & (g > b)
    # the normalised colour direction matches the model's within a few percent
    n = np.sqrt(r * r + g * g + b * b) + 1e-9
    tn = np.sqrt(tr * tr + tg * tg + tb * tb)
    cos = (r * tr + g * tg + b * tb) / (n * tn)
    return int(np.count_nonzero(mask & (cos > 0.995)))
