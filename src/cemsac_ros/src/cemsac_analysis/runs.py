"""Load cemsac run bags into Run records: configuration, learning curve, how the run ended.

A run bag (written by cemsac_trainer) holds, on these topics:
  /cemsac/config          cemsac_msgs/RunConfig      the first message: the run's identity
  /cemsac/fitness         cemsac_msgs/Fitness        one per evaluated individual
  /cemsac/learning_curve  cemsac_msgs/LearningCurve  one per evaluation point
  /cemsac/status          cemsac_msgs/TrainerStatus  progress
  /cemsac/episode         cemsac_msgs/EpisodeSummary the env's episodes
  /cemsac/run_end         cemsac_msgs/RunEnd         the last message of a cleanly stopped run

The messages are decoded with the definitions stored in the bag (rosbag does this), so reading
needs neither cemsac_msgs nor a ROS master. A topic is found by its canonical name, or else by
its message type (a run recorded under a namespace still reads).

Every problem with an input file raises BagError(path, what), whose text says what is wrong and
how to fix it; the command-line tools print it as one line.
"""

import os
import shutil
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from . import reindex as _reindex

try:
    import rosbag
    from rosbag.bag import ROSBagEncryptException, ROSBagEncryptNotSupportedException
except ImportError:  # pragma: no cover - reported by load_run
    rosbag = None

TOPIC_CONFIG = '/cemsac/config'
TOPIC_FITNESS = '/cemsac/fitness'
TOPIC_LEARNING_CURVE = '/cemsac/learning_curve'
TOPIC_STATUS = '/cemsac/status'
TOPIC_EPISODE = '/cemsac/episode'
TOPIC_RUN_END = '/cemsac/run_end'

TYPE_CONFIG = 'cemsac_msgs/RunConfig'
TYPE_FITNESS = 'cemsac_msgs/Fitness'
TYPE_LEARNING_CURVE = 'cemsac_msgs/LearningCurve'
TYPE_STATUS = 'cemsac_msgs/TrainerStatus'
TYPE_EPISODE = 'cemsac_msgs/EpisodeSummary'
TYPE_RUN_END = 'cemsac_msgs/RunEnd'

# canonical topic -> message type
RUN_TOPICS = {
    TOPIC_CONFIG: TYPE_CONFIG,
    TOPIC_FITNESS: TYPE_FITNESS,
    TOPIC_LEARNING_CURVE: TYPE_LEARNING_CURVE,
    TOPIC_STATUS: TYPE_STATUS,
    TOPIC_EPISODE: TYPE_EPISODE,
    TOPIC_RUN_END: TYPE_RUN_END,
}

# stored configuration keys that differ between the seeds of one experiment, or change no
# result: left out when runs are grouped by configuration. The fp32 GEMM backend and the machine
# that resolved it (gemm_backend, gemm_backend_resolved, cpu_family, avx512f, avx512_bf16,
# onednn_isa) change the
# rounding of the matmuls, not the algorithm: seeds run on OpenBLAS and on oneDNN are seeds of
# one configuration. `precision` (fp32 or bf16) is not among them: bf16 runs are grouped apart.
RUN_ONLY_KEYS = frozenset(('seed', 'budget', 'threads', 'env_timeout', 'checkpoint_replay',
                           'gemm_backend', 'gemm_backend_resolved', 'cpu_family', 'avx512f', 'avx512_bf16',
                           'onednn_isa'))
# keys that bags recorded before the key existed lack, with the value those runs were made with
# (a dict: per algorithm). budget_rule: CEM-SAC and SAC runs before it checked the budget inside
# a generation; CEM and CEM-TD3 always finished theirs.
LEGACY_VALUES = {'precision': 'fp32',
                 'budget_rule': {'cem_sac': 'cut_generation', 'sac': 'cut_generation',
                                 'cem': 'finish_generation', 'cem_td3': 'finish_generation'}}


def legacy_value(key, algo, table=None):
    """The value a bag of `algo` without `key` was made with (None: no such legacy key)."""
    value = (LEGACY_VALUES if table is None else table).get(key)
    return value.get(algo) if isinstance(value, dict) else value

# run status values
FINISHED = 'finished'        # RunEnd.finished == true: the budget was reached
INTERRUPTED = 'interrupted'  # RunEnd.finished == false: SIGINT or an error
KILLED = 'killed'            # no RunEnd: killed (SIGKILL), crashed or still recording


