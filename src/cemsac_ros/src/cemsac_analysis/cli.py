"""The command-line tools: plot_runs, summarize_runs, run_generations, make_test_bag.

Error behaviour, shared by the tools:
  - every unusable input file gives one line `error: <file>: <what is wrong and how to fix>`
    on stderr; by default the tool then stops with exit code 2 after checking every file, so
    that one run names all bad files. With --skip-bad the bad files are reported as
    `warning: skipping <file>: ...` and the others are analysed (exit 2 if none is usable).
  - problems that do not stop the analysis are `warning: ...` lines on stderr.
  - bad command-line usage exits 2 (argparse); an unexpected internal error prints one
    `error: internal error: ...` line and exits 1; --debug shows the traceback instead.
  - output goes to stdout (summarize_runs) or to the file named by -o (plot_runs).
"""

import argparse
import os
import sys

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2


class UsageError(Exception):
    """A bad option value found after argument parsing."""


def _err(msg):
    sys.stderr.write('error: %s\n' % msg)


def _warn(msg):
    sys.stderr.write('warning: %s\n' % msg)


def _add_input_args(parser):
    parser.add_argument('bags', nargs='+', metavar='BAG',
                        help='run bags written by cemsac_trainer, or folders searched for '
                             '*.bag (recursively; *.orig.bag backups are skipped)')
    parser.add_argument('--skip-bad', action='store_true',
                        help='skip unusable bags with a warning instead of stopping')
    parser.add_argument('--reindex', action='store_true',
                        help='read unindexed bags (killed or truncated recordings) through a '
                             'reindexed temporary copy; the files are not modified')
    parser.add_argument('--debug', action='store_true',
                        help='show Python tracebacks of internal errors')


def _load(args, with_fitness=False):
    """Load the bags; returns the runs or raises SystemExit(2) after printing the errors."""
    from .runs import load_runs
    runs, errors, notes = load_runs(args.bags, reindex=args.reindex, with_fitness=with_fitness)
    for note in notes:
        _warn(note)
    if errors and not args.skip_bad:
        for e in errors:
            _err(str(e))
        if runs:
            _err('%d of %d inputs unusable (fix or remove them, or pass --skip-bad to analyse '
                 'the other %d)' % (len(errors), len(errors) + len(runs), len(runs)))
        raise SystemExit(EXIT_BAD_INPUT)
    for e in errors:
        _warn('skipping %s' % e)
    if not runs:
        _err('no usable run bag among the %d inputs' % len(errors))
        raise SystemExit(EXIT_BAD_INPUT)
    return runs


def _run(main, argv, parser):
    args = parser.parse_args(argv)
    try:
        return main(args)
    except SystemExit:
        raise
    except UsageError as e:
        parser.print_usage(sys.stderr)
        _err(str(e))
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _err('interrupted')
        return 130
    except BrokenPipeError:  # `summarize_runs ... | head`
        try:
            sys.stdout = open(os.devnull, 'w')
        except OSError:
            pass
        return EXIT_OK
    except Exception as e:
        if getattr(args, 'debug', False):
            raise
        _err('internal error: %s: %s (rerun with --debug for the traceback, and report it)'
             % (type(e).__name__, e))
        return EXIT_INTERNAL


# ---------------------------------------------------------------------------- plot_runs

