"""The command-line tools: sweep (run, status), run_one and run_outcome.

Exit statuses (run_outcome, run_one; docs/sweeps.md):
  0 finished (the budget was reached)      3 interrupted (SIGINT/SIGTERM; resumable)
  1 failed (error, or failed to start)     4 incomplete: no run_end (killed) or an empty bag
  2 bad usage                              5 no run: no bag, or not a readable run bag
  6 refused (the bag has another configuration)   7 busy (another process runs it now)
"""

import argparse
import json
import os
import sys

from . import bagstate
from .spec import DEFAULT_PROFILE, SpecError, load_yaml, single_run


def _err(msg):
    sys.stderr.write('error: %s\n' % msg)


# ---------------------------------------------------------------------------- run_outcome

def outcome_main(argv=None):
    p = argparse.ArgumentParser(
        prog='run_outcome',
        description='Print how a training run ended, from its bag\'s /cemsac/run_end, and exit '
                    '0 only if it finished its budget: 1 failed, 3 interrupted, 4 no run_end '
                    '(killed or still running), 5 no bag or unreadable. With several bags, '
                    'the exit status is that of the first one that did not finish.')
    p.add_argument('bags', nargs='+', metavar='BAG')
    p.add_argument('--json', action='store_true', help='one JSON object per bag')
    p.add_argument('-q', '--quiet', action='store_true', help='print nothing, exit status only')
    p.add_argument('--repair', action='store_true',
                   help='reindex an unindexed bag (killed during a commit, cut inside its '
                        'index) in place: a verified reindexed copy replaces it, the original '
                        'is kept as NAME.orig.bag; never a bag that a runner holds now')
    args = p.parse_args(argv)
    worst = 0
    for path in args.bags:
        st = bagstate.read_state(path)
        if args.repair and st.reindexed:
            st = _repair(path, st, args.quiet)
        if args.json:
            print(json.dumps(bagstate.state_dict(st), sort_keys=True))
        elif not args.quiet:
            print('%s: %s' % (path, st.describe()))
        if st.exit_code and worst == 0:
            worst = st.exit_code
    return worst


def _repair(path, st, quiet):
    """run_outcome --repair of one unindexed bag; returns its state afterwards."""
    from cemsac_analysis import reindex
    from .runner import is_running
    if is_running(path):
        _err('%s: not repaired: a runner holds this run now (its trainer writes the bag); '
             'stop the run first' % path)
        return st
    try:
        backup, count = reindex.repair_in_place(path)
    except (reindex.ReindexError, OSError) as e:
        _err('%s: not repaired: %s' % (path, e))
        return st
    if not quiet:
        sys.stderr.write('%s: reindexed in place (%d messages); the original is kept as %s\n'
                         % (path, count, backup))
    return bagstate.read_state(path)


# ---------------------------------------------------------------------------- run_one

def run_one_parser():
    p = argparse.ArgumentParser(
        prog='run_one',
        description='One isolated training run: its own ROS master on a free port, its own log '
                    'folder, the env server and the trainer through train.launch. It resumes '
                    'from the checkpoint beside --bag when the bag is unfinished, does nothing '
                    'when it is finished, refuses a bag made with another configuration, and '
                    'exits with the trainer\'s real outcome (0 finished, 1 failed, 3 '
                    'interrupted, 4 killed, 5 no bag, 6 refused, 7 busy). SIGTERM or Ctrl-C '
                    'stops the run cleanly (checkpoint kept).')
    p.add_argument('--manifest', help='a sweep manifest (JSON) ...')
    p.add_argument('--index', type=int, help='... and the index of the run in it')
    p.add_argument('--env', help='task id (InvertedPendulum-v2, Hopper-v3, ...)')
    p.add_argument('--algo', default='cem_sac', help='an algorithm of `cemsac_trainer --list-algorithms` (cem_sac, sac, cem, cem_td3)')
    p.add_argument('--profile', default=DEFAULT_PROFILE,
                   help='reference_code or paper (default %(default)s)')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--budget', type=int, help='interaction steps (default: the configuration\'s)')
    p.add_argument('--threads', type=int, default=1)
    p.add_argument('--num-envs', type=int, default=5, help='env server slots')
    p.add_argument('--env-timeout', type=float, default=60.0)
    p.add_argument('--contact-forces', default='benchmark')
    p.add_argument('--config', help='a YAML file of hyperparameter overrides')
    p.add_argument('--bag', help='the run\'s bag (its checkpoint .ckpt and folder .run beside it)')
    p.add_argument('--quiet', action='store_true',
                   help='do not echo roslaunch\'s output (it is always in BAG minus .bag + '
                        '.run/run.log)')
    return p


