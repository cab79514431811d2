"""Figures: the learning curves of many runs (the paper's Fig. 2) and the live single-run plot.

Rendering uses matplotlib's Agg canvas directly (no pyplot, no display, no global state), so it
works headless and from a ROS node's threads. Files are written atomically: to a temporary
file in the target folder, then os.replace, so a reader never sees half a PNG.
"""

import math
import os
import tempfile
import textwrap

import numpy as np

import matplotlib
matplotlib.use('Agg')
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from . import naming  # noqa: E402
from .curves import group_curve  # noqa: E402

X_LABEL = 'interaction steps'
Y_LABEL = 'mean-policy return'

# per-panel size in inches of the default figure
PANEL_SIZE = (5.0, 3.75)


def panel_layout(num_panels, ncols=None):
    """(rows, cols): up to 3 panels in a row (the paper's 2 x 3 for six tasks), 2 x 2 for 4."""
    if ncols is None:
        ncols = num_panels if num_panels <= 3 else (2 if num_panels == 4 else 3)
    ncols = max(1, min(ncols, num_panels))
    return int(math.ceil(num_panels / float(ncols))), ncols


def default_figsize(num_panels, ncols=None):
    rows, cols = panel_layout(num_panels, ncols)
    return (PANEL_SIZE[0] * cols, PANEL_SIZE[1] * rows)


def save_figure(fig, path, dpi):
    """Write a figure atomically; the format follows the extension (.png by default)."""
    path = os.path.abspath(path)
    folder = os.path.dirname(path)
    if folder:
        os.makedirs(folder, exist_ok=True)
    ext = os.path.splitext(path)[1].lstrip('.').lower() or 'png'
    FigureCanvasAgg(fig)
    fd, tmp = tempfile.mkstemp(prefix='.' + os.path.basename(path) + '.', suffix='.tmp',
                               dir=folder)
    try:
        with os.fdopen(fd, 'wb') as f:
            fig.savefig(f, format=ext, dpi=dpi)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _sci_x(ax):
    ax.ticklabel_format(axis='x', style='sci', scilimits=(0, 0), useMathText=True)


def _masked(values, mask):
    out = np.array(values, dtype=np.float64)
    out[~mask] = np.nan
    return out