def plot_parser():
    p = argparse.ArgumentParser(
        prog='plot_runs',
        description='Plot learning curves from cemsac run bags: one panel per task, one line '
                    'per algorithm (and profile) with the mean +- SD over the seeds found in '
                    'the bags. Runs are grouped by the configuration stored in each bag '
                    '(env_id, algo, profile), not by file name.')
    _add_input_args(p)
    p.add_argument('-o', '--output', default='curves.png',
                   help='output image (PNG; .pdf/.svg also work); default %(default)s')
    p.add_argument('--dpi', type=float, default=100.0, help='resolution; default %(default)s')
    p.add_argument('--figsize', type=float, nargs=2, metavar=('W', 'H'),
                   help='figure size in inches (default: 5 x 3.75 per panel); the image is '
                        'W*dpi x H*dpi pixels')
    p.add_argument('--ncols', type=int, help='panels per row (default: 3, 2 for four tasks)')
    p.add_argument('--title', help='figure title')
    p.add_argument('--x-max', type=float, help='cut the curves at this many steps')
    p.add_argument('--interp', choices=('step', 'linear'), default='step',
                   help='how a run is put on the common grid: step = its last value so far '
                        '(default), linear = linear between its points')
    p.add_argument('--common-only', action='store_true',
                   help='draw each line only where all its runs have data (up to the '
                        'smallest last step among them); default: continue faintly where '
                        'fewer runs remain')
    p.add_argument('--finished-only', action='store_true',
                   help='leave out runs that did not finish their budget')
    p.add_argument('--env', action='append', metavar='ENV_ID',
                   help='plot only these tasks (repeatable)')
    return p


def plot_main(argv=None):
    return _run(_plot, argv, plot_parser())


def _plot(args):
    from .plotting import plot_curves
    if args.dpi <= 0:
        raise UsageError('--dpi must be positive')
    if args.figsize and (args.figsize[0] <= 0 or args.figsize[1] <= 0):
        raise UsageError('--figsize must be positive')
    if args.ncols is not None and args.ncols < 1:
        raise UsageError('--ncols must be at least 1')
    runs = _load(args)
    if args.env:
        runs = [r for r in runs if r.env_id in args.env]
        if not runs:
            _err('no run of %s among the bags' % ', '.join(args.env))
            return EXIT_BAD_INPUT
    unfinished = [r for r in runs if not r.finished]
    if args.finished_only:
        runs = [r for r in runs if r.finished]
        if not runs:
            _err('no run finished its budget (leave out --finished-only to plot them)')
            return EXIT_BAD_INPUT
    elif unfinished:
        _warn('%d run(s) did not finish their budget and are plotted as far as they got '
              '(--finished-only leaves them out): %s'
              % (len(unfinished), ', '.join('%s (%s)' % (r.path, r.progress_text())
                                             for r in unfinished)))
    description = plot_curves(runs, args.output, dpi=args.dpi,
                              figsize=tuple(args.figsize) if args.figsize else None,
                              title=args.title, x_max=args.x_max, interp=args.interp,
                              common_only=args.common_only, ncols=args.ncols)
    for panel in description:
        for line in panel['lines']:
            if line['points'] == 0:
                _warn('%s %s: no common steps to draw (--common-only / --x-max)'
                      % (panel['env_id'], line['label']))
    n_lines = sum(len(p['lines']) for p in description)
    sys.stdout.write('wrote %s: %d panel(s), %d line(s), %d run(s)\n'
                     % (args.output, len(description), n_lines, len(runs)))
    return EXIT_OK


# ---------------------------------------------------------------------------- summarize_runs

def summarize_parser():
    p = argparse.ArgumentParser(
        prog='summarize_runs',
        description="Print the final-score table of cemsac run bags in the layout of the "
                    "paper's Table III: per task and algorithm the mean and SD of the runs' "
                    "final scores (return_mean of the last learning-curve point), n, the "
                    "budget, and Welch's t-test p-values of each baseline against CEM-SAC. "
                    "Runs that did not finish their budget are listed apart, not averaged.")
    _add_input_args(p)
    p.add_argument('--format', choices=('markdown', 'csv', 'both'), default='both',
                   help='what to print: the Markdown table, the CSV table, or both (default; '
                        'the CSV then follows in a ```csv block)')
    p.add_argument('--csv', metavar='PATH', help='also write the CSV table to PATH')
    p.add_argument('--runs-csv', metavar='PATH',
                   help='also write one CSV row per run (final score, status) to PATH')
    p.add_argument('--alpha', type=float, default=0.05,
                   help='significance level of the marker; default %(default)s')
    p.add_argument('--published', action='append', default=[], metavar='ENV:ALGO=MEAN,SD,N[,SOURCE]',
                   help="a published final score to test the cell of that task and algorithm "
                        "against (Welch's t-test from the figures; a one-run cell: its "
                        "distance from the mean in published SDs), e.g. "
                        "Hopper-v3:sac=2614,991,10,Tianshou; repeatable")
    p.add_argument('--reach', metavar='F[,F...]',
                   help='also print, per task, the counted steps at which each column\'s mean '
                        'curve first reaches these fractions of the task\'s best final score, '
                        'e.g. 0.5,0.8')
    return p


