#!/usr/bin/env bash
# Measures the sweep tool on this machine (the figures in docs/sweeps.md): the per-run start-up
# overhead (run_one start -> private master, env server and trainer up, the trainer publishing
# its configuration) and the teardown, and runs/hour of the local engine with K=1 and K=2, for a
# short CEM and a short SAC run (InvertedPendulum-v2, 2,500 steps, the test sweep's settings).
# 4 runs per algorithm and K; a few minutes on a 2-core machine.
#   bash scripts/sweep_throughput.sh [OUTDIR]      (default: a temporary folder, removed after)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
out=${1:-}
keep=1
if [ -z "$out" ]; then out=$(mktemp -d /tmp/cemsac_sweep_throughput_XXXXXX); keep=0; fi
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), cpu family $(grep -m1 'cpu family' /proc/cpuinfo | cut -d: -f2 | tr -d ' '); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for algo in cem sac; do
  cat > "$out/$algo.yaml" <<EOF
name: throughput_$algo
tasks: [InvertedPendulum-v2]
algorithms: [$algo]
seeds: 4
budget: 2500
threads: 1
env_slots: 2
overrides:
  cem: {population: 4, eval_episodes: 2, hidden: [16, 16]}
  sac: {warmup_steps: 300, learning_starts: 256, hidden: [32, 32], batch_size: 64,
        eval_every: 500, eval_episodes: 2}
EOF
  for k in 1 2; do
    dir="$out/${algo}_k$k"
    rm -rf "$dir"
    t0=$(date +%s.%N)
    rosrun cemsac_ros sweep run "$out/$algo.yaml" --out "$dir" --workers "$k" > "$dir.log" 2>&1 \
      || { echo "sweep failed, see $dir.log"; exit 1; }
    t1=$(date +%s.%N)
    /usr/bin/python3 - "$dir" "$algo" "$k" "$t0" "$t1" <<'EOF'
import glob, json, statistics, sys
d, algo, k, t0, t1 = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
s = [json.loads(l) for f in glob.glob(d + '/*/*/*.run/sessions.jsonl') for l in open(f)]
wall = t1 - t0
med = lambda key: statistics.median(x[key] for x in s)
print('%s K=%d: %d runs in %.1f s = %.0f runs/hour; per run: start-up %.2f s (master %.2f s), '
      'teardown %.2f s, whole run_one %.1f s (medians)'
      % (algo, k, len(s), wall, 3600 * len(s) / wall, med('startup_s'), med('master_s'),
         med('teardown_s'), statistics.median(x['end'] - x['start'] for x in s)))
EOF
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
[ "$keep" = 1 ] || rm -rf "$out"
