#!/usr/bin/python3
"""`run_generations --summary DIR` output (stdin) -> a markdown table, one row per run (task, arm, seed,
last and best learning-curve points, updates per counted step, wall time, and the GEMM backend
from the bag's config: gemm_backend_resolved, else gemm_backend, else OpenBLAS, which every bag
recorded before the backends existed ran on).
  rosrun cemsac_ros run_generations --summary docs/results/table3_reduced | scripts/runs_table.py
(run it as a program: its first line names Debian's python3, which has rosbag)"""
import re
import sys

import rosbag


def backend(path):
    with rosbag.Bag(path) as bag:
        for _, msg, _ in bag.read_messages(topics=['/cemsac/config']):
            values = dict(zip(msg.keys, msg.values))
            name = values.get('gemm_backend_resolved') or values.get('gemm_backend') or 'openblas'
            precision = values.get('precision', 'fp32')
            return {'openblas': 'OpenBLAS', 'onednn': 'oneDNN'}.get(name, name) + ' ' + precision
    return '?'


txt = sys.stdin.read()
rows = []
for block in txt.strip().split('\n\n'):
    lines = block.strip().splitlines()
    if len(lines) < 3:
        continue
    m = re.match(r'(\S+)\s+(\S+) (\S+) \((\S+)\) seed (\d+)', lines[0])
    path, env, algo, prof, seed = m.groups()
    arm = path.split('/')[-2]
    mu = re.search(r'\(([\d.]+) per counted step\)', lines[1])
    u = mu.group(1) if mu else '-'
    c = re.search(r'last ([-\d.]+) at (\d+), best ([-\d.]+) at (\d+); wall time (\d+) s', lines[2])
    last, at, best, bat, wall = c.groups()
    rows.append((env, arm, int(seed), last, '%s at %s' % (best, format(int(bat), ',')), u, wall, backend(path)))
order = {'Hopper-v3': 0, 'HalfCheetah-v3': 1}
arms = ['cem_sac_paper', 'cem_sac_reference_code', 'sac_paper', 'cem_td3_paper', 'cem_paper']
rows.sort(key=lambda r: (order.get(r[0], 9), arms.index(r[1]) if r[1] in arms else 99, r[2]))
print('| task | arm | seed | last point | best point | updates per counted step | wall time (s) | GEMM backend |')
print('|---|---|---|---|---|---|---|---|')
for r in rows:
    print('| %s | %s | %d | %s | %s | %s | %s | %s |' % r)