class BagError(Exception):
    """A bag that cannot be analysed. str() is '<path>: <what is wrong and how to fix it>'."""

    def __init__(self, path, what):
        Exception.__init__(self, '%s: %s' % (path, what))
        self.path = path
        self.what = what


@dataclass
class RunEnd:
    """The /cemsac/run_end message: why and where the run stopped."""
    finished: bool
    reason: str
    total_steps: int
    generation: int
    wall_time: float


@dataclass
class Run:
    """One training run read from its bag.

    steps / returns: the learning curve, x = LearningCurve.total_steps, y = return_mean,
    sorted by steps (stable; of several points at the same step the one recorded last is kept).
    """
    path: str                          # the bag (the first one for a merged run)
    run_id: str
    env_id: str
    algo: str
    profile: str
    seed: int
    budget: int
    contact_forces: str
    params: dict                       # RunConfig keys -> values
    yaml: str
    steps: np.ndarray                  # int64, learning-curve x
    returns: np.ndarray                # float64, return_mean
    return_std: np.ndarray             # float64
    generations: np.ndarray            # int64
    wall_times: np.ndarray             # float64
    end: Optional[RunEnd]
    last_total_steps: int              # the furthest total_steps any message reports
    num_fitness: int = 0
    fitness_steps: Optional[np.ndarray] = None   # loaded with with_fitness=True
    fitness_values: Optional[np.ndarray] = None
    fitness_origins: Optional[List[str]] = None
    paths: List[str] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    arm: str = ''        # the sweep arm, from the sweep folder's manifest.json (if any)
    variant: str = ''    # the group label within (env_id, algo): set by assign_variants

    @property
    def status(self):
        """FINISHED, INTERRUPTED (run_end with finished=false) or KILLED (no run_end)."""
        if self.end is None:
            return KILLED
        return FINISHED if self.end.finished else INTERRUPTED

    @property
    def finished(self):
        return self.status == FINISHED

    @property
    def final_score(self):
        """return_mean of the last learning-curve point (the point with the largest steps)."""
        return float(self.returns[-1])

    @property
    def final_steps(self):
        """total_steps of the last learning-curve point."""
        return int(self.steps[-1])

    @property
    def group_key(self):
        """(env_id, algo, variant): runs with the same key are seeds of one experiment.

        variant is the profile, unless runs of one algorithm and profile were made with
        different configurations (a sweep's arms): then it names the arm (assign_variants).
        """
        return (self.env_id, self.algo, self.variant or self.profile)

    @property
    def config_fingerprint(self):
        """The stored configuration without the keys that change no result (RUN_ONLY_KEYS:
        seed, budget, threads, the fp32 GEMM backend ...), a missing key read as LEGACY_VALUES
        says: runs with equal fingerprints are seeds of one configuration."""
        params = {k: legacy_value(k, self.algo) for k in LEGACY_VALUES}
        params.update(self.params)
        return tuple(sorted((k, v) for k, v in params.items() if k not in RUN_ONLY_KEYS))

    def status_text(self):
        """A short human description of how the run ended."""
        if self.end is None:
            return 'killed or still running (no %s message)' % TOPIC_RUN_END
        if self.end.finished:
            return 'finished (%s)' % (self.end.reason or 'budget reached')
        return 'interrupted (%s)' % (self.end.reason or 'no reason given')

    def progress_text(self):
        """'250000/1000000 (25.0%)' of the budget."""
        if self.budget > 0:
            return '%d/%d (%.1f%%)' % (self.last_total_steps, self.budget,
                                       100.0 * self.last_total_steps / self.budget)
        return '%d/?' % self.last_total_steps


def _describe_topics(info):
    items = ['%s [%s]' % (t, v.msg_type) for t, v in sorted(info.topics.items())]
    if len(items) > 6:
        items = items[:6] + ['... %d more' % (len(items) - 6)]
    return ', '.join(items) if items else 'none'


def _find_topic(info, canonical):
    """The bag's topic for a canonical run topic: by name and type, else by type alone."""
    wanted = RUN_TOPICS[canonical]
    t = info.topics.get(canonical)
    if t is not None and t.msg_type == wanted:
        return canonical
    candidates = sorted(name for name, v in info.topics.items() if v.msg_type == wanted)
    # prefer a namespaced copy of the canonical name (/robot1/cemsac/config)
    for name in candidates:
        if name.endswith(canonical):
            return name
    return candidates[0] if candidates else None