def curves_figure(runs, figsize=None, title=None, x_max=None, interp='step', common_only=False,
                  ncols=None):
    """The learning-curve figure of a set of runs.

    One panel per env_id (paper order), one line per (algo, profile) with its mean over the
    group's runs and a +-1 SD band; the legend gives n per line. Where fewer than n runs
    cover a step (see curves.py), the line is thin and faint and the band lighter.
    Returns (figure, description) where description lists the panels and their lines.
    """
    tasks = sorted({r.env_id for r in runs}, key=naming.task_sort_key)
    pairs = {(r.algo, r.group_key[2]) for r in runs}
    shown = naming.profiles_to_show(pairs)
    variants_of = {}
    for algo, variant in pairs:
        variants_of.setdefault(algo, []).append(variant)
    rows, cols = panel_layout(len(tasks), ncols)
    if figsize is None:
        figsize = default_figsize(len(tasks), ncols)
    fig = Figure(figsize=figsize, layout='constrained')
    axes = fig.subplots(rows, cols, squeeze=False)
    description = []
    for k, env_id in enumerate(tasks):
        ax = axes[k // cols][k % cols]
        groups = {}
        for r in runs:
            if r.env_id == env_id:
                groups.setdefault((r.algo, r.group_key[2]), []).append(r)
        lines = []
        for algo, profile in sorted(groups, key=lambda c: naming.group_sort_key(*c)):
            members = groups[(algo, profile)]
            curve = group_curve(members, interp=interp, x_max=x_max, common_only=common_only)
            colour, style = naming.variant_style(algo, profile, variants_of[algo])
            label = naming.group_label(algo, profile, (algo, profile) in shown)
            unfinished = sum(1 for r in members if not r.finished)
            legend = '%s (n=%d%s)' % (label, curve.n,
                                      ', %d unfinished' % unfinished if unfinished else '')
            drawstyle = 'steps-post' if interp == 'step' else 'default'
            step = 'post' if interp == 'step' else None
            full = curve.full
            part = (curve.count > 0) & ~full
            x = curve.steps.astype(np.float64)
            if len(x) == 0:
                lines.append({'label': label, 'n': curve.n, 'points': 0})
                continue
            # where every run has a value: the main line and band
            ax.plot(x, _masked(curve.mean, full), color=colour, linestyle=style, linewidth=1.8,
                    drawstyle=drawstyle, label=legend)
            band = full & (curve.count >= 2)
            ax.fill_between(x, _masked(curve.mean - curve.std, band),
                            _masked(curve.mean + curve.std, band), color=colour, alpha=0.2,
                            linewidth=0, step=step)
            # where fewer runs remain: thin, faint line, lighter band
            if np.any(part):
                # join the faint part to the main line so that no gap opens between them
                part_line = part.copy()
                edges = np.flatnonzero(np.diff(part.astype(int)) != 0)
                part_line[edges] = True
                part_line[np.minimum(edges + 1, len(x) - 1)] = True
                part_line &= curve.count > 0
                ax.plot(x, _masked(curve.mean, part_line), color=colour, linestyle=style,
                        linewidth=0.9, alpha=0.5, drawstyle=drawstyle)
                pband = part & (curve.count >= 2)
                ax.fill_between(x, _masked(curve.mean - curve.std, pband),
                                _masked(curve.mean + curve.std, pband), color=colour,
                                alpha=0.08, linewidth=0, step=step)
            lines.append({'label': label, 'n': curve.n, 'points': int(len(x)),
                          'common_max': int(x[full][-1]) if np.any(full) else None,
                          'max': int(x[curve.count > 0][-1])})
        ax.set_title(env_id)
        ax.set_xlabel(X_LABEL)
        ax.set_ylabel(Y_LABEL)
        ax.grid(True, alpha=0.3)
        _sci_x(ax)
        if x_max is not None:
            ax.set_xlim(left=0, right=x_max)
        else:
            ax.set_xlim(left=0)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc='best', fontsize='small')
        description.append({'env_id': env_id, 'lines': lines})
    for k in range(len(tasks), rows * cols):
        fig.delaxes(axes[k // cols][k % cols])
    if title:
        # wrap a long title to the figure's width (explicit line breaks, which the constrained
        # layout makes room for; matplotlib's own wrap=True would overlap the panels)
        chars = max(20, int(figsize[0] * 72.0 / (0.6 * 14.4)))
        fig.suptitle(textwrap.fill(title, width=chars))
    return fig, description


def plot_curves(runs, output, dpi=100, **kwargs):
    """Render curves_figure(runs, **kwargs) to output; returns its description."""
    fig, description = curves_figure(runs, **kwargs)
    save_figure(fig, output, dpi)
    return description


def _duration(seconds):
    if seconds >= 3600:
        return '%.1f h' % (seconds / 3600.0)
    if seconds >= 60:
        return '%.0f min' % (seconds / 60.0)
    return '%.0f s' % seconds


# colours of the fitness scatter in the live plot, by Fitness.origin
ORIGIN_COLOURS = {'cem': '#7f7f7f', 'rl': '#17becf', 'elite': '#000000', 'mean': '#9467bd'}


def live_figure(config=None, curve=(), fitness=(), end=None, status=None, figsize=(8.0, 5.0)):
    """The figure of one run as it trains or replays.

    config: dict with env_id, algo, profile, seed, budget, run_id (or None: not yet known).
    curve: (total_steps, return_mean, return_std) tuples; fitness: (total_steps, fitness,
    origin) tuples; end: dict with finished, reason, total_steps (or None); status: dict with
    phase, total_steps, steps_per_second, eta_seconds, episodes (or None).
    """
    fig = Figure(figsize=figsize, layout='constrained')
    ax = fig.add_subplot(1, 1, 1)
    algo = (config or {}).get('algo', '')
    colour = naming.algo_colour(algo) if algo else '#d62728'
    if fitness:
        f = np.array([(s, v) for s, v, _ in fitness], dtype=np.float64)
        origins = [o for _, _, o in fitness]
        for origin in sorted(set(origins)):
            sel = np.array([o == origin for o in origins])
            ax.scatter(f[sel, 0], f[sel, 1], s=6, alpha=0.4, linewidths=0,
                       color=ORIGIN_COLOURS.get(origin, '#bcbd22'),
                       label='fitness: %s (%d)' % (origin or '?', int(sel.sum())))
    if curve:
        # one point per step, the latest (a looped replay sends every point again)
        c = np.array(sorted({p[0]: p for p in curve}.values()), dtype=np.float64)
        ax.fill_between(c[:, 0], c[:, 1] - c[:, 2], c[:, 1] + c[:, 2], color=colour, alpha=0.2,
                        linewidth=0)
        ax.plot(c[:, 0], c[:, 1], color=colour, linewidth=1.8, marker='o', markersize=3,
                label='learning curve (%d points)' % len(c))
    if config:
        title = '%s  %s' % (config.get('env_id', '?'), naming.algo_name(algo))
        if config.get('profile') not in naming.UNLABELLED_PROFILES:
            title += ' (%s)' % config.get('profile')
        title += '  seed %s' % config.get('seed', '?')
    else:
        title = 'waiting for /cemsac/config'
    ax.set_title(title)
    lines = []
    if curve:
        last = max(curve, key=lambda p: p[0])
        lines.append('last return %.1f at %d steps' % (last[1], last[0]))
    budget = (config or {}).get('budget')
    steps_now = max([p[0] for p in curve] + [p[0] for p in fitness] + [0])
    if end is not None:
        steps_now = max(steps_now, end.get('total_steps', 0))
    if status is not None:
        steps_now = max(steps_now, status.get('total_steps', 0))
    if budget:
        lines.append('%d/%d steps (%.0f%%)' % (steps_now, budget, 100.0 * steps_now / budget))
        ax.axvline(budget, color='#555555', linewidth=0.8, linestyle=':')
    if end is not None:
        lines.append('finished' if end.get('finished') else
                     'stopped: %s' % (end.get('reason') or 'interrupted'))
    elif status is not None:
        text = 'phase %s, %.0f steps/s' % (status.get('phase') or '?',
                                           status.get('steps_per_second', float('nan')))
        eta = status.get('eta_seconds', float('nan'))
        if eta == eta and eta > 0:   # not NaN
            text += ', ETA %s' % _duration(eta)
        lines.append(text)
    if lines:
        ax.text(0.01, 0.99, '\n'.join(lines), transform=ax.transAxes, va='top', ha='left',
                fontsize='small', bbox={'facecolor': 'white', 'alpha': 0.7, 'linewidth': 0})
    ax.set_xlabel(X_LABEL)
    ax.set_ylabel('return')
    ax.grid(True, alpha=0.3)
    ax.set_xlim(left=0)
    _sci_x(ax)
    if curve or fitness:
        ax.legend(loc='lower right', fontsize='small')
    return fig
