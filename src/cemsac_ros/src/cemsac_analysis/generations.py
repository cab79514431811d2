"""Per-generation anatomy of a run: where the steps went, who improved, how many updates.

Issue 8 asks why CEM-SAC's mean policy can trail SAC at 100k steps. The learning curve alone
cannot say; the bag can. For each generation (CEM-SAC, CEM-TD3, CEM; for SAC each evaluation
round) this reads from the run bag:

  - the fitness of the CEM samples, of the trained RL clones and of the elite (/cemsac/fitness),
  - the mean policy's evaluation return and the CEM standard deviation (/cemsac/learning_curve),
  - the counted interaction steps by what they were spent on (/cemsac/episode `kind`: "cem"
    samples, "rl_train" training episodes, "rl_score" fitness of a trained clone, "train" for
    SAC, "warmup"),
  - the gradient updates, recomputed from the stored schedule (updates_per_step,
    updates_per_step_late, late_trigger, learning_starts, replay_capacity in /cemsac/config;
    budget_fraction fires at the first generation start at or past that share of the budget)
    applied to the training episodes' steps in the order they ran. The trainer makes its
    updates in a hook after each stored step of a "rl_train" (CEM-SAC) or "train" (SAC) episode
    (sac_trainer.cpp, cem_sac_trainer.cpp); the same rule is applied here. CEM-TD3 trains between
    episodes and CEM does not train: their update counts are not recomputed (None).

Episodes are assigned to the generation whose learning-curve point follows them in the bag
(the trainer publishes a generation's episodes and fitness before its curve point).
Evaluation episodes ("eval") are neither counted nor stored, and the warm-up is counted only
when warmup_counted is true, as in the trainer.
"""

import collections
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from .runs import (BagError, TOPIC_EPISODE, TOPIC_FITNESS, TOPIC_LEARNING_CURVE, _find_topic,
                   load_run)

TRAIN_KINDS = {'cem_sac': 'rl_train', 'sac': 'train'}   # episodes whose steps drive updates
UNSTORED_KINDS = frozenset(('eval',))


@dataclass
class Generation:
    generation: int
    total_steps: int                  # counted steps at the curve point
    mean_return: float                # the curve point (mean policy; SAC: the current policy)
    cem_std_mean: float
    cem: List[float] = field(default_factory=list)     # fitness of the CEM samples
    rl: List[float] = field(default_factory=list)      # fitness of the trained clones
    elite: List[float] = field(default_factory=list)
    steps: Dict[str, int] = field(default_factory=lambda: collections.Counter())  # by kind
    train_episodes: int = 0
    updates: Optional[int] = None


@dataclass
class Anatomy:
    path: str
    env_id: str
    algo: str
    profile: str
    seed: int
    generations: List[Generation]
    updates: Optional[int]
    counted_steps: int
    steps_by_kind: Dict[str, int]
    wall_time: float = math.nan       # seconds, at the last curve point (LearningCurve.wall_time)

    @property
    def best(self):
        """(return, steps) of the best curve point; (nan, 0) without one."""
        pts = [(g.mean_return, g.total_steps) for g in self.generations if not math.isnan(g.mean_return)]
        return max(pts) if pts else (math.nan, 0)

    @property
    def last(self):
        g = self.generations[-1] if self.generations else None
        return (g.mean_return, g.total_steps) if g else (math.nan, 0)

    @property
    def updates_per_counted_step(self):
        if self.updates is None or self.counted_steps == 0:
            return None
        return self.updates / self.counted_steps


class Schedule:
    """The trainers' update rule (sac_trainer.cpp runUpdates, cem_sac_trainer.cpp sacUpdates)."""

    def __init__(self, params, path, budget=0):
        def num(key, default=None):
            v = params.get(key, default)
            if v is None:
                raise BagError(path, 'the stored configuration has no `%s`; the update count '
                                     'cannot be recomputed (a bag of another cemsac version?)'
                               % key)
            return float(v)
        self.per_step = int(num('updates_per_step'))
        self.per_step_late = int(num('updates_per_step_late'))
        self.trigger = params.get('late_trigger', 'never')
        self.trigger_value = num('late_trigger_value', 0)
        self.learning_starts = num('learning_starts', 0)
        self.capacity = num('replay_capacity')
        # budget_fraction (reference_code): late from the first generation start at or past
        # late_trigger_value x budget, as sac_updater.cpp's atGenerationStart
        self.budget = float(budget)
        self.late_fired = False

    def at_generation_start(self, counted):
        if self.trigger == 'budget_fraction' and counted >= self.trigger_value * self.budget:
            self.late_fired = True

    def updates_at(self, stored, counted):
        """Updates made after a step that left `stored` transitions and `counted` steps."""
        if stored < self.learning_starts:
            return 0
        if self.trigger == 'buffer_fraction':
            late = stored >= self.trigger_value * self.capacity
        elif self.trigger == 'counted_steps':
            late = counted >= self.trigger_value
        elif self.trigger == 'budget_fraction':
            late = self.late_fired
        else:
            late = False
        return self.per_step_late if late else self.per_step

    def episode_updates(self, length, stored, counted):
        """Updates during a training episode of `length` steps starting after `stored`/`counted`."""
        total = 0
        for s in range(1, length + 1):
            total += self.updates_at(stored + s, counted + s)
        return total


