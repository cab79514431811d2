"""Write synthetic but realistic run bags, with the real cemsac_msgs types, for tests and demos.

A bag written here has the layout cemsac_trainer writes: /cemsac/config first, then per
generation (CEM, CEM-SAC, CEM-TD3) or per evaluation round (SAC) the /cemsac/fitness and
/cemsac/episode messages of its episodes, one /cemsac/learning_curve point and one
/cemsac/status message, and /cemsac/run_end last when the run stopped cleanly.

    from cemsac_analysis.testing import write_run_bag
    info = write_run_bag('/tmp/a.bag', env_id='Hopper-v3', algo='sac', seed=3,
                         returns=[100, 800, 2500])      # the learning curve's return_mean
    info['final_score']   # 2500.0, what summarize_runs reports for this run

Needs cemsac_msgs built and on PYTHONPATH (source the workspace's devel/setup.bash).
"""

import os
import uuid
import zlib

import numpy as np

ENDS = ('finished', 'interrupted', 'killed')


def _time(sec):
    import genpy
    return genpy.Time.from_sec(sec)


def synthetic_returns(num_points, final_return, seed, noise=0.05, salt=''):
    """A saturating learning curve that ends near final_return, with relative noise.

    The noise depends on seed and salt (write_run_bag passes env_id/algo/profile).
    """
    rng = np.random.default_rng([seed + 7919, zlib.crc32(salt.encode())])
    x = np.linspace(1.0 / num_points, 1.0, num_points)
    base = final_return * (1.0 - np.exp(-4.0 * x)) / (1.0 - np.exp(-4.0))
    return base * (1.0 + noise * rng.standard_normal(num_points))


def _split(total, parts, rng):
    """total steps as `parts` positive integers that vary (episodes of different lengths)."""
    parts = max(1, min(parts, total))
    w = rng.uniform(0.5, 1.5, parts)
    cuts = np.floor(np.cumsum(w) / w.sum() * total).astype(np.int64)
    cuts[-1] = total
    sizes = np.diff(np.concatenate([[0], cuts]))
    # make every piece at least 1 step (total >= parts)
    while np.any(sizes < 1):
        i, j = int(np.argmin(sizes)), int(np.argmax(sizes))
        sizes[i] += 1
        sizes[j] -= 1
    return sizes


