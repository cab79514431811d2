"""Stop signals that reach run_one before its Runner handles them.

run_one's imports (rosbag, yaml, the spec's trainer table) take a second or more; a SIGTERM
from the sweep engine (Ctrl-C on the sweep) or a SIGINT in that window used to kill the process
with the default action, and the engine counted the run as failed. The entry points (the
engines' `python -c` line, scripts/run_one) call catch_early() first, before anything heavy is
imported; the Runner then reads received() and exits interrupted (3) without starting.
Imports nothing but signal, so that it costs nothing.
"""

import signal

SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
_received = []


def _note(signum, _frame):
    _received.append(signum)


def catch_early():
    for s in SIGNALS:
        signal.signal(s, _note)


def received():
    """The stop signals caught so far (their numbers), in order."""
    return list(_received)