def load_manifest_entry(path, index):
    from . import manifest as _manifest
    try:
        # the entry's bag resolved against the sweep folder the manifest is in now
        manifest = _manifest.load(path)
    except (OSError, ValueError) as e:
        raise SpecError('cannot read the manifest %s: %s' % (path, e))
    runs = manifest.get('runs', [])
    if not 0 <= index < len(runs):
        raise SpecError('--index %d is not in the manifest %s (it has %d runs)'
                        % (index, path, len(runs)))
    return runs[index]


def run_one_main(argv=None):
    p = run_one_parser()
    args = p.parse_args(argv)
    from .runner import Runner
    try:
        if args.manifest is not None or args.index is not None:
            if args.manifest is None or args.index is None:
                p.error('--manifest and --index go together')
            run = load_manifest_entry(args.manifest, args.index)
        else:
            if not args.env or not args.bag:
                p.error('name the run: --env ENV --bag PATH [--algo ...], or --manifest M '
                        '--index I')
            overrides = {}
            if args.config:
                overrides = load_yaml(args.config, '--config') or {}
            if not args.bag.endswith('.bag'):
                raise SpecError('--bag %s: the run bag\'s name must end in .bag' % args.bag)
            run = single_run(args.env, args.algo, args.profile, args.seed, args.budget,
                             args.threads, args.num_envs, args.env_timeout, args.contact_forces,
                             overrides, args.bag)
    except SpecError as e:
        _err(str(e))
        return bagstate.EXIT_USAGE
    # the run's files go beside its bag: that folder must be one this process can write in
    from .manifest import folder_problem
    from .runner import run_dir
    bag = os.path.abspath(run['bag'])
    what = '--bag %s' % bag if args.manifest is None else 'the bag %s (entry %d of %s)' % (
        bag, args.index, args.manifest)
    problem = folder_problem(os.path.dirname(bag), what, 'name a bag in a folder you can '
                             'write in (the run\'s checkpoint and log folder go beside it)')
    if problem is None and os.path.isdir(bag):
        problem = '%s: a folder, not a bag file; name the run\'s .bag file' % what
    if problem is None and os.path.lexists(run_dir(bag)) and not os.path.isdir(run_dir(bag)):
        problem = ('%s: %s is a file, not the run\'s folder; move it away'
                   % (what, run_dir(bag)))
    if problem:
        _err(problem)
        return bagstate.EXIT_USAGE
    return Runner(run, echo=not args.quiet).execute()


# ---------------------------------------------------------------------------- sweep

def sweep_parser():
    p = argparse.ArgumentParser(
        prog='sweep',
        description='Run a sweep (tasks x arms x seeds) of isolated training runs, resumably, '
                    'on this machine or on Slurm; show its state. See docs/sweeps.md.')
    sub = p.add_subparsers(dest='command', required=True)
    r = sub.add_parser('run', help='start or continue the sweep of SPEC in DIR')
    r.add_argument('spec', metavar='SPEC.yaml')
    r.add_argument('--out', required=True, metavar='DIR',
                   help='the sweep folder (bags in DIR/ENV/ARM/sSEED.bag); on Slurm it must '
                        'be on storage every node sees')
    r.add_argument('--engine', choices=('local', 'slurm'), default='local')
    r.add_argument('--workers', type=int, metavar='K',
                   help='local: runs at a time (default: cores / threads per run)')
    r.add_argument('--check', action='store_true',
                   help='validate the spec and the existing runs, print the plan, start nothing')
    r.add_argument('--only', metavar='SEL[,SEL...]',
                   help='start or resume only the runs named: a task (Hopper-v3), an algorithm '
                        '(cem), an arm (cem_reference_code), ENV/ARM or ENV/ARM/sSEED; the '
                        'others wait for a later `sweep run`')
    r.add_argument('--finished-from', action='append', default=[], metavar='DIR',
                   help='first copy into DIR the finished runs of another folder with the same '
                        'layout (a results folder that scripts/collect_runs.py filled, another '
                        "machine's sweep folder) that the spec asks for, so that they are not "
                        'run again; a bag made with another configuration is not copied; '
                        'repeatable')
    r.add_argument('--sbatch', default='sbatch', help=argparse.SUPPRESS)
    s = sub.add_parser('status', help='the state of every run in DIR')
    s.add_argument('dir', metavar='DIR')
    s.add_argument('--json', action='store_true', help='machine-readable output')
    s.add_argument('--no-squeue', action='store_true', help='do not ask squeue')
    return p


def sweep_main(argv=None):
    args = sweep_parser().parse_args(argv)
    if args.command == 'status':
        from .status import status_main
        return status_main(args)
    from .engine import run_main
    return run_main(args)
