"""A training run's state, read from its bag alone.

The trainer (cemsac_trainer) writes /cemsac/config first, commits the bag at the end of every
generation and closes it with /cemsac/run_end: finished=true reason "budget_reached" when the
budget is reached, finished=false reason "interrupted" after SIGINT/SIGTERM, finished=false
reason "error: ..." after an error. A bag without /cemsac/run_end was killed (SIGKILL, a crash,
a lost node) or is still being recorded. A resumed run's bag is rebuilt up to its checkpoint,
which drops the previous session's run_end, so the last run_end always describes the last
session. The rebuilt bag keeps the first session's /cemsac/config; a session resumed with
another budget (budget:=) says so in its /cemsac/status messages, and a run is finished when
its latest session's budget was reached. (A session resumed with a budget that its checkpoint
has already passed ends at once, without a status message of its own: that run still reads as
finished short of the first session's budget.)

This is the one place that turns a bag into an outcome: run_outcome, run_one, the sweep engines
and `sweep status` all use read_state().
"""

import math
import os
import shutil
from dataclasses import dataclass, field
from typing import Dict

try:
    import rosbag
except ImportError:  # pragma: no cover - reported by read_state
    rosbag = None

from cemsac_analysis import reindex as _reindex
from cemsac_analysis import runs as _runs

# states
FINISHED = 'finished'        # run_end finished=true and the latest session's budget reached
FAILED = 'failed'            # run_end reason "error: ..." (or finished=true short of the budget)
INTERRUPTED = 'interrupted'  # run_end finished=false, reason "interrupted" (SIGINT/SIGTERM)
KILLED = 'killed'            # a bag without run_end: killed, crashed, or still recording
EMPTY = 'empty'              # a bag without a configuration: the trainer died before writing it
MISSING = 'missing'          # no bag
UNREADABLE = 'unreadable'    # not a readable cemsac run bag

# exit statuses of run_outcome and run_one, one per outcome (docs/sweeps.md lists them)
EXIT_FINISHED = 0
EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 3
EXIT_INCOMPLETE = 4   # no run_end (killed), or an empty bag
EXIT_NO_RUN = 5       # no bag or an unreadable one: the run never started (see the run's log)
EXIT_REFUSED = 6      # run_one: the existing bag was made with another configuration
EXIT_BUSY = 7         # run_one: another process is running this run now

STATE_EXIT = {
    FINISHED: EXIT_FINISHED,
    FAILED: EXIT_FAILED,
    INTERRUPTED: EXIT_INTERRUPTED,
    KILLED: EXIT_INCOMPLETE,
    EMPTY: EXIT_INCOMPLETE,
    MISSING: EXIT_NO_RUN,
    UNREADABLE: EXIT_NO_RUN,
}


@dataclass
class RunState:
    path: str
    state: str
    reason: str = ''              # run_end's reason, or what is wrong with the file
    total_steps: int = 0          # the furthest total_steps any message reports
    budget: int = 0               # the latest session's budget (see _read)
    config_budget: int = 0        # the budget in /cemsac/config: the first session's
    generation: int = -1          # last generation in run_end or status
    last_return: float = float('nan')   # the last learning-curve point's return_mean
    last_return_steps: int = -1
    steps_per_second: float = float('nan')
    eta_seconds: float = float('nan')
    wall_time: float = float('nan')
    env_id: str = ''
    algo: str = ''
    profile: str = ''
    seed: int = -1
    run_id: str = ''
    contact_forces: str = ''
    config: Dict[str, str] = field(default_factory=dict)   # RunConfig keys -> values
    reindexed: bool = False
    run_end_count: int = 0

    @property
    def exit_code(self):
        return STATE_EXIT[self.state]

    @property
    def done(self):
        return self.state == FINISHED

    def describe(self):
        """One line: 'finished (budget_reached) at 3000/3000 steps, last return 1000.0'."""
        if self.state in (MISSING, UNREADABLE, EMPTY):
            return '%s: %s' % (self.state, self.reason)
        text = self.state
        if self.reason:
            text += ' (%s)' % self.reason
        text += ' at %d/%d steps' % (self.total_steps, self.budget)
        if math.isfinite(self.last_return):
            text += ', last mean-policy return %.1f' % self.last_return
        return text