def _open_bag(path, reindex, warnings):
    """Open a bag for reading; returns (bag, temporary folder or None)."""
    if rosbag is None:
        raise BagError(path, 'cannot import the rosbag Python module; install python3-rosbag '
                             '(Debian) and use /usr/bin/python3')
    if not os.path.exists(path):
        raise BagError(path, 'no such file')
    if os.path.isdir(path):
        raise BagError(path, 'is a directory that holds no .bag files')
    if os.path.getsize(path) == 0:
        raise BagError(path, 'empty file (0 bytes), not a bag: the recording never started; '
                             'delete it')
    try:
        return rosbag.Bag(path, 'r'), None
    except rosbag.ROSBagUnindexedException:
        if not reindex:
            raise BagError(path, 'the bag is not indexed (the recording was killed or the file '
                                 'is truncated); repair it with `rosrun cemsac_ros run_outcome '
                                 '--repair %s` (the original is kept as .orig.bag; `rosbag '
                                 'reindex` drops chunks of a file cut inside its index) or pass '
                                 '--reindex to read a reindexed temporary copy' % path)
    except (ROSBagEncryptNotSupportedException, ROSBagEncryptException):
        raise BagError(path, 'the bag is encrypted; decrypt it with `rosbag decrypt` first')
    except rosbag.ROSBagException as e:
        raise BagError(path, 'not a readable rosbag (%s); is it a bag file, and complete?'
                       % (str(e).strip() or type(e).__name__))
    except OSError as e:
        raise BagError(path, 'cannot read the file: %s' % (e.strerror or e))
    except Exception as e:  # rosbag raises assorted errors on garbage input
        raise BagError(path, 'not a readable rosbag (%s: %s)' % (type(e).__name__, e))
    # unindexed and reindex requested: a repaired temporary copy (cemsac_analysis.reindex, the
    # implementation the sweep tools use too)
    try:
        tmpdir, copy = _reindex.reindexed_copy(path)
        bag = rosbag.Bag(copy, 'r')
    except BagError:
        raise
    except Exception as e:
        raise BagError(path, 'the bag is not indexed and could not be reindexed (%s: %s); the '
                             'file is damaged' % (type(e).__name__, e))
    warnings.append('the bag was not indexed (killed or truncated recording); read a '
                    'reindexed temporary copy (`rosrun cemsac_ros run_outcome --repair %s` '
                    'fixes the file)' % path)
    return bag, tmpdir


def _last_message(bag, topic):
    """The last message on a topic, decoding only that one."""
    last = None
    for _, raw, _ in bag.read_messages(topics=[topic], raw=True):
        last = raw
    if last is None:
        return None
    msg = last[4]()
    msg.deserialize(last[1])
    return msg


def _field(path, msg, name, topic):
    try:
        return getattr(msg, name)
    except AttributeError:
        raise BagError(path, 'the %s messages have no field `%s`: the bag was written with a '
                             'different cemsac_msgs version' % (topic, name))


def load_run(path, reindex=False, with_fitness=False):
    """Read one run bag. Raises BagError for anything that makes it unusable.

    reindex: read an unindexed (killed, truncated) bag through a reindexed temporary copy
      instead of failing; a warning is recorded in Run.warnings.
    with_fitness: also keep every /cemsac/fitness message (steps, fitness, origin).
    """
    warnings = []
    bag, tmpdir = _open_bag(path, reindex, warnings)
    try:
        return _read_run(path, bag, with_fitness, warnings, reindexed=tmpdir is not None)
    except BagError:
        raise
    except Exception as e:  # a damaged chunk in the middle of an indexed bag, say
        raise BagError(path, 'cannot read the messages (%s: %s); the bag is damaged'
                       % (type(e).__name__, e))
    finally:
        bag.close()
        if tmpdir is not None:
            shutil.rmtree(tmpdir, ignore_errors=True)


