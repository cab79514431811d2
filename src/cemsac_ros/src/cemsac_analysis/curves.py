"""The learning curve of a group of runs (the seeds of one algorithm on one task).

The evaluation points of different seeds fall at different total_steps (a CEM generation's
length depends on its episodes), so each run is first put on a common grid:

  grid: the union of the group's evaluation steps (every step at which some run has a point),
    optionally cut at x_max.
  interp='step' (default): "the last value so far": at step x a run's value is the return_mean
    of its last point at or before x, i.e. the score its mean policy had when x steps had been
    used. On the union grid this is exact: no resampling error.
  interp='linear': linear between a run's consecutive points.
  A run has no value before its first point. After its last point it has none either, except
  a run that finished its budget: it keeps its final value up to the largest last step among
  the group's finished runs (they all end within one generation past the same budget; without
  this hold the curve's end would mix final and next-to-final values, and differ from the
  table's mean). A run that did not finish ends at its last point (no extrapolation).

At each grid step the group's mean and sample standard deviation (ddof=1; undefined for a
single run) are taken over the runs that have a value there; `count` says how many that is.
Where count < n (before the slowest run's first point, after the shortest run's last point)
the plot marks the curve as covering fewer seeds; common_only=True cuts the grid to the steps
where all runs have a value (from the largest first step to the smallest last step, finished
runs counting as ending at the hold step).
"""

from dataclasses import dataclass

import numpy as np

INTERPOLATIONS = ('step', 'linear')


@dataclass
class GroupCurve:
    steps: np.ndarray   # the grid (int64)
    mean: np.ndarray    # mean over the runs with a value (NaN where none)
    std: np.ndarray     # sample SD (ddof=1) where count >= 2, else NaN
    count: np.ndarray   # number of runs with a value at each grid step
    n: int              # number of runs in the group

    @property
    def full(self):
        """Grid steps where every run of the group has a value."""
        return self.count == self.n


def run_on_grid(steps, values, grid, interp='step', hold_until=None):
    """A run's values on the grid; NaN outside [steps[0], last], where last is steps[-1] or
    hold_until when larger (the final value is held up to it)."""
    steps = np.asarray(steps, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    grid_f = np.asarray(grid, dtype=np.float64)
    if interp not in INTERPOLATIONS:
        raise ValueError('interp must be one of %s, not %r' % (', '.join(INTERPOLATIONS), interp))
    last = steps[-1] if hold_until is None else max(steps[-1], float(hold_until))
    out = np.full(len(grid_f), np.nan)
    inside = (grid_f >= steps[0]) & (grid_f <= last)
    if interp == 'step':
        idx = np.searchsorted(steps, grid_f[inside], side='right') - 1
        out[inside] = values[idx]
    else:
        out[inside] = np.interp(grid_f[inside], steps, values)   # holds the ends
    return out


def group_curve(runs, interp='step', x_max=None, common_only=False):
    """Mean, SD and run count of a group's learning curves on their common grid.

    runs: objects with .steps, .returns and .finished (Run), or (steps, returns) pairs
      (taken as unfinished: no hold).
    """
    pairs, finished = [], []
    for r in runs:
        if hasattr(r, 'steps'):
            pairs.append((np.asarray(r.steps), np.asarray(r.returns)))
            finished.append(bool(getattr(r, 'finished', False)))
        else:
            pairs.append((np.asarray(r[0]), np.asarray(r[1])))
            finished.append(False)
    if not pairs:
        raise ValueError('group_curve needs at least one run')
    hold = max([int(s[-1]) for (s, _), f in zip(pairs, finished) if f], default=None)
    ends = [max(int(s[-1]), hold) if f else int(s[-1]) for (s, _), f in zip(pairs, finished)]
    grid = np.unique(np.concatenate([s for s, _ in pairs])).astype(np.int64)
    if common_only:
        lo = max(int(s[0]) for s, _ in pairs)
        hi = min(ends)
        grid = grid[(grid >= lo) & (grid <= hi)]
    if x_max is not None:
        grid = grid[grid <= x_max]
    mat = np.vstack([run_on_grid(s, v, grid, interp, hold_until=hold if f else None)
                     for (s, v), f in zip(pairs, finished)]) if len(grid) else \
        np.zeros((len(pairs), 0))
    has = ~np.isnan(mat)
    count = has.sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        total = np.where(has, mat, 0.0).sum(axis=0)
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
        dev = np.where(has, mat - mean, 0.0)
        var = (dev ** 2).sum(axis=0) / np.maximum(count - 1, 1)
        std = np.where(count >= 2, np.sqrt(var), np.nan)
    return GroupCurve(steps=grid, mean=mean, std=std, count=count, n=len(pairs))