def anatomy(path):
    """Read one run bag into an Anatomy. Raises BagError for an unusable bag (an unindexed
    one included: `rosbag reindex` it first)."""
    run = load_run(path)
    import rosbag
    params = run.params
    warmup_counted = str(params.get('warmup_counted', 'false')).lower() == 'true'
    train_kind = TRAIN_KINDS.get(run.algo)
    schedule = Schedule(params, path, run.budget) if train_kind else None

    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
        topics = {}
        for canonical in (TOPIC_EPISODE, TOPIC_FITNESS, TOPIC_LEARNING_CURVE):
            t = _find_topic(info, canonical)
            if t is not None:
                topics[t] = canonical
        if TOPIC_LEARNING_CURVE not in topics.values():
            raise BagError(path, 'no learning-curve messages: the run ended before its first '
                                 'generation; nothing to analyse')
        if TOPIC_EPISODE not in topics.values():
            raise BagError(path, 'no /cemsac/episode messages: the bag was recorded without the '
                                 'episode summaries, so the steps cannot be attributed')
        gens = []
        pending = Generation(0, 0, math.nan, math.nan)
        stored = counted = 0
        total_updates = 0 if schedule else None
        if schedule:
            schedule.at_generation_start(counted)
        wall = math.nan
        by_kind = collections.Counter()
        for topic, msg, _ in bag.read_messages(topics=list(topics)):
            canonical = topics[topic]
            if canonical == TOPIC_EPISODE:
                kind = msg.kind or 'unknown'
                length = int(msg.length)
                is_counted = kind not in UNSTORED_KINDS and (kind != 'warmup' or warmup_counted)
                if schedule and kind == train_kind:
                    u = schedule.episode_updates(length, stored, counted)
                    pending.updates = (pending.updates or 0) + u
                    total_updates += u
                    pending.train_episodes += 1
                if kind not in UNSTORED_KINDS:
                    stored += length
                if is_counted:
                    counted += length
                    pending.steps[kind] += length
                    by_kind[kind] += length
            elif canonical == TOPIC_FITNESS:
                bucket = {'cem': pending.cem, 'rl': pending.rl, 'elite': pending.elite}
                if run.algo != 'sac' and msg.origin in bucket:
                    bucket[msg.origin].append(float(msg.fitness))
            else:
                pending.generation = int(msg.generation)
                pending.total_steps = int(msg.total_steps)
                pending.mean_return = float(msg.return_mean)
                pending.cem_std_mean = float(msg.cem_std_mean)
                wall = float(msg.wall_time)
                if schedule and pending.updates is None:
                    pending.updates = 0
                gens.append(pending)
                pending = Generation(len(gens), 0, math.nan, math.nan)
                if schedule:
                    schedule.at_generation_start(counted)
    return Anatomy(path=path, env_id=run.env_id, algo=run.algo, profile=run.profile,
                   seed=run.seed, generations=gens, updates=total_updates,
                   counted_steps=counted, steps_by_kind=dict(by_kind), wall_time=wall)


def _fmt(x, spec='%.0f'):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return '-'
    return spec % x


def _stat(values, fn):
    return fn(values) if values else None


def format_anatomy(a, per_generation=True):
    """The text report of one run: a table per generation and a summary line."""
    lines = ['%s  %s %s (%s) seed %d' % (a.path, a.env_id, a.algo, a.profile, a.seed)]
    if per_generation:
        lines.append('%4s %8s %8s %8s %8s %8s %8s %8s %7s %8s %8s' % (
            'gen', 'steps', 'mean', 'cem_max', 'cem_avg', 'rl_max', 'rl_avg', 'elite', 'cem_std',
            'train_ep', 'updates'))
        for g in a.generations:
            lines.append('%4d %8d %8s %8s %8s %8s %8s %8s %7s %8s %8s' % (
                g.generation, g.total_steps, _fmt(g.mean_return),
                _fmt(_stat(g.cem, max)), _fmt(_stat(g.cem, lambda v: sum(v) / len(v))),
                _fmt(_stat(g.rl, max)), _fmt(_stat(g.rl, lambda v: sum(v) / len(v))),
                _fmt(_stat(g.elite, max)), _fmt(g.cem_std_mean, '%.4f'),
                g.train_episodes if a.algo in TRAIN_KINDS else '-', _fmt(g.updates, '%d')))
    kinds = ', '.join('%s %d (%.0f%%)' % (k, v, 100.0 * v / max(1, a.counted_steps))
                      for k, v in sorted(a.steps_by_kind.items(), key=lambda kv: -kv[1]))
    upc = a.updates_per_counted_step
    lines.append('counted steps %d: %s; updates %s (%s per counted step)'
                 % (a.counted_steps, kinds, _fmt(a.updates, '%d'), _fmt(upc, '%.3f')))
    (last, last_at), (best, best_at) = a.last, a.best
    lines.append('curve: last %s at %d, best %s at %d; wall time %s s'
                 % (_fmt(last, '%.1f'), last_at, _fmt(best, '%.1f'), best_at, _fmt(a.wall_time)))
    return '\n'.join(lines)


def anatomy_dict(a):
    """A JSON-ready dict of an Anatomy (NaN as None)."""
    def clean(x):
        return None if isinstance(x, float) and math.isnan(x) else x
    return {
        'path': a.path, 'env_id': a.env_id, 'algo': a.algo, 'profile': a.profile,
        'seed': a.seed, 'counted_steps': a.counted_steps, 'steps_by_kind': a.steps_by_kind,
        'updates': a.updates, 'updates_per_counted_step': a.updates_per_counted_step,
        'wall_time': clean(a.wall_time),
        'last': {'return': clean(a.last[0]), 'steps': a.last[1]},
        'best': {'return': clean(a.best[0]), 'steps': a.best[1]},
        'generations': [{
            'generation': g.generation, 'total_steps': g.total_steps,
            'mean_return': clean(g.mean_return), 'cem_std_mean': clean(g.cem_std_mean),
            'cem': g.cem, 'rl': g.rl, 'elite': g.elite, 'steps': dict(g.steps),
            'train_episodes': g.train_episodes, 'updates': g.updates,
        } for g in a.generations],
    }
