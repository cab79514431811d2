"""Helpers shared by the tools' tests: paths, running the tools, reading PNGs."""
import os
import subprocess
import sys
import tempfile

import numpy as np

TEST_DIR = os.path.dirname(os.path.abspath(__file__))
PKG_DIR = os.path.dirname(os.path.dirname(TEST_DIR))
SCRIPTS_DIR = os.path.join(PKG_DIR, 'scripts')
SRC_DIR = os.path.join(PKG_DIR, 'src')



def _complete_pythonpath():
    """Add the workspaces' Python folders that catkin's build-space environment may lack.

    ctest runs catkin tests through build/catkin_generated/env_cached.sh, which sets
    PYTHONPATH to the devel folders that existed when cmake first ran; after a fresh
    configure devel/lib/python3/dist-packages did not exist yet, so PYTHONPATH is empty and
    cemsac_msgs cannot be imported (until cmake runs again). Derive the folders from
    CMAKE_PREFIX_PATH, as setup.bash does, for this process and the tools it starts.
    """
    sub = os.path.join('lib', 'python%d' % sys.version_info[0], 'dist-packages')
    current = [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]
    missing = []
    for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(os.pathsep):
        folder = os.path.join(prefix, sub)
        if prefix and os.path.isdir(folder) and folder not in current and folder not in missing:
            missing.append(folder)
    if missing:
        os.environ['PYTHONPATH'] = os.pathsep.join(current + missing)
        for i, folder in enumerate(missing):
            if folder not in sys.path:
                sys.path.insert(1 + i, folder)


_complete_pythonpath()
if SRC_DIR not in sys.path:
    sys.path.insert(0, SRC_DIR)

try:
    import cemsac_msgs.msg  # noqa: F401
    MSGS_ERROR = None
except ImportError as e:  # the tests fail (not skip) with this message
    MSGS_ERROR = ('cannot import cemsac_msgs (%s): build the workspace and source '
                  'devel/setup.bash before running these tests' % e)

_MPL_DIR = tempfile.mkdtemp(prefix='cemsac_mpl_')


def require_msgs(testcase):
    if MSGS_ERROR:
        testcase.fail(MSGS_ERROR)


def tool_env():
    env = dict(os.environ)
    env['PYTHONPATH'] = SRC_DIR + os.pathsep + env.get('PYTHONPATH', '')
    env['MPLCONFIGDIR'] = _MPL_DIR      # matplotlib's cache, away from a read-only HOME
    env['MPLBACKEND'] = 'Agg'
    return env


def run_tool(name, *args, timeout=180):
    """Run scripts/<name> with this interpreter; returns CompletedProcess (text)."""
    cmd = [sys.executable, os.path.join(SCRIPTS_DIR, name)] + [str(a) for a in args]
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True, env=tool_env(), timeout=timeout)


def read_png(path):
    """(height, width, RGB float array in [0, 1])."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    if img.dtype != np.float32 and img.dtype != np.float64:
        img = img.astype(np.float64) / 255.0
    return img.shape[0], img.shape[1], img[:, :, :3]


def png_stats(path):
    """(width, height, share of non-white pixels, number of distinct colours)."""
    h, w, rgb = read_png(path)
    nonwhite = float(np.mean(np.any(rgb < 0.97, axis=2)))
    q = np.round(rgb.reshape(-1, 3) * 255).astype(np.int64)
    distinct = len(np.unique(q[:, 0] * 65536 + q[:, 1] * 256 + q[:, 2]))
    return w, h, nonwhite, distinct


def colour_pixels(path, hex_colour, tol=0.06):
    """Number of pixels within tol (per channel) of a '#rrggbb' colour."""
    _, _, rgb = read_png(path)
    c = np.array([int(hex_colour[i:i + 2], 16) / 255.0 for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(rgb - c) <= tol, axis=2)))
