"""`sweep run`: plan the sweep (what is finished, what resumes, what starts), refuse runs whose
stored configuration differs from the spec, then hand the rest to the local or slurm engine.

The plan comes from the bags alone, so running the same spec into the same DIR again is
idempotent: finished runs are skipped (their files are not opened for writing), unfinished ones
resume from their checkpoints, missing ones start.
"""

import ctypes
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

from . import bagstate
from . import manifest as _manifest
from .runner import _alive as _pid_alive, is_running, run_dir, run_one_command
from .slurm import submit
from .spec import Spec, SpecError, config_differences

def plan(spec, out_dir, log=print):
    """(runs, states, refused): every run of the spec with its current state."""
    runs = spec.runs(out_dir)
    states, refused = {}, []
    for run in runs:
        st = bagstate.read_state(run['bag'])
        if st.state == bagstate.UNREADABLE:
            refused.append((run, [st.reason + '; move the file away to rerun it']))
        elif st.state not in (bagstate.MISSING, bagstate.EMPTY):
            diffs = config_differences(run, st)
            if diffs:
                refused.append((run, diffs))
        states[run['id']] = st
    return runs, states, refused


NOT_SELECTED = 'not selected (--only)'   # a run's plan when --only leaves it for later


def select(runs, only):
    """(selected runs, error text or None): the runs that --only names (see sweep_parser)."""
    if not only:
        return runs, None
    wanted = [w.strip().strip('/') for w in only.split(',') if w.strip()]

    def names(r):
        return {r['env'], r['algo'], r['arm'], '%s/%s' % (r['env'], r['arm']), r['id']}

    unknown = [w for w in wanted if not any(w in names(r) for r in runs)]
    if not wanted or unknown:
        return [], ('--only %s: %s names no run of the spec; name a task (%s), an algorithm '
                    '(%s), an arm (%s), ENV/ARM or ENV/ARM/sSEED'
                    % (only, ', '.join(unknown) or 'it', ', '.join(sorted({r['env'] for r in runs})),
                       ', '.join(sorted({r['algo'] for r in runs})),
                       ', '.join(sorted({r['arm'] for r in runs}))))
    return [r for r in runs if names(r) & set(wanted)], None


def copy_finished(runs, source, log=print, dry_run=False):
    """Copy into their places the finished runs of the folder `source` (same ENV/ARM/sSEED.bag
    layout) that are missing here and were made with the configuration the spec asks for;
    the trainer's log beside a bag (sSEED.log, as collect_runs.py keeps it) comes along.
    Returns the number copied (with dry_run: the number it would copy; nothing is written)."""
    copied = 0
    for run in runs:
        if os.path.exists(run['bag']):
            continue
        src = os.path.join(source, run['id'] + '.bag')
        if not os.path.exists(src):
            continue
        st = bagstate.read_state(src)
        if not st.done:
            log('--finished-from: %s: not copied, it is %s' % (src, st.describe()))
            continue
        diffs = config_differences(run, st)
        if diffs:
            log('--finished-from: %s: not copied, made with another configuration (%s)'
                % (src, '; '.join(diffs)))
            continue
        copied += 1
        if dry_run:
            continue
        os.makedirs(os.path.dirname(run['bag']), exist_ok=True)
        tmp = run['bag'] + '.copying'
        shutil.copyfile(src, tmp)
        os.replace(tmp, run['bag'])    # never a half-copied bag under the run's name
        if os.path.exists(src[:-4] + '.log'):
            shutil.copyfile(src[:-4] + '.log', run['bag'][:-4] + '.log')
    return copied


def spec_conflict(spec, out_dir, spec_arg):
    """An error text when out_dir is the sweep folder of another spec, else None.

    A sweep folder holds the runs of one spec, identified by its name (`name:`, or the file
    name), which DIR/manifest.json records. The same spec again resumes it, also after an edit
    that adds tasks, arms or seeds (each run's stored configuration is checked against its bag);
    another spec would mix its runs with the folder's (and, while the first sweep runs, its
    manifest would be replaced under it).
    """
    path = os.path.join(out_dir, _manifest.MANIFEST)
    try:
        with open(path) as f:
            doc = json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as e:
        return ('cannot read %s (%s): it says which spec the folder %s belongs to; restore it, '
                'or use another --out' % (path, e, out_dir))
    name = doc.get('name') if isinstance(doc, dict) else None
    if name is None or str(name) == spec.name:
        return None
    first = ' (%s)' % doc['spec'] if doc.get('spec') else ''
    return ('%s is the sweep folder of the spec %r%s, recorded in %s; %s is another spec, %r. '
            'A sweep folder holds the runs of one spec: run %r into another folder (--out), or '
            'delete %s to start over with it (its runs go with it). If %s is %r edited (tasks, '
            'arms or seeds added), give it `name: %s` to continue the folder.'
            % (out_dir, str(name), first, path, spec_arg, spec.name, spec.name, out_dir,
               spec_arg, str(name), str(name)))


