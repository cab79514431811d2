"""The final-score table: the layout of the paper's Table III, with Welch's t-tests.

Definitions (docs/analysis.md explains them for users):
  final score of a run: return_mean of its last /cemsac/learning_curve point (the point with
    the largest total_steps). The paper reports the score after the 1e6-step budget; a run
    that finished its budget has its last evaluation at (or just past) the budget.
  cell (task, algorithm, profile or sweep arm; runs/assign_variants): mean and sample SD (ddof=1) of the final scores of the
    runs that finished their budget (RunEnd.finished == true), and their number n. Runs that
    did not finish are listed apart and never enter a mean.
  p-value: Welch's t-test (scipy.stats.ttest_ind, equal_var=False) of a baseline's final
    scores against CEM-SAC's on the same task, when both have >= 2 finished runs. The CEM-SAC
    group compared with is the one of the same profile, else the default profile's. The paper
    used Student's t-test; Welch's does not assume equal variances (SAC's SD is several times
    CEM's). p < alpha (0.05) is marked with '*', as the paper highlights significant results.
"""

import csv
import io
import warnings
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from . import naming
from .runs import FINISHED, TOPIC_LEARNING_CURVE

ALPHA = 0.05


@dataclass
class Cell:
    env_id: str
    algo: str
    profile: str
    label: str
    runs: list                    # finished runs
    unfinished: list              # runs of this group that did not finish
    scores: np.ndarray
    reference: Optional['Cell'] = None
    p_value: Optional[float] = None
    t_stat: Optional[float] = None

    @property
    def n(self):
        return len(self.runs)

    @property
    def mean(self):
        return float(np.mean(self.scores)) if self.n else float('nan')

    @property
    def sd(self):
        return float(np.std(self.scores, ddof=1)) if self.n >= 2 else float('nan')

    @property
    def budgets(self):
        return sorted({r.budget for r in self.runs})

    @property
    def final_steps(self):
        return [r.final_steps for r in self.runs]

    def significant(self, alpha=ALPHA):
        return self.p_value is not None and not np.isnan(self.p_value) and self.p_value < alpha


@dataclass
class Summary:
    tasks: List[str]
    columns: List[tuple]          # (algo, profile) in display order
    labels: dict                  # (algo, profile) -> column label
    cells: dict                   # (env_id, algo, profile) -> Cell
    finished: list
    unfinished: list
    alpha: float = ALPHA
    notes: List[str] = field(default_factory=list)


def welch(a, b):
    """(t, p) of Welch's t-test, or (None, None) with fewer than 2 values on a side.

    p is NaN when both samples have zero variance (the test is undefined there).
    """
    from scipy import stats
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if len(a) < 2 or len(b) < 2:
        return None, None
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        warnings.simplefilter('ignore')
        res = stats.ttest_ind(a, b, equal_var=False)
    return float(res.statistic), float(res.pvalue)


def welch_from_stats(scores, mean, sd, n):
    """(t, p) of Welch's t-test of final scores against a published mean, SD and n (a paper's
    or a library's table: scipy.stats.ttest_ind_from_stats, equal_var=False), or (None, None)
    with fewer than 2 scores or n < 2."""
    from scipy import stats
    a = np.asarray(scores, dtype=np.float64)
    if len(a) < 2 or n < 2:
        return None, None
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        warnings.simplefilter('ignore')
        res = stats.ttest_ind_from_stats(float(a.mean()), float(a.std(ddof=1)), len(a),
                                         float(mean), float(sd), int(n), equal_var=False)
    return float(res.statistic), float(res.pvalue)


def published_lines(summary, published):
    """One line per published figure (env_id, algo, mean, sd, n, source) and each cell of that
    task and algorithm: ours against it, with Welch's t-test (n >= 2), and for a one-run cell
    its distance from the published mean in published SDs."""
    lines = []
    for env_id, algo, mean, sd, n, source in published:
        cells = [c for (e, a, _), c in sorted(summary.cells.items()) if e == env_id and a == algo]
        if not cells:
            lines.append('%s %s: no runs to compare with %s' % (env_id, algo, source))
            continue
        for c in cells:
            t, pv = welch_from_stats(c.scores, mean, sd, n)
            ours = ('%.1f +- %.1f' % (c.mean, c.sd)) if c.n >= 2 else (
                '%.1f' % c.mean if c.n == 1 else 'n/a')
            line = ('%s %s: %s (n=%d) against %s %.1f +- %.1f (n=%d): Welch t=%s, p=%s%s'
                    % (env_id, c.label, ours, c.n, source, mean, sd, n, _num(t), _num(pv),
                       ' *' if pv is not None and pv < summary.alpha else ''))
            if c.n == 1 and sd > 0:
                # One run has no spread of its own, so no test; where it falls in the published
                # spread, in its SDs, is all one seed can say (e.g. -2.5: below 99 % of a normal).
                line += '; one run: %+.2f published SDs from its mean' % ((c.mean - mean) / sd)
            lines.append(line)
    return lines