def _parse_fractions(text):
    try:
        out = [float(x) for x in text.split(',')]
    except ValueError:
        out = []
    if not out or not all(0.0 < f <= 1.0 for f in out):
        raise UsageError('--reach %r: expected fractions in (0, 1] separated by commas, e.g. '
                         '0.5,0.8' % text)
    return out


def _parse_published(texts):
    out = []
    for text in texts:
        where, _, figures = text.partition('=')
        env_id, _, algo = where.partition(':')
        parts = figures.split(',')
        try:
            if not env_id or not algo or len(parts) not in (3, 4):
                raise ValueError
            mean, sd, n = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise UsageError('--published %r: expected ENV:ALGO=MEAN,SD,N[,SOURCE], e.g. '
                             'Hopper-v3:sac=2614,991,10,Tianshou' % text)
        out.append((env_id, algo, mean, sd, n, parts[3] if len(parts) == 4 else 'published'))
    return out


def summarize_main(argv=None):
    return _run(_summarize, argv, summarize_parser())


def _write_text(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, path)


def _summarize(args):
    from .stats import (format_csv, format_markdown, format_reach, format_runs_csv,
                        published_lines, reach_rows, summarize)
    if not 0.0 < args.alpha < 1.0:
        raise UsageError('--alpha must lie in (0, 1)')
    published = _parse_published(args.published)
    fractions = _parse_fractions(args.reach) if args.reach else None
    runs = _load(args)
    summary = summarize(runs, alpha=args.alpha)
    for note in summary.notes:
        _warn(note)
    if summary.unfinished:
        _warn('%d run(s) did not finish their budget; listed apart, not in the means'
              % len(summary.unfinished))
    csv_text = format_csv(summary)
    if args.format in ('markdown', 'both'):
        sys.stdout.write(format_markdown(summary))
    if args.format == 'both':
        sys.stdout.write('\n```csv\n' + csv_text + '```\n')
    elif args.format == 'csv':
        sys.stdout.write(csv_text)
    if published:
        lines = published_lines(summary, published)
        sys.stdout.write(('\n' if args.format != 'csv' else '') + '\n'.join(lines) + '\n')
    if fractions:
        sys.stdout.write('\n' + format_reach(reach_rows(summary, fractions), fractions))
    if args.csv:
        _write_text(args.csv, csv_text)
    if args.runs_csv:
        _write_text(args.runs_csv, format_runs_csv(runs))
    return EXIT_OK


# ---------------------------------------------------------------------------- run_generations

def generations_parser():
    p = argparse.ArgumentParser(
        prog='run_generations',
        description='Per-generation anatomy of run bags: fitness of the CEM samples, the '
                    'trained RL clones and the elite, the mean policy\'s return, the CEM '
                    'standard deviation, counted steps by what they were spent on, and the '
                    'gradient updates recomputed from the stored update schedule (CEM-SAC and '
                    'SAC). See docs/analysis.md.')
    p.add_argument('bags', nargs='+', metavar='BAG',
                   help='run bags, or folders searched for *.bag (recursively)')
    p.add_argument('--summary', action='store_true',
                   help='only the summary line of each run (no per-generation table)')
    p.add_argument('--json', action='store_true', help='print JSON instead of text')
    p.add_argument('--debug', action='store_true',
                   help='show Python tracebacks of internal errors')
    return p


def generations_main(argv=None):
    return _run(_generations, argv, generations_parser())