def write_run_bag(path, env_id='Hopper-v3', algo='cem_sac', profile='paper', seed=0,
                  budget=50000, returns=None, num_points=20, final_return=3000.0, noise=0.05,
                  end='finished', stop_fraction=0.5, population=10, run_id=None,
                  start_time=1700000000.0, steps_per_second=2000.0, contact_forces='benchmark',
                  with_learning_curve=True, with_episodes=True, with_status=True,
                  truncate=None, reason=None, chunk_threshold=16 * 1024, lead_time=0.5,
                  extra_params=None):
    """Write one synthetic run bag and describe what was written.

    returns: the learning curve's return_mean values, one per evaluation point (default: a
      synthetic curve of num_points points ending near final_return).
    end: 'finished' (run_end finished=true; the last point at or just past the budget),
      'interrupted' (run_end finished=false, stopped at stop_fraction of the budget), or
      'killed' (no run_end, stopped at stop_fraction of the budget).
    truncate: None, or a fraction in (0, 1): cut the file to that share of its bytes after
      writing, as a SIGKILL leaves it (the bag is then unindexed).
    chunk_threshold: bag chunk size in bytes; small, so that a truncated bag keeps most chunks
      (as a trainer's long recording does) and `rosbag reindex` recovers them.
    lead_time: seconds of bag time between the config and the first episode (the trainer's
      set-up); it also gives subscribers of a replay time to connect.
    extra_params: more RunConfig keys -> values (a sweep arm's overrides, say).
    steps_per_second: sets the bag's time span (wall_time = total_steps / steps_per_second),
      which is how long `rosbag play -r 1` takes to replay it.
    Returns a dict: path, run_id, steps, returns (the learning-curve points), final_score,
      total_steps, budget, num_fitness, end.
    """
    import rosbag
    from cemsac_msgs.msg import (EpisodeSummary, Fitness, LearningCurve, RunConfig, RunEnd,
                                 TrainerStatus)
    import yaml

    if end not in ENDS:
        raise ValueError('end must be one of %s, not %r' % (', '.join(ENDS), end))
    rng = np.random.default_rng(seed)
    if returns is None:
        returns = synthetic_returns(num_points, final_return, seed, noise,
                                    salt='%s/%s/%s' % (env_id, algo, profile))
    returns = [float(r) for r in returns]
    n = len(returns)
    if run_id is None:
        run_id = '%s_%s_%s_s%d_%s' % (env_id, algo, profile, seed, uuid.uuid4().hex[:8])

    # how many counted steps each evaluation point adds
    if end == 'finished':
        target = budget + int(rng.integers(0, 50))   # the last generation overshoots a little
    else:
        target = max(n, int(budget * stop_fraction))
    if algo == 'sac':
        gen_steps = np.full(n, target // n, dtype=np.int64)   # SAC: every eval_every steps
        gen_steps[-1] += target - int(gen_steps.sum())
    else:
        gen_steps = _split(target, n, rng)                    # CEM generations vary in length
    totals = np.cumsum(gen_steps)

    params = {
        'algo': algo, 'env_id': env_id, 'profile': profile, 'seed': str(seed),
        'budget': str(budget), 'cem.population': str(population), 'sac.alpha': '0.05',
        'sac.batch_size': '256', 'sac.gamma': '0.99', 'eval.episodes': '1',
        'writer': 'cemsac_analysis.testing (synthetic)',
    }
    params.update({str(k): str(v) for k, v in (extra_params or {}).items()})
    keys = sorted(params)

    bag = rosbag.Bag(path, 'w', chunk_threshold=int(chunk_threshold))
    try:
        def stamp(msg, t):
            msg.header.stamp = _time(t)
            return msg

        t0 = float(start_time)
        cfg = RunConfig(run_id=run_id, env_id=env_id, algo=algo, profile=profile,
                        seed=int(seed), budget=int(budget), contact_forces=contact_forces,
                        keys=keys, values=[str(params[k]) for k in keys],
                        yaml=yaml.safe_dump(params, sort_keys=True))
        bag.write('/cemsac/config', stamp(cfg, t0), _time(t0))

        total, num_fit, episode = 0, 0, 0
        best = float('-inf')
        for g in range(n):
            size = 1 if algo == 'sac' else population
            lengths = _split(int(gen_steps[g]), size, rng)
            for i, length in enumerate(lengths):
                total += int(length)
                wall = lead_time + total / steps_per_second
                t = t0 + wall
                if algo == 'sac':
                    origin = 'mean'
                elif algo in ('cem_sac', 'cem_td3') and i >= size // 2:
                    origin = 'rl'
                elif g > 0 and i == 0:
                    origin = 'elite'
                else:
                    origin = 'cem'
                fit = returns[g] * float(rng.uniform(0.6, 1.15))
                best = max(best, fit)
                bag.write('/cemsac/fitness',
                          stamp(Fitness(generation=g, index=i, origin=origin, fitness=fit,
                                        episode_length=int(min(length, 1000)),
                                        total_steps=total), t), _time(t))
                num_fit += 1
                if with_episodes:
                    terminated = bool(length < 1000)
                    bag.write('/cemsac/episode',
                              stamp(EpisodeSummary(env_index=0, episode=episode, return_=fit,
                                                   length=int(min(length, 1000)),
                                                   terminated=terminated,
                                                   truncated=not terminated,
                                                   reason='terminated' if terminated
                                                   else 'time_limit'), t), _time(t))
                    episode += 1
            wall = lead_time + total / steps_per_second
            t = t0 + wall + 1e-3
            if with_learning_curve:
                nan = float('nan')
                lc = LearningCurve(total_steps=total, generation=g, wall_time=wall,
                                   return_mean=returns[g], return_std=abs(returns[g]) * 0.02,
                                   return_min=returns[g] * 0.97, return_max=returns[g] * 1.03,
                                   num_episodes=1, best_fitness=nan if algo == 'sac' else best,
                                   cem_std_mean=nan if algo == 'sac' else 0.1 / (g + 1),
                                   critic_loss=nan if algo == 'cem' else 1.0 / (g + 1),
                                   actor_loss=nan if algo == 'cem' else -returns[g] / 100.0,
                                   alpha=0.05 if algo in ('sac', 'cem_sac') else nan,
                                   entropy=-1.0 if algo in ('sac', 'cem_sac') else nan)
                bag.write('/cemsac/learning_curve', stamp(lc, t), _time(t))
            if with_status:
                st = TrainerStatus(algo=algo, env_id=env_id, generation=g, total_steps=total,
                                   budget=int(budget), steps_per_second=steps_per_second,
                                   updates_per_second=2 * steps_per_second,
                                   eta_seconds=max(0.0,
                                                   (budget - total) / steps_per_second),
                                   phase='mean_eval',
                                   summary='gen %d steps %d/%d return %.1f'
                                           % (g, total, budget, returns[g]))
                bag.write('/cemsac/status', stamp(st, t + 1e-3), _time(t + 1e-3))

        if end != 'killed':
            wall = lead_time + total / steps_per_second
            t = t0 + wall + 0.01
            finished = end == 'finished'
            msg = RunEnd(finished=finished,
                         reason=reason or ('budget_reached' if finished else 'interrupted'),
                         total_steps=total, generation=n - 1, wall_time=wall)
            bag.write('/cemsac/run_end', stamp(msg, t), _time(t))
    finally:
        bag.close()

    if truncate is not None:
        size = os.path.getsize(path)
        with open(path, 'r+b') as f:
            f.truncate(int(size * float(truncate)))

    return {'path': path, 'run_id': run_id, 'env_id': env_id, 'algo': algo,
            'profile': profile, 'seed': seed, 'steps': [int(s) for s in totals],
            'returns': returns if with_learning_curve else [],
            'final_score': returns[-1] if with_learning_curve else None,
            'total_steps': total, 'budget': budget, 'num_fitness': num_fit, 'end': end}


def cut_in_index(path, into=0):
    """Truncate a closed bag inside its index: `into` bytes past the start of the index (the
    connection and chunk info records after the last chunk), so that every chunk is intact but
    the bag is unindexed, as an interrupted copy or a full disk during the close can leave it.
    into < 0 counts from the end of the file. Returns the new size."""
    from .reindex import header_index_pos
    pos = header_index_pos(path)
    size = os.path.getsize(path)
    if not pos or pos >= size:
        raise ValueError('%s: not a closed, indexed bag' % path)
    cut = pos + into if into >= 0 else size + into
    if not pos <= cut < size:
        raise ValueError('%s: %d is not inside the index [%d, %d)' % (path, cut, pos, size))
    with open(path, 'r+b') as f:
        f.truncate(cut)
    return cut


SEPARATOR = '=' * 80


def changed_definition(msg_class, drop=(), add=()):
    """The full message definition of msg_class with fields dropped and added (lines such as
    'string note'): what another cemsac_msgs version would have recorded."""
    text = msg_class._full_text
    head, sep, deps = text.partition('\n' + SEPARATOR)
    lines = [l for l in head.split('\n')
             if not (l.split() and len(l.split()) >= 2 and l.split()[1] in drop)]
    return '\n'.join(lines + list(add)) + sep + deps


def rewrite_bag(src, dst, definitions):
    """Copy a bag, re-encoding the messages of some topics with other message definitions.

    definitions: {topic: (msg_type, full definition text)}. Fields are copied by name; fields
    only the new definition has keep their defaults. The copy records the new definitions and
    md5sums, as a bag written with another cemsac_msgs version would.
    """
    import genpy.dynamic
    import rosbag
    classes = {topic: genpy.dynamic.generate_dynamic(t, text)[t]
               for topic, (t, text) in definitions.items()}
    with rosbag.Bag(src) as inbag, rosbag.Bag(dst, 'w', chunk_threshold=16 * 1024) as outbag:
        for topic, msg, t in inbag.read_messages():
            cls = classes.get(topic)
            if cls is not None:
                new = cls()
                for slot in cls.__slots__:
                    if hasattr(msg, slot):
                        setattr(new, slot, getattr(msg, slot))
                msg = new
            outbag.write(topic, msg, t)
    return dst


def other_version_definitions():
    """Definitions that differ from the built cemsac_msgs, for replay/reading tests:
    LearningCurve without its loss fields and wall_time, TrainerStatus without eta_seconds,
    EpisodeSummary with an extra field, RunConfig with an extra field and without
    contact_forces."""
    from cemsac_msgs.msg import EpisodeSummary, LearningCurve, RunConfig, TrainerStatus
    return {
        '/cemsac/learning_curve': ('cemsac_msgs/LearningCurve', changed_definition(
            LearningCurve, drop=('critic_loss', 'actor_loss', 'alpha', 'entropy',
                                 'wall_time'))),
        '/cemsac/status': ('cemsac_msgs/TrainerStatus',
                           changed_definition(TrainerStatus, drop=('eta_seconds',))),
        '/cemsac/episode': ('cemsac_msgs/EpisodeSummary',
                            changed_definition(EpisodeSummary, add=('string note',))),
        '/cemsac/config': ('cemsac_msgs/RunConfig',
                           changed_definition(RunConfig, drop=('contact_forces',),
                                              add=('string git_commit',))),
    }


def write_other_bag(path):
    """A bag from another tool: std_msgs/String on /chatter, no cemsac topics."""
    import rosbag
    from std_msgs.msg import String
    with rosbag.Bag(path, 'w') as bag:
        for i in range(3):
            bag.write('/chatter', String(data='hello %d' % i), _time(1700000000.0 + i))
    return path


def write_empty_bag(path):
    """A valid bag with no messages."""
    import rosbag
    rosbag.Bag(path, 'w').close()
    return path