def reach_rows(summary, fractions):
    """How early each algorithm gets there (the paper's "discovers competitive policies much
    earlier"): per task, the task's best final score (the largest cell mean among its finished
    cells) and, per cell, the first counted step at which the cell's mean curve
    (curves.group_curve over its finished runs, 'step' interpolation) reaches each fraction of
    it; None where it never does. A task whose best final score is not positive has no such
    target (a fraction of a negative score lies above it) and is left out.
    Returns [(env_id, best, label, [step or None per fraction])] in the table's order."""
    from .curves import group_curve
    rows = []
    for env_id in summary.tasks:
        cells = [summary.cells[(env_id,) + col] for col in summary.columns
                 if (env_id,) + col in summary.cells and summary.cells[(env_id,) + col].n]
        if not cells:
            continue
        best = max(c.mean for c in cells)
        if not best > 0:
            continue
        for c in cells:
            curve = group_curve(c.runs)
            firsts = []
            for f in fractions:
                hit = np.nonzero(curve.mean >= f * best)[0]
                firsts.append(int(curve.steps[hit[0]]) if len(hit) else None)
            rows.append((env_id, best, c.label, firsts))
    return rows


def format_reach(rows, fractions):
    """reach_rows as a Markdown table."""
    head = ['task', 'best final score', 'column'] + ['%g %%' % (100 * f) for f in fractions]
    out = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for env_id, best, label, firsts in rows:
        cells = ['{:,}'.format(s) if s is not None else 'not reached' for s in firsts]
        out.append('| %s | %.1f | %s | %s |' % (env_id, best, _md_escape(label), ' | '.join(cells)))
    return '\n'.join(out) + '\n'


def _reference(cells, env_id, algo, profile):
    """The CEM-SAC cell a (env, algo, profile) cell is tested against, or None."""
    ref_algo = naming.REFERENCE_ALGO
    if algo != ref_algo and (env_id, ref_algo, profile) in cells:
        return cells[(env_id, ref_algo, profile)]
    for p in naming.UNLABELLED_PROFILES:
        c = cells.get((env_id, ref_algo, p))
        if c is not None and (c.algo, c.profile) != (algo, profile):
            return c
    return None


def summarize(runs, alpha=ALPHA):
    finished = [r for r in runs if r.status == FINISHED]
    unfinished = [r for r in runs if r.status != FINISHED]
    tasks = sorted({r.env_id for r in runs}, key=naming.task_sort_key)
    columns = sorted({(r.algo, r.group_key[2]) for r in runs},
                     key=lambda c: naming.group_sort_key(*c))
    shown = naming.profiles_to_show(columns)
    labels = {c: naming.group_label(c[0], c[1], c in shown) for c in columns}
    cells = {}
    for r in runs:
        key = r.group_key
        if key not in cells:
            cells[key] = Cell(env_id=r.env_id, algo=r.algo, profile=r.group_key[2],
                              label=labels[(r.algo, r.group_key[2])], runs=[], unfinished=[],
                              scores=np.zeros(0))
        (cells[key].runs if r.status == FINISHED else cells[key].unfinished).append(r)
    for cell in cells.values():
        cell.scores = np.array([r.final_score for r in cell.runs], dtype=np.float64)
    for key, cell in cells.items():
        ref = _reference(cells, *key)
        if ref is not None and ref is not cell:
            cell.reference = ref
            cell.t_stat, cell.p_value = welch(cell.scores, ref.scores)
    summary = Summary(tasks=tasks, columns=columns, labels=labels, cells=cells,
                      finished=finished, unfinished=unfinished, alpha=alpha)
    for env_id in tasks:
        budgets = sorted({r.budget for r in finished if r.env_id == env_id})
        if len(budgets) > 1:
            summary.notes.append('%s: finished runs have different budgets (%s); their final '
                                 'scores are not comparable'
                                 % (env_id, ', '.join(str(b) for b in budgets)))
    for cell in cells.values():
        if cell.n and not np.all(np.isfinite(cell.scores)):
            summary.notes.append('%s %s: a final score is not finite' % (cell.env_id, cell.label))
    return summary


def _num(x, fmt='%.3f'):
    if x is None or np.isnan(x):
        return 'n/a'
    return fmt % x


def _p_text(p):
    if p is None:
        return None
    if np.isnan(p):
        return 'n/a'
    return '%.3g' % p