def _read_run(path, bag, with_fitness, warnings, reindexed=False):
    if bag.get_message_count() == 0 and reindexed:
        raise BagError(path, 'the bag is truncated and holds no complete message even after '
                             'reindexing; the run cannot be analysed, delete the file')
    if bag.get_message_count() == 0:
        raise BagError(path, 'empty bag (0 messages): the run wrote nothing; delete the file')
    info = bag.get_type_and_topic_info()

    # the configuration: the run's identity
    config_topic = _find_topic(info, TOPIC_CONFIG)
    if config_topic is None:
        raise BagError(path, 'no %s (%s) message: not a cemsac run bag (its topics: %s)'
                       % (TOPIC_CONFIG, TYPE_CONFIG, _describe_topics(info)))
    config = None
    for _, msg, _ in bag.read_messages(topics=[config_topic]):
        if config is None:
            config = msg
        elif getattr(msg, 'run_id', '') != getattr(config, 'run_id', ''):
            warnings.append('%d %s messages with different run_id; using the first'
                            % (info.topics[config_topic].message_count, config_topic))
            break
    first_topic = next(iter(bag.read_messages(raw=True)))[0]
    if first_topic != config_topic:
        warnings.append('the first message is on %s, not %s (expected from cemsac_trainer)'
                        % (first_topic, config_topic))
    # needed: env_id, algo (grouping), seed, budget; the rest is optional
    env_id = _field(path, config, 'env_id', config_topic)
    algo = _field(path, config, 'algo', config_topic)
    seed = int(_field(path, config, 'seed', config_topic))
    budget = int(_field(path, config, 'budget', config_topic))
    keys = list(getattr(config, 'keys', []))
    values = list(getattr(config, 'values', []))
    if not env_id or not algo:
        raise BagError(path, 'the %s message has an empty %s; the run cannot be grouped'
                       % (config_topic, 'env_id' if not env_id else 'algo'))

    # the end of the run
    end = None
    end_topic = _find_topic(info, TOPIC_RUN_END)
    if end_topic is not None:
        for _, msg, _ in bag.read_messages(topics=[end_topic]):
            end = RunEnd(finished=bool(_field(path, msg, 'finished', end_topic)),
                         reason=str(getattr(msg, 'reason', '')),
                         total_steps=int(getattr(msg, 'total_steps', 0)),
                         generation=int(getattr(msg, 'generation', -1)),
                         wall_time=float(getattr(msg, 'wall_time', float('nan'))))

    # the learning curve
    lc_topic = _find_topic(info, TOPIC_LEARNING_CURVE)
    points = []
    if lc_topic is not None:
        for _, msg, _ in bag.read_messages(topics=[lc_topic]):
            points.append((int(_field(path, msg, 'total_steps', lc_topic)),
                           float(_field(path, msg, 'return_mean', lc_topic)),
                           float(getattr(msg, 'return_std', float('nan'))),
                           int(getattr(msg, 'generation', -1)),
                           float(getattr(msg, 'wall_time', float('nan')))))
    if not points:
        if end is None:
            how = 'no %s either' % TOPIC_RUN_END
        else:
            how = '%s at %d steps, %s' % ('finished' if end.finished else 'interrupted',
                                          end.total_steps, end.reason or 'no reason given')
        raise BagError(path, 'no %s messages: the run (%s, %s, seed %d, budget %d) stopped '
                             'before its first evaluation point (%s), so it has no curve and '
                             'no score; delete it, or resume or rerun it'
                       % (TOPIC_LEARNING_CURVE, env_id, algo, seed, budget, how))
    steps = np.array([p[0] for p in points], dtype=np.int64)
    if np.any(np.diff(steps) < 0):
        warnings.append('the learning-curve points are not in step order; sorted them')
    # stable sort by steps; of equal steps keep the point recorded last
    order = np.argsort(steps, kind='stable')
    keep = np.ones(len(order), dtype=bool)
    keep[:-1] = steps[order][1:] != steps[order][:-1]
    order = order[keep]
    arr = np.array([[p[1], p[2], p[3], p[4]] for p in points], dtype=np.float64)[order]
    steps = steps[order]
    if not np.all(np.isfinite(arr[:, 0])):
        warnings.append('%d learning-curve points have a non-finite return_mean'
                        % int(np.sum(~np.isfinite(arr[:, 0]))))

    # how far the run got
    last_total = int(steps[-1])
    if end is not None:
        last_total = max(last_total, end.total_steps)
    fitness_steps, fitness_values, fitness_origins = [], [], []
    fit_topic = _find_topic(info, TOPIC_FITNESS)
    num_fitness = info.topics[fit_topic].message_count if fit_topic else 0
    if fit_topic is not None:
        if with_fitness:
            for _, msg, _ in bag.read_messages(topics=[fit_topic]):
                fitness_steps.append(int(_field(path, msg, 'total_steps', fit_topic)))
                fitness_values.append(float(_field(path, msg, 'fitness', fit_topic)))
                fitness_origins.append(str(getattr(msg, 'origin', '')))
            if fitness_steps:
                last_total = max(last_total, max(fitness_steps))
        else:
            last = _last_message(bag, fit_topic)
            if last is not None:
                last_total = max(last_total, int(_field(path, last, 'total_steps', fit_topic)))
    status_topic = _find_topic(info, TOPIC_STATUS)
    if status_topic is not None:
        last = _last_message(bag, status_topic)
        if last is not None:
            last_total = max(last_total, int(_field(path, last, 'total_steps', status_topic)))

    if end is not None and end.finished and budget > 0 and end.total_steps < budget:
        warnings.append('run_end says finished but total_steps %d < budget %d'
                        % (end.total_steps, budget))

    return Run(path=path, run_id=str(getattr(config, 'run_id', '')), env_id=str(env_id),
               algo=str(algo), profile=str(getattr(config, 'profile', '')), seed=seed,
               budget=budget, contact_forces=str(getattr(config, 'contact_forces', '')),
               params=dict(zip(keys, values)), yaml=str(getattr(config, 'yaml', '')),
               steps=steps, returns=arr[:, 0].copy(), return_std=arr[:, 1].copy(),
               generations=arr[:, 2].astype(np.int64), wall_times=arr[:, 3].copy(),
               end=end, last_total_steps=last_total, num_fitness=num_fitness,
               fitness_steps=np.array(fitness_steps, dtype=np.int64) if with_fitness else None,
               fitness_values=np.array(fitness_values) if with_fitness else None,
               fitness_origins=fitness_origins if with_fitness else None,
               paths=[path], warnings=warnings)


