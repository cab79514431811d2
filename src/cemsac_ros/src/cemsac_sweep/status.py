"""`sweep status DIR`: every run's state from its bag, whether a runner holds it now, and, for
Slurm sweeps, what squeue says (where it answers).

States: finished, running (a runner holds the run's lock, or squeue says RUNNING), queued
(squeue says PENDING), interrupted (resumable), failed (run_end "error: ..."), killed (no
run_end and nobody runs it: resumable), pending (no bag yet), unreadable.
"""

import json
import math
import os
import subprocess
import sys

from . import bagstate
from . import manifest as _manifest
from .runner import is_running


def squeue_states(out_dir):
    """{run id: squeue state} for the array tasks of this sweep's submissions; {} if squeue
    does not answer (no Slurm here, or the jobs are gone)."""
    jobs_path = os.path.join(out_dir, 'slurm', 'jobs.jsonl')
    if not os.path.exists(jobs_path):
        return {}, None
    submissions = []
    with open(jobs_path) as f:
        for line in f:
            try:
                submissions.append(json.loads(line))
            except ValueError:
                continue
    if not submissions:
        return {}, None
    ids = ','.join(str(s['job_id']) for s in submissions)
    try:
        out = subprocess.run(['squeue', '-h', '-r', '-j', ids, '-o', '%A|%F|%K|%T'],
                             capture_output=True, text=True, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as e:
        return {}, 'squeue did not answer (%s)' % e
    if out.returncode != 0:
        # squeue fails when every listed job has left the queue
        if 'Invalid job id' in out.stderr:
            return {}, None
        return {}, 'squeue failed: %s' % out.stderr.strip()
    by_job = {str(s['job_id']): s for s in submissions}
    states = {}
    manifests = {}
    for line in out.stdout.splitlines():
        parts = line.strip().split('|')
        if len(parts) != 4:
            continue
        _, array_job, task, state = parts
        sub = by_job.get(array_job)
        if sub is None or not task.isdigit():
            continue
        # relative to the sweep folder (absolute in jobs.jsonl files written before)
        path = _manifest.resolve_in(out_dir, sub['manifest'])
        if path not in manifests:
            try:
                with open(path) as f:
                    manifests[path] = json.load(f)['runs']
            except (OSError, ValueError, KeyError):
                manifests[path] = []
        runs = manifests[path]
        if int(task) < len(runs):
            states[runs[int(task)]['id']] = state
    return states, None


def collect(out_dir, use_squeue=True):
    path = os.path.join(out_dir, _manifest.MANIFEST)
    try:
        # the bags as they are in out_dir now, wherever the folder was when it was written
        manifest = _manifest.load(path)
    except FileNotFoundError:
        raise SystemExit('error: %s: no manifest.json: not a sweep folder (start one with '
                         '`sweep run SPEC --out %s`)' % (out_dir, out_dir))
    except OSError as e:
        raise SystemExit('error: cannot read %s: %s' % (path, e.strerror or e))
    except ValueError as e:
        raise SystemExit('error: %s is damaged (%s)' % (path, e))
    queue, note = squeue_states(out_dir) if use_squeue else ({}, None)
    rows = []
    for run in manifest['runs']:
        st = bagstate.read_state(run['bag'])
        running = is_running(run['bag'])
        sq = queue.get(run['id'])
        if st.state == bagstate.FINISHED:
            state = 'finished'
        elif running or sq in ('RUNNING', 'COMPLETING', 'CONFIGURING'):
            state = 'running'
        elif sq in ('PENDING', 'REQUEUED', 'REQUEUE_HOLD', 'SUSPENDED'):
            state = 'queued'
        elif st.state in (bagstate.MISSING, bagstate.EMPTY):
            state = 'pending'
        else:
            state = st.state
        budget = st.budget or run['budget']
        eta = None
        if state == 'running' and st.steps_per_second and st.steps_per_second > 0:
            eta = max(0, budget - st.total_steps) / st.steps_per_second
        rows.append({'run': run['id'], 'state': state, 'bag_state': st.state,
                     'reason': st.reason, 'squeue': sq, 'steps': st.total_steps,
                     'budget': budget,
                     'last_return': st.last_return if math.isfinite(st.last_return) else None,
                     'steps_per_second': st.steps_per_second
                     if math.isfinite(st.steps_per_second) else None,
                     'eta_seconds': eta, 'bag': run['bag']})
    return manifest, rows, note


def totals(rows):
    counts = {}
    for r in rows:
        counts[r['state']] = counts.get(r['state'], 0) + 1
    steps = sum(min(r['steps'], r['budget']) for r in rows)
    budget = sum(r['budget'] for r in rows)
    rate = sum(r['steps_per_second'] or 0 for r in rows if r['state'] == 'running')
    eta = (budget - steps) / rate if rate > 0 else None
    return {'runs': len(rows), 'states': counts, 'steps': steps, 'budget': budget,
            'running_steps_per_second': rate, 'eta_seconds': eta,
            'all_finished': counts.get('finished', 0) == len(rows)}


def status_main(args):
    out_dir = os.path.abspath(args.dir)
    manifest, rows, note = collect(out_dir, use_squeue=not args.no_squeue)
    total = totals(rows)
    if args.json:
        json.dump({'dir': out_dir, 'name': manifest.get('name'), 'runs': rows, 'total': total,
                   'squeue_note': note}, sys.stdout, indent=1, sort_keys=True)
        sys.stdout.write('\n')
    else:
        width = max([len(r['run']) for r in rows] + [3])
        print('%-*s  %-11s  %21s  %11s  %7s' % (width, 'run', 'state', 'steps/budget',
                                                'last return', 'ETA'))
        for r in rows:
            ret = '%.1f' % r['last_return'] if r['last_return'] is not None else '-'
            state = r['state'] + ('*' if r['squeue'] and r['state'] not in ('running', 'queued')
                                  else '')
            print('%-*s  %-11s  %21s  %11s  %7s' % (width, r['run'], state,
                                                    '%d/%d' % (r['steps'], r['budget']), ret,
                                                    bagstate.format_duration(r['eta_seconds'])))
        parts = ', '.join('%d %s' % (n, s) for s, n in sorted(total['states'].items()))
        print('total: %d runs: %s; steps %d/%d (%.1f%%); ETA %s'
              % (total['runs'], parts, total['steps'], total['budget'],
                 100.0 * total['steps'] / max(1, total['budget']),
                 bagstate.format_duration(total['eta_seconds'])))
        failed = [r for r in rows if r['state'] == 'failed']
        for r in failed:
            print('failed: %s: %s' % (r['run'], r['reason']))
        if note:
            print('note: %s' % note)
    return 0 if total['all_finished'] else 1