def _generations(args):
    import json
    from .generations import anatomy, anatomy_dict, format_anatomy
    from .runs import BagError, expand_paths
    paths, notes = expand_paths(args.bags)
    for note in notes:
        _warn(note)
    results, bad = [], 0
    for path in paths:
        try:
            results.append(anatomy(path))
        except BagError as e:
            _err(str(e))
            bad += 1
    if args.json:
        sys.stdout.write(json.dumps([anatomy_dict(a) for a in results], indent=1) + '\n')
    else:
        sys.stdout.write('\n\n'.join(format_anatomy(a, per_generation=not args.summary)
                                       for a in results) + '\n')
    if bad or not results:
        if not results and not bad:
            _err('no run bag found in %s' % ' '.join(args.bags))
        return EXIT_BAD_INPUT
    return EXIT_OK


# ---------------------------------------------------------------------------- make_test_bag

def make_test_bag_parser():
    p = argparse.ArgumentParser(
        prog='make_test_bag',
        description='Write a synthetic run bag with the real cemsac_msgs types (config, '
                    'fitness, learning curve, episodes, status, run_end), for tests and demos.')
    p.add_argument('output', help='bag to write')
    p.add_argument('--env', default='Hopper-v3', help='env_id; default %(default)s')
    p.add_argument('--algo', default='cem_sac', help='an algorithm of `cemsac_trainer --list-algorithms` (cem_sac, sac, cem, cem_td3)')
    p.add_argument('--profile', default='paper', help='default %(default)s')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--budget', type=int, default=50000)
    p.add_argument('--points', type=int, default=20, help='learning-curve points')
    p.add_argument('--final-return', type=float, default=3000.0,
                   help='the synthetic curve ends near this return')
    p.add_argument('--noise', type=float, default=0.05, help='relative noise of the curve')
    p.add_argument('--returns', type=float, nargs='+', metavar='R',
                   help='the learning curve\'s return_mean values (overrides --points, '
                        '--final-return, --noise)')
    p.add_argument('--end', choices=('finished', 'interrupted', 'killed'), default='finished',
                   help='how the run stops: budget reached, interrupted (run_end '
                        'finished=false) or killed (no run_end)')
    p.add_argument('--stop-fraction', type=float, default=0.5,
                   help='share of the budget an interrupted or killed run reaches')
    p.add_argument('--truncate', type=float, metavar='FRACTION',
                   help='cut the file to this share of its bytes (an unindexed bag)')
    p.add_argument('--run-id', help='run_id (default: unique)')
    p.add_argument('--steps-per-second', type=float, default=2000.0,
                   help='sets the bag\'s duration (what rosbag play -r 1 takes)')
    p.add_argument('--debug', action='store_true', help=argparse.SUPPRESS)
    return p


def make_test_bag_main(argv=None):
    return _run(_make_test_bag, argv, make_test_bag_parser())


def _make_test_bag(args):
    if args.points < 1:
        raise UsageError('--points must be at least 1')
    if args.budget < 1:
        raise UsageError('--budget must be at least 1')
    if args.truncate is not None and not 0.0 < args.truncate < 1.0:
        raise UsageError('--truncate must lie in (0, 1)')
    try:
        from .testing import write_run_bag
        import cemsac_msgs.msg  # noqa: F401
    except ImportError as e:
        _err('cannot import the cemsac_msgs Python messages (%s); build the workspace and '
             'source its devel/setup.bash' % e)
        return EXIT_BAD_INPUT
    info = write_run_bag(args.output, env_id=args.env, algo=args.algo, profile=args.profile,
                         seed=args.seed, budget=args.budget, returns=args.returns,
                         num_points=args.points, final_return=args.final_return,
                         noise=args.noise, end=args.end, stop_fraction=args.stop_fraction,
                         run_id=args.run_id, steps_per_second=args.steps_per_second,
                         truncate=args.truncate)
    sys.stdout.write('wrote %s: %s %s seed %d, %d learning-curve points, final return %.3f '
                     'at %d/%d steps, %s\n'
                     % (info['path'], info['env_id'], info['algo'], info['seed'],
                        len(info['steps']), info['final_score'], info['steps'][-1],
                        info['budget'], info['end']))
    return EXIT_OK