def expand_paths(args):
    """Command-line arguments -> bag paths; a folder stands for the .bag files below it.

    Within a folder, `*.orig.bag` files (the backups `rosbag reindex` leaves) are skipped, so a
    reindexed run is not read twice. Returns (paths, notes) where notes are warnings.
    """
    paths, notes = [], []
    for arg in args:
        if os.path.isdir(arg):
            found, skipped = [], 0
            for root, dirs, files in os.walk(arg):
                dirs.sort()
                for name in sorted(files):
                    if name.endswith('.orig.bag'):
                        skipped += 1
                    elif name.endswith('.bag'):
                        found.append(os.path.join(root, name))
            if skipped:
                notes.append('%s: skipped %d *.orig.bag backup(s) of reindexed bags'
                             % (arg, skipped))
            if found:
                paths.extend(found)
            else:
                paths.append(arg)  # load_run reports "a directory that holds no .bag files"
        else:
            paths.append(arg)
    return paths, notes


_STATUS_RANK = {FINISHED: 2, INTERRUPTED: 1, KILLED: 0}


def _pick_copy(runs):
    """Of several bags of one run (same run_id), the one to use, and a warning.

    cemsac_trainer resumes a run in place: it rebuilds the run's bag with every message up to
    the checkpoint and records on, keeping the old file as <bag>.before-resume. So bags that
    share a run_id are copies of one run at different stages (a backup, a copied file), not
    pieces to join: the one that got furthest is used (finished first, then the most steps,
    then the newest file), the others are named in a warning and ignored.
    """
    def rank(r):
        try:
            mtime = os.path.getmtime(r.path)
        except OSError:
            mtime = 0.0
        return (_STATUS_RANK[r.status], r.last_total_steps, mtime)
    best = max(runs, key=rank)
    for r in runs:
        if (r.env_id, r.algo, r.profile, r.seed) != (best.env_id, best.algo, best.profile,
                                                     best.seed):
            raise BagError(r.path, 'has the run_id %r of %s but a different configuration '
                                   '(%s/%s/%s/seed %d vs %s/%s/%s/seed %d); run ids must be '
                                   'unique' % (r.run_id, best.path, r.env_id, r.algo,
                                               r.profile, r.seed, best.env_id, best.algo,
                                               best.profile, best.seed))
    others = [r.path for r in runs if r is not best]
    best.warnings.append('%d bags hold run %s (a resumed run\'s .before-resume backup or a '
                         'copy); using this one (%s, %s), ignoring %s'
                         % (len(runs), best.run_id, best.status, best.progress_text(),
                            ', '.join(others)))
    return best