def run_main(args):
    try:
        spec = Spec.load(args.spec)
    except SpecError as e:
        sys.stderr.write('error: %s\n' % e)
        return bagstate.EXIT_USAGE
    out_dir = os.path.abspath(args.out)
    if args.workers is not None and args.workers < 1:
        sys.stderr.write('error: --workers must be at least 1\n')
        return bagstate.EXIT_USAGE
    # a folder to write in (--check writes nothing: it only needs to be one, or none yet)
    problem = _manifest.folder_problem(
        out_dir, '--out', 'give --out a folder you can write in (a new one, or this spec\'s '
        'sweep folder)', create=not args.check)
    if problem:
        sys.stderr.write('error: %s\n' % problem)
        return bagstate.EXIT_USAGE
    conflict = spec_conflict(spec, out_dir, args.spec)
    if conflict:
        sys.stderr.write('error: %s Nothing was started.\n' % conflict)
        return bagstate.EXIT_REFUSED
    for source in args.finished_from:
        if not os.path.isdir(source):
            sys.stderr.write('error: --finished-from %s: no such folder\n' % source)
            return bagstate.EXIT_USAGE
    selected, problem = select(spec.runs(out_dir), args.only)
    if problem:
        sys.stderr.write('error: %s\n' % problem)
        return bagstate.EXIT_USAGE
    for source in args.finished_from:
        n = copy_finished(spec.runs(out_dir), os.path.abspath(source), dry_run=args.check)
        print('sweep: %d finished run(s) %s from %s'
              % (n, 'would be copied (--check)' if args.check else 'copied', source))
    runs, states, refused = plan(spec, out_dir)
    if refused:
        sys.stderr.write('error: %d run(s) in %s were made with another configuration than %s '
                         'asks for; nothing was started:\n' % (len(refused), out_dir, args.spec))
        for run, diffs in refused:
            sys.stderr.write('  %s:\n    %s\n' % (run['id'], '\n    '.join(diffs)))
        sys.stderr.write('Use another --out, restore the spec, or move those runs away (bag, '
                         '.ckpt, .run); runs are never mixed.\n')
        return bagstate.EXIT_REFUSED
    counts = {}
    selected_ids = {r['id'] for r in selected}
    for run in runs:
        st = states[run['id']]
        key = 'finished' if st.done else 'running elsewhere' if is_running(run['bag']) else \
            'to resume' if os.path.exists(run['bag'][:-4] + '.ckpt') and st.state not in (
                bagstate.MISSING, bagstate.EMPTY) else 'to start'
        if key in ('to resume', 'to start') and run['id'] not in selected_ids:
            key = NOT_SELECTED
        counts[key] = counts.get(key, 0) + 1
        run['plan'] = key
    print('sweep %s: %d runs (%d tasks x %d arms x %d seeds) in %s: %s'
          % (spec.name, len(runs), len(spec.tasks), len(spec.arms), len(spec.seeds), out_dir,
             ', '.join('%d %s' % (n, k) for k, n in sorted(counts.items()))))
    if args.check:
        for run in runs:
            print('  %-50s %s' % (run['id'], run['plan']))
        return 0
    # the spec and the full manifest, for `sweep status` and for people
    shutil.copyfile(spec.path, os.path.join(out_dir, 'spec.yaml'))
    _manifest.write(os.path.join(out_dir, _manifest.MANIFEST), out_dir,
                    {'spec': spec.path, 'name': spec.name, 'created': time.time()},
                    [{k: v for k, v in r.items() if k != 'plan'} for r in runs])
    todo = [r for r in runs if r['plan'] in ('to resume', 'to start')]
    if args.engine == 'slurm':
        return submit(spec, out_dir, todo, sbatch=args.sbatch)
    return LocalEngine(spec, out_dir, runs, todo, args.workers).run()


def _die_with_parent():
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:
        pass


