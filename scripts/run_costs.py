#!/usr/bin/python3
"""What each run cost, from the trainer's log: counted steps, gradient updates, updates per
counted step, and hours (issue 19's "wall time and updates per counted step of each run").

usage: scripts/run_costs.py [--generations] LOG_OR_SWEEP_FOLDER ...

--generations: also one line per generation of each run (counted steps at its end, steps,
updates, seconds, and milliseconds of the generation per update: how the cost moves in a run).

A LOG is a run's run.log (a sweep keeps it at ENV/ARM/sSEED.run/run.log; the results folders
keep a copy beside the bag as sSEED.log); a folder is searched for both. The trainer logs one
line per generation (trainer.cpp, finishStats):
  "ALGO ENV gen N: steps T/B (P%), +S steps U updates in X s, ..."
A resumed run repeats the generations after its last checkpoint; the line logged last for each
generation counts (the one whose results the run kept). Hours are the sum of the generations'
seconds: the time training took, without the start-up and the resumes' restarts.
"""
import os
import re
import sys

GEN = re.compile(r'(\S+) (\S+) gen (\d+): steps (\d+)/(\d+) \([^)]*\), \+(\d+) steps (\d+) updates in '
                 r'([0-9.]+) s')
SESSION = re.compile(r'^==== .* run_one session')


def logs_of(paths):
    for p in paths:
        if os.path.isdir(p):
            for root, dirs, files in os.walk(p):
                dirs.sort()
                for f in sorted(files):
                    if f == 'run.log' or (f.endswith('.log') and os.path.exists(
                            os.path.join(root, f[:-4] + '.bag'))):
                        yield os.path.join(root, f)
        elif os.path.exists(p):
            yield p
        else:
            sys.exit('run_costs: %s: no such file or folder' % p)


def cost(path):
    gens, sessions, algo, env, budget = {}, 0, None, None, None
    with open(path, errors='replace') as f:
        for line in f:
            if SESSION.search(line):
                sessions += 1
            m = GEN.search(line)
            if m:
                algo, env = m.group(1), m.group(2)
                budget = int(m.group(5))
                gens[int(m.group(3))] = (int(m.group(4)), int(m.group(6)), int(m.group(7)),
                                         float(m.group(8)))
    if not gens:
        return None
    steps = gens[max(gens)][0]
    updates = sum(g[2] for g in gens.values())
    seconds = sum(g[3] for g in gens.values())
    # the run's name: ENV/ARM/sSEED from .../ENV/ARM/sSEED.run/run.log or .../ENV/ARM/sSEED.log
    parts = os.path.normpath(os.path.abspath(path)).split(os.sep)
    last = parts[-2][:-4] if parts[-1] == 'run.log' and parts[-2].endswith('.run') else parts[-1][:-4]
    name = '/'.join(parts[-4:-2] + [last]) if parts[-1] == 'run.log' else '/'.join(parts[-3:-1] + [last])
    return dict(path=path, name=name, gens=gens, algo=algo, env=env, budget=budget, generations=max(gens), steps=steps,
                updates=updates, per_step=updates / steps if steps else float('nan'),
                hours=seconds / 3600.0, sessions=max(sessions, 1))


def main(argv):
    if not argv or argv[0] in ('-h', '--help'):
        print(__doc__.strip())
        return 0 if argv else 2
    per_gen = '--generations' in argv
    argv = [a for a in argv if a != '--generations']
    rows = [c for c in (cost(p) for p in logs_of(argv)) if c]
    if not rows:
        print('run_costs: no generation lines in %s' % ' '.join(argv), file=sys.stderr)
        return 1
    print('| run | algorithm | counted steps / budget | generations | updates | updates per counted '
          'step | hours | sessions |')
    print('|---|---|---|---|---|---|---|---|')
    for r in rows:
        print('| %s | %s | %s / %s | %d | %s | %.3f | %.2f | %d |'
              % (r['name'], r['algo'], '{:,}'.format(r['steps']), '{:,}'.format(r['budget']),
                 r['generations'], '{:,}'.format(r['updates']), r['per_step'], r['hours'],
                 r['sessions']))
    print('\ntotal: %.2f hours in %d run(s)' % (sum(r['hours'] for r in rows), len(rows)))
    if per_gen:
        for r in rows:
            print('\n%s: gen, steps at its end, +steps, updates, seconds, ms per update' % r['name'])
            for g in sorted(r['gens']):
                total, steps, updates, seconds = r['gens'][g]
                print('%4d %9d %7d %7d %8.1f %s' % (g, total, steps, updates, seconds,
                                                    '%.2f' % (1000 * seconds / updates) if updates else '-'))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