def load_runs(args, reindex=False, with_fitness=False):
    """Load every bag named by args (files or folders).

    Returns (runs, errors, notes): the usable runs, a BagError per unusable file, and warning
    lines. The same file named twice is read once. Of bags that share a non-empty run_id
    (copies of one run) only the one that got furthest is used (see _pick_copy).
    """
    paths, notes = expand_paths(args)
    runs, errors, seen = [], [], set()
    for path in paths:
        real = os.path.realpath(path)
        if real in seen:
            notes.append('%s: named more than once; read once' % path)
            continue
        seen.add(real)
        try:
            runs.append(load_run(path, reindex=reindex, with_fitness=with_fitness))
        except BagError as e:
            errors.append(e)
    by_id, merged = {}, []
    for run in runs:
        if run.run_id:
            by_id.setdefault(run.run_id, []).append(run)
        else:
            merged.append(run)
    for copies in by_id.values():
        if len(copies) == 1:
            merged.append(copies[0])
        else:
            try:
                merged.append(_pick_copy(copies))
            except BagError as e:
                errors.append(e)
    order = {p: i for i, p in enumerate(paths)}
    merged.sort(key=lambda r: order.get(r.path, 0))
    assign_variants(merged)
    for run in merged:
        notes.extend('%s: %s' % (run.path, w) for w in run.warnings)
    # two runs with one seed in one group: legal, but likely a copied bag
    seeds = {}
    for run in merged:
        seeds.setdefault(run.group_key + (run.seed,), []).append(run.path)
    for key, files in seeds.items():
        if len(files) > 1:
            notes.append('%d runs of %s/%s/%s share seed %d (%s); each counts as a run'
                         % (len(files), key[0], key[1], key[2], key[3], ', '.join(files)))
    return merged, errors, notes


def _sweep_arm(path, cache):
    """The arm of a bag inside a sweep folder (DIR/ENV/ARM/sSEED.bag with DIR/manifest.json),
    or ''. The manifest's bag paths are matched by their ENV/ARM/sSEED.bag tail, so a sweep
    folder copied or moved elsewhere (results committed to a repository) keeps its labels."""
    def tail(p):
        parts = os.path.normpath(p).split(os.sep)
        return os.sep.join(parts[-3:])
    real = os.path.realpath(path)
    top = os.path.dirname(os.path.dirname(os.path.dirname(real)))
    if top not in cache:
        arms = {}
        try:
            import json
            with open(os.path.join(top, 'manifest.json')) as f:
                for run in json.load(f).get('runs', []):
                    arms[tail(run['bag'])] = str(run.get('arm', ''))
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            pass
        cache[top] = arms
    return cache[top].get(tail(real), '')


def _differences(fingerprint, others):
    """'alpha=0.2, stop_rule=blocks': the keys whose values set this configuration apart."""
    mine = dict(fingerprint)
    keys = set()
    for other in others:
        theirs = dict(other)
        keys.update(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    return ', '.join('%s=%s' % (k, mine.get(k, '-')) for k in sorted(keys))


def assign_variants(runs):
    """Set Run.variant so that runs of one (env, algo) are grouped only when they share a
    configuration, and labelled by their sweep arm.

    A run's label is its sweep arm when it has one that is not the default ALGO_PROFILE name,
    else its profile. Runs of one (env_id, algo) with the same label but different stored
    configurations (arms with other overrides, runs of another sweep) are never pooled: each
    configuration's label gets the parameters that set it apart ('paper [alpha=0.2]').
    """
    cache = {}
    for r in runs:
        r.arm = _sweep_arm(r.path, cache)
        default_arm = '%s_%s' % (r.algo, r.profile)
        r.variant = r.arm if r.arm and r.arm != default_arm else r.profile
    by_label = {}
    for r in runs:
        by_label.setdefault((r.env_id, r.algo, r.variant), {}).setdefault(
            r.config_fingerprint, []).append(r)
    for configs in by_label.values():
        if len(configs) < 2:
            continue
        fingerprints = list(configs)
        for fp, members in configs.items():
            diff = _differences(fp, [o for o in fingerprints if o != fp])
            for r in members:
                r.variant = '%s [%s]' % (r.variant, diff)
    return runs


def group_runs(runs):
    """{(env_id, algo, profile): [runs]} in input order."""
    groups = {}
    for run in runs:
        groups.setdefault(run.group_key, []).append(run)
    return groups