class LocalEngine:
    """K runs at a time on this machine, each run_one in a process group of its own."""

    POLL = 0.5          # seconds between checks of the children
    PROGRESS = 5.0      # seconds between progress reads of the running bags

    def __init__(self, spec, out_dir, runs, todo, workers):
        self.spec, self.out_dir, self.runs, self.todo = spec, out_dir, runs, list(todo)
        cores = os.cpu_count() or 1
        self.workers = workers or max(1, cores // spec.threads)
        # the runs' entries in a manifest of this engine's own: DIR/manifest.json is rewritten
        # by every `sweep run` into DIR, and a run must never start another sweep's entry
        self.manifest = os.path.join(out_dir, 'local', 'manifest-%s-%d.json'
                                     % (time.strftime('%Y%m%d-%H%M%S'), os.getpid()))
        self.active = {}     # run id -> (Popen, run, log file)
        self.results = {}    # run id -> exit status
        self.stopping = 0
        # the progress line counts the runs this sweep run may do (not those --only left out)
        counted = [r for r in runs if r.get('plan') != NOT_SELECTED]
        self.steps = {r['id']: 0 for r in counted}
        self.budget_total = sum(r['budget'] for r in counted)
        self.tty = sys.stdout.isatty()

    def _on_signal(self, signum, _frame):
        self.stopping += 1
        if self.stopping == 1:
            sys.stdout.write('\nsweep: %s: stopping every run cleanly (checkpoints kept); '
                             'run the same command again to continue. Again to kill them.\n'
                             % signal.Signals(signum).name)
        else:
            sys.stdout.write('\nsweep: killing every run now (the last checkpoints stay)\n')
        for proc, _, _ in list(self.active.values()):
            self._stop(proc)
        sys.stdout.flush()

    def _start(self, run):
        log = open(os.path.join(run_dir(run['bag']), 'runner.log'), 'a')
        proc = subprocess.Popen(run_one_command(self.manifest, run['index']),
                                stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True, preexec_fn=_die_with_parent)
        self.active[run['id']] = (proc, run, log)
        if self.stopping:
            # a stop that came while the process was being created found it not yet in
            # self.active (a repeat within 3 s is one request to run_one)
            self._stop(proc)

    def _stop(self, proc):
        try:
            if self.stopping == 1:
                proc.send_signal(signal.SIGTERM)
            else:
                os.killpg(proc.pid, signal.SIGKILL)
        except OSError:
            pass

    def _read_progress(self):
        for rid, (_, run, _) in self.active.items():
            st = bagstate.read_state(run['bag'])
            self.steps[rid] = min(st.total_steps, run['budget'])

    def _line(self):
        n_done = sum(1 for c in self.results.values() if c == 0) + self.already
        n_failed = sum(1 for c in self.results.values() if c not in (0, 3, bagstate.EXIT_BUSY))
        n_int = sum(1 for c in self.results.values() if c == 3)
        pending = len(self.todo)
        steps = sum(self.steps.values())
        if steps < self.steps0:
            # a resumed run rebuilt its bag back to its checkpoint: the steps it had logged past
            # that are done again, so the rate counts from here (not negative)
            self.t0, self.steps0 = time.time(), steps
        rate = (steps - self.steps0) / max(1e-9, time.time() - self.t0)
        left = self.budget_total - steps
        eta = left / rate if rate > 0 else None
        text = ('runs: %d done, %d running, %d failed, %d pending%s | steps %d/%d (%.1f%%) | '
                '%.0f steps/s | ETA %s' % (n_done, len(self.active), n_failed, pending,
                                           ', %d interrupted' % n_int if n_int else '', steps,
                                           self.budget_total,
                                           100.0 * steps / max(1, self.budget_total), rate,
                                           bagstate.format_duration(eta, unknown='?')))
        return text

    def run(self):
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            self._remove_stale_manifests()
            if self.todo:
                os.makedirs(os.path.dirname(self.manifest), exist_ok=True)
                _manifest.write(self.manifest, self.out_dir,
                                {'spec': self.spec.path, 'name': self.spec.name,
                                 'created': time.time(), 'engine': 'local', 'pid': os.getpid()},
                                [{k: v for k, v in r.items() if k != 'plan'} for r in self.runs])
            return self._run()
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            if not self.active:
                try:
                    os.remove(self.manifest)
                    os.rmdir(os.path.dirname(self.manifest))
                except OSError:
                    pass   # absent, or the folder holds another engine's manifest

    def _remove_stale_manifests(self):
        """The manifests that killed engines (SIGKILL) left in DIR/local/."""
        folder = os.path.dirname(self.manifest)
        try:
            names = os.listdir(folder)
        except OSError:
            return
        for name in names:
            m = re.match(r'^manifest-[0-9-]+-(\d+)\.json$', name)
            if m and not _pid_alive(int(m.group(1))):
                try:
                    os.remove(os.path.join(folder, name))
                except OSError:
                    pass

    def _run(self):
        todo_ids = {r['id'] for r in self.todo}
        for r in self.runs:
            if r['id'] not in todo_ids and r['id'] in self.steps:
                st = bagstate.read_state(r['bag'])
                self.steps[r['id']] = min(st.total_steps, r['budget'])
        self.already = sum(1 for r in self.runs if r['plan'] == 'finished')
        print('sweep: %d run(s) to do, %d at a time (local engine); Ctrl-C stops them cleanly'
              % (len(self.todo), self.workers))
        for r in self.todo:
            os.makedirs(run_dir(r['bag']), exist_ok=True)
            self.steps[r['id']] = min(bagstate.read_state(r['bag']).total_steps, r['budget'])
        self.t0, self.steps0 = time.time(), sum(self.steps.values())
        last_progress, last_print = 0.0, 0.0
        while self.todo or self.active:
            while self.todo and len(self.active) < self.workers and not self.stopping:
                self._start(self.todo.pop(0))
            for rid, (proc, run, log) in list(self.active.items()):
                code = proc.poll()
                if code is None:
                    continue
                log.close()
                del self.active[rid]
                st = bagstate.read_state(run['bag'])
                self.steps[rid] = min(st.total_steps, run['budget'])
                if code < 0 and self.stopping:
                    # killed by the stop this engine sent (its default action, or the second
                    # Ctrl-C's SIGKILL): a stopped run, resumable, not a failure
                    code = bagstate.EXIT_INTERRUPTED
                elif code < 0:  # the runner itself was killed by someone else
                    code = bagstate.EXIT_INCOMPLETE
                self.results[rid] = code
                msg = '%s: %s' % (rid, st.describe())
                if code == bagstate.EXIT_INTERRUPTED and st.state in (bagstate.MISSING,
                                                                      bagstate.EMPTY):
                    msg = '%s: interrupted before the trainer wrote its bag (it starts again ' \
                          'with the next `sweep run`)' % rid
                if code not in (0, 3, bagstate.EXIT_BUSY):
                    msg += ' [run_one exit %d; log %s]' % (
                        code, os.path.join(run_dir(run['bag']), 'run.log'))
                self._print(msg)
            if self.stopping and not self.active:
                break
            now = time.time()
            if now - last_progress >= self.PROGRESS:
                self._read_progress()
                last_progress = now
            if self.tty or now - last_print >= 30:
                if self.tty:
                    sys.stdout.write('\r\x1b[K' + self._line())
                else:
                    sys.stdout.write(self._line() + '\n')
                sys.stdout.flush()
                last_print = now
            time.sleep(self.POLL)
        self._print(self._line())
        busy = [r['id'] for r in self.runs if r['plan'] == 'running elsewhere'] + \
            [rid for rid, c in self.results.items() if c == bagstate.EXIT_BUSY]
        failed = [rid for rid, c in self.results.items() if c not in (0, 3, bagstate.EXIT_BUSY)]
        interrupted = [rid for rid, c in self.results.items() if c == 3] + \
            [r['id'] for r in self.todo]
        if failed:
            self._print('sweep: %d run(s) failed: %s (a new `sweep run` resumes them)'
                        % (len(failed), ', '.join(sorted(failed))))
            return bagstate.EXIT_FAILED
        if interrupted or self.stopping:
            self._print('sweep: stopped; %d run(s) not finished; run the same command again to '
                        'continue' % len(interrupted))
            return bagstate.EXIT_INTERRUPTED
        if busy:
            self._print('sweep: %d run(s) are being run by another process (%s); `sweep status` '
                        'shows them' % (len(busy), ', '.join(sorted(busy))))
            return bagstate.EXIT_BUSY
        left = sum(1 for r in self.runs if r['plan'] == NOT_SELECTED)
        if left:
            self._print('sweep: every selected run is finished; %d run(s) of the spec were not '
                        'selected (--only)' % left)
        else:
            self._print('sweep: all %d runs finished' % len(self.runs))
        return 0

    def _print(self, msg):
        if self.tty:
            sys.stdout.write('\r\x1b[K')
        sys.stdout.write(msg + '\n')
        sys.stdout.flush()
