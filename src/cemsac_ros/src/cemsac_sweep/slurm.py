"""The slurm engine: one job array over the pending runs.

At submission the pending runs are written to DIR/slurm/manifest-STAMP.json; array task i runs
entry i through the same run entry point as the local engine (run_one --manifest --index), as a
job step (srun), so both `scancel --signal=TERM JOB_TASK` and sbatch's `--signal=TERM@SECONDS`
(before the time limit) reach it. On SIGTERM the trainer stops at the next episode boundary,
closes its bag and keeps the last generation's checkpoint; run_one exits 3 (interrupted) and the
task requeues itself (`scontrol requeue`), so a run longer than the time limit, or a preempted
one, continues from its checkpoint when it starts again.

DIR, and the workspace, must be on storage that every node sees under the same path: the
runs' bags, checkpoints and locks live in DIR and the job's environment (PATH, PYTHONPATH,
ROS_PACKAGE_PATH) is the submitting shell's (sbatch --export=ALL).
"""

import json
import os
import shlex
import subprocess
import sys
import time

from . import bagstate
from . import manifest as _manifest
from .runner import RUN_ONE
from .status import squeue_states

ARRAY_SCRIPT = r'''#!/bin/bash
# One array task of a cemsac sweep (written by `sweep run --engine slurm`): runs entry
# $SLURM_ARRAY_TASK_ID of the manifest given as $1 through run_one, as a job step, and requeues
# itself when the run was interrupted by SIGTERM (time limit or scancel --signal=TERM).
manifest=$1
index=${SLURM_ARRAY_TASK_ID:?not started by sbatch --array}
task=${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}
echo "sweep task $task on $(hostname -s) at $(date '+%F %T'): entry $index of $manifest (restart ${SLURM_RESTART_COUNT:-0})"
step=
# a TERM to the batch shell (--signal=B:TERM@..., scancel --batch) goes to the run too
trap 'echo "sweep task $task: SIGTERM"; [ -n "$step" ] && kill -TERM "$step" 2>/dev/null' TERM
srun --ntasks=1 --nodes=1 --cpus-per-task="${SLURM_CPUS_PER_TASK:-1}" --kill-on-bad-exit=1 \
  @PYTHON@ -c '@RUN_ONE@' --manifest "$manifest" --index "$index" --quiet &
step=$!
rc=
while [ -z "$rc" ]; do
  wait "$step"; rc=$?
  # wait returns early (>128) when the trap ran; wait again for the step's real status
  if [ "$rc" -gt 128 ] && kill -0 "$step" 2>/dev/null; then rc=; fi
done
echo "sweep task $task: run_one exit $rc at $(date '+%F %T')"
if [ "$rc" -eq 3 ]; then
  state=$(squeue -h -j "$task" -o %T 2>/dev/null)
  if [ "$state" = RUNNING ] || [ -z "$state" ]; then
    echo "sweep task $task: interrupted: requeueing it (the run resumes from its checkpoint)"
    scontrol requeue "$task" && exit 0
    echo "sweep task $task: scontrol requeue failed"
  fi
fi
exit "$rc"
'''


def submit(spec, out_dir, todo, sbatch='sbatch'):
    slurm_dir = os.path.join(out_dir, 'slurm')
    os.makedirs(slurm_dir, exist_ok=True)
    queued, note = squeue_states(out_dir)
    if note:
        sys.stderr.write('warning: %s; runs already queued may be submitted twice (their second '
                         'copy would find the run busy and exit)\n' % note)
    todo = [r for r in todo if r['id'] not in queued]
    skipped = len(queued)
    if not todo:
        print('sweep: nothing to submit (%s)' % ('%d run(s) already queued or running in Slurm'
                                                  % skipped if skipped else
                                                  'every run is finished or running'))
        return 0
    stamp = time.strftime('%Y%m%d-%H%M%S')
    manifest = os.path.join(slurm_dir, 'manifest-%s.json' % stamp)
    entries = []
    for i, run in enumerate(todo):
        entry = {k: v for k, v in run.items() if k != 'plan'}
        entry['sweep_index'] = entry['index']
        entry['index'] = i
        entries.append(entry)
        os.makedirs(os.path.dirname(run['bag']), exist_ok=True)
    _manifest.write(manifest, out_dir, {'spec': spec.path, 'name': spec.name,
                                        'created': time.time()}, entries)
    script = os.path.join(slurm_dir, 'array_task.sh')
    text = ARRAY_SCRIPT.replace('@PYTHON@', sys.executable).replace('@RUN_ONE@', RUN_ONE)
    with open(script + '.tmp', 'w') as f:
        f.write(text)
    os.chmod(script + '.tmp', 0o755)
    os.replace(script + '.tmp', script)

    s = spec.slurm
    cmd = [sbatch, '--parsable', '--array=0-%d%%%d' % (len(entries) - 1, s['max_parallel']),
           '--job-name=%s' % s['job_name'], '--output=%s' % os.path.join(slurm_dir, '%A_%a.out'),
           '--open-mode=append', '--requeue', '--signal=TERM@%d' % s['signal_seconds'],
           '--cpus-per-task=%d' % s['cpus_per_task'], '--ntasks=1', '--nodes=1',
           '--export=ALL']
    for key, opt in (('partition', '--partition'), ('time', '--time'), ('mem', '--mem')):
        if s[key] is not None:
            cmd.append('%s=%s' % (opt, s[key]))
    cmd += s['extra_args']
    cmd += [script, manifest]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        sys.stderr.write('error: cannot run sbatch (%s): is this a Slurm login node?\n' % e)
        return bagstate.EXIT_FAILED
    if out.returncode != 0:
        sys.stderr.write('error: sbatch refused the job array: %s\n  command: %s\n'
                         % (out.stderr.strip() or out.stdout.strip(),
                            ' '.join(shlex.quote(c) for c in cmd)))
        return bagstate.EXIT_FAILED
    job_id = out.stdout.strip().split(';')[0]
    with open(os.path.join(slurm_dir, 'jobs.jsonl'), 'a') as f:
        f.write(json.dumps({'job_id': job_id, 'manifest': os.path.relpath(manifest, out_dir),
                            'submitted': time.time(),
                            'runs': len(entries), 'command': cmd}) + '\n')
    print('sweep: submitted job array %s: %d run(s), at most %d at a time; task logs in %s; '
          '`sweep status %s` follows it' % (job_id, len(entries), s['max_parallel'], slurm_dir,
                                            out_dir))
    print(job_id)
    return 0