def format_duration(s, unknown='-'):
    """Seconds as '1h05m', '3m07s' or '42s'; `unknown` for None or a non-finite value."""
    if s is None or not math.isfinite(s):
        return unknown
    s = int(s)
    if s >= 3600:
        return '%dh%02dm' % (s // 3600, s % 3600 // 60)
    if s >= 60:
        return '%dm%02ds' % (s // 60, s % 60)
    return '%ds' % s


def _count(info, topic):
    return info.topics[topic].message_count if topic in info.topics else 0


def read_state(path):
    """The RunState of the bag at path; never raises for a bad file (state UNREADABLE)."""
    if rosbag is None:
        raise RuntimeError('cannot import the rosbag Python module; install python3-rosbag and '
                           'use /usr/bin/python3')
    if not os.path.exists(path):
        return RunState(path, MISSING, 'no bag at %s: the run has not started (or the trainer '
                                       'failed before creating it; see the run\'s log)' % path)
    if os.path.getsize(path) == 0:
        return RunState(path, EMPTY, 'the bag is empty (0 bytes): the trainer stopped before '
                                     'writing its configuration')
    tmpdir = None
    reindexed = False
    try:
        try:
            bag = rosbag.Bag(path, 'r')
        except rosbag.ROSBagUnindexedException:
            # killed during a commit, or cut inside its index: read a reindexed copy (the shared
            # implementation, cemsac_analysis.reindex) and leave the file alone; run_one
            # repairs the file in place, under the run's lock, before it resumes the run
            tmpdir, copy = _reindex.reindexed_copy(path)
            bag = rosbag.Bag(copy, 'r')
            reindexed = True
    except Exception as e:  # rosbag raises assorted errors on garbage input
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)
        return RunState(path, UNREADABLE, 'not a readable rosbag (%s: %s)'
                        % (type(e).__name__, str(e).strip()))
    try:
        return _read(path, bag, reindexed)
    except Exception as e:
        return RunState(path, UNREADABLE, 'cannot read the bag (%s: %s)' % (type(e).__name__, e))
    finally:
        bag.close()
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)


def _read(path, bag, reindexed):
    info = bag.get_type_and_topic_info()
    config_topic = _runs._find_topic(info, _runs.TOPIC_CONFIG)
    if config_topic is None:
        if bag.get_message_count() == 0 and reindexed:
            return RunState(path, EMPTY, 'the bag is not indexed and holds no complete chunk '
                                         'even after reindexing: the trainer stopped before '
                                         'committing its first generation', reindexed=reindexed)
        if bag.get_message_count() == 0:
            return RunState(path, EMPTY, 'the bag holds no message: the trainer stopped before '
                                         'writing its configuration', reindexed=reindexed)
        return RunState(path, UNREADABLE, 'no %s message: not a cemsac run bag'
                        % _runs.TOPIC_CONFIG, reindexed=reindexed)
    config = next(iter(bag.read_messages(topics=[config_topic])))[1]
    st = RunState(path, KILLED, reindexed=reindexed)
    st.env_id = str(config.env_id)
    st.algo = str(config.algo)
    st.profile = str(config.profile)
    st.seed = int(config.seed)
    st.budget = st.config_budget = int(config.budget)
    st.run_id = str(config.run_id)
    st.contact_forces = str(getattr(config, 'contact_forces', ''))
    st.config = dict(zip(list(config.keys), list(config.values)))

    steps = 0
    end_topic = _runs._find_topic(info, _runs.TOPIC_RUN_END)
    end = _runs._last_message(bag, end_topic) if end_topic else None
    st.run_end_count = _count(info, end_topic) if end_topic else 0
    status_topic = _runs._find_topic(info, _runs.TOPIC_STATUS)
    status = _runs._last_message(bag, status_topic) if status_topic else None
    if status is not None:
        # the budget the latest session ran with: a resumed run keeps the first session's
        # /cemsac/config (the bag is rebuilt up to the checkpoint), but every session's status
        # messages carry its own budget (train.launch budget:= may differ on resume)
        if int(getattr(status, 'budget', 0)) > 0:
            st.budget = int(status.budget)
        steps = max(steps, int(status.total_steps))
        st.generation = int(status.generation)
        st.steps_per_second = float(status.steps_per_second)
        st.eta_seconds = float(status.eta_seconds)
    curve_topic = _runs._find_topic(info, _runs.TOPIC_LEARNING_CURVE)
    point = _runs._last_message(bag, curve_topic) if curve_topic else None
    if point is not None:
        st.last_return = float(point.return_mean)
        st.last_return_steps = int(point.total_steps)
        steps = max(steps, int(point.total_steps))
    if end is not None:
        steps = max(steps, int(end.total_steps))
        st.generation = int(end.generation)
        st.wall_time = float(end.wall_time)
        st.reason = str(end.reason)
        if end.finished and st.budget > 0 and int(end.total_steps) >= st.budget:
            st.state = FINISHED
        elif end.finished:
            st.state = FAILED
            st.reason = ('run_end says finished (%s) at %d steps, short of the budget %d'
                         % (end.reason, end.total_steps, st.budget))
            if st.budget != st.config_budget:
                st.reason += ' (the configuration\'s budget: %d)' % st.config_budget
        elif str(end.reason).startswith('error'):
            st.state = FAILED
        else:
            st.state = INTERRUPTED
    st.total_steps = steps
    return st


def state_dict(st):
    """A JSON-friendly dict of a RunState (NaN -> None), without the configuration."""
    d = {}
    for k in ('path', 'state', 'reason', 'total_steps', 'budget', 'config_budget', 'generation',
              'last_return', 'last_return_steps', 'steps_per_second', 'eta_seconds',
              'wall_time', 'env_id', 'algo', 'profile', 'seed', 'run_id', 'contact_forces',
              'reindexed'):
        v = getattr(st, k)
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        d[k] = v
    return d