def cell_text(cell, alpha=ALPHA):
    """'3543.060 ± 303.548 (n=30); p=0.0210*' for Markdown."""
    if cell is None:
        return '–'
    if cell.n == 0:
        text = '–'
    else:
        text = '%s ± %s (n=%d)' % (_num(cell.mean), _num(cell.sd), cell.n)
        p = _p_text(cell.p_value)
        if p is not None:
            text += '; p=%s%s' % (p, '*' if cell.significant(alpha) else '')
    if cell.unfinished:
        text += '; +%d unfinished' % len(cell.unfinished)
    return text


def _md_escape(text):
    return str(text).replace('|', '\\|')


def format_markdown(summary):
    out = []
    ref_name = naming.algo_name(naming.REFERENCE_ALGO)
    out.append('## Final performance')
    out.append('')
    out.append('Final score of a run: return_mean of its last %s point. Cell: mean ± SD '
               '(sample SD) over the n runs that finished their budget; p: Welch\'s t-test '
               'against %s on the same task (both n >= 2); * p < %g.'
               % (TOPIC_LEARNING_CURVE, ref_name, summary.alpha))
    out.append('')
    header = ['Environment'] + [summary.labels[c] for c in summary.columns] + ['Budget']
    out.append('| ' + ' | '.join(_md_escape(h) for h in header) + ' |')
    out.append('|' + '---|' * len(header))
    for env_id in summary.tasks:
        row = [env_id]
        for algo, profile in summary.columns:
            row.append(cell_text(summary.cells.get((env_id, algo, profile)), summary.alpha))
        budgets = sorted({r.budget for r in summary.finished if r.env_id == env_id})
        row.append(', '.join(str(b) for b in budgets) if budgets else '–')
        out.append('| ' + ' | '.join(_md_escape(x) for x in row) + ' |')
    if not summary.finished:
        out.append('')
        out.append('No run finished its budget: the table has no scores.')
    out.append('')
    out.append('### Runs that did not finish their budget (not in the table)')
    out.append('')
    if not summary.unfinished:
        out.append('None: all %d runs finished their budget.' % len(summary.finished))
    else:
        out.append('| File | Environment | Algorithm | Profile | Seed | Status | Steps/budget '
                   '| Last return |')
        out.append('|---|---|---|---|---|---|---|---|')
        for r in sorted(summary.unfinished,
                        key=lambda r: (naming.task_sort_key(r.env_id),
                                       naming.group_sort_key(r.algo, r.group_key[2]), r.seed,
                                       r.path)):
            out.append('| ' + ' | '.join(_md_escape(x) for x in (
                ', '.join(r.paths), r.env_id, naming.algo_name(r.algo), r.profile, r.seed,
                r.status_text(), r.progress_text(),
                '%s at %d' % (_num(r.final_score), r.final_steps))) + ' |')
    return '\n'.join(out) + '\n'


CSV_FIELDS = ('env_id', 'algo', 'profile', 'label', 'n', 'mean', 'sd', 'min', 'max', 'budget',
              'final_steps_min', 'final_steps_max', 'reference', 'p_value', 'significant',
              'n_unfinished')

RUNS_CSV_FIELDS = ('file', 'run_id', 'env_id', 'algo', 'profile', 'seed', 'budget', 'status',
                   'reason', 'total_steps', 'final_steps', 'final_score', 'num_points',
                   'in_table')


def _csv_num(x):
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return ''
    return repr(float(x)) if isinstance(x, (float, np.floating)) else str(x)


def format_csv(summary):
    """One row per (task, algorithm, profile) cell, in table order."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(CSV_FIELDS)
    for env_id in summary.tasks:
        for algo, profile in summary.columns:
            c = summary.cells.get((env_id, algo, profile))
            if c is None:
                continue
            w.writerow([
                env_id, algo, profile, c.label, c.n, _csv_num(c.mean), _csv_num(c.sd),
                _csv_num(float(np.min(c.scores))) if c.n else '',
                _csv_num(float(np.max(c.scores))) if c.n else '',
                ' '.join(str(b) for b in c.budgets),
                min(c.final_steps) if c.n else '', max(c.final_steps) if c.n else '',
                c.reference.label if c.reference is not None else '',
                _csv_num(c.p_value), 'true' if c.significant(summary.alpha) else 'false',
                len(c.unfinished)])
    return buf.getvalue()


def format_runs_csv(runs):
    """One row per run: where it stopped and its final score."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(RUNS_CSV_FIELDS)
    for r in runs:
        w.writerow([' '.join(r.paths), r.run_id, r.env_id, r.algo, r.profile, r.seed, r.budget,
                    r.status, r.end.reason if r.end else '', r.last_total_steps, r.final_steps,
                    _csv_num(r.final_score), len(r.steps),
                    'true' if r.status == FINISHED else 'false'])
    return buf.getvalue()
