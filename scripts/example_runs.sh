#!/usr/bin/env bash
# Real training runs for the README's example picture and table: every algorithm on
# InvertedPendulum-v2 (the task's 25k-step budget), two seeds each, through train.launch; then
# plot_runs and summarize_runs on their bags. Takes about half an hour on a 2-core machine.
#   bash scripts/example_runs.sh [OUTDIR]      (default /tmp/cemsac_example_runs)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
out=${1:-/tmp/cemsac_example_runs}
mkdir -p "$out"
for algo in cem_sac sac cem cem_td3; do
  for seed in 1 2; do
    bag="$out/InvertedPendulum-v2_${algo}_s${seed}.bag"
    [ -f "$bag" ] && continue
    echo "== $algo seed $seed"
    roslaunch cemsac_ros train.launch env:=InvertedPendulum-v2 algo:=$algo seed:=$seed bag:="$bag" \
      > "$out/${algo}_s${seed}.log" 2>&1
    grep -h "budget reached\|FATAL" "$out/${algo}_s${seed}.log" || true
  done
done
rosrun cemsac_ros plot_runs "$out" -o docs/images/inverted_pendulum_curves.png
rosrun cemsac_ros summarize_runs "$out" | tee "$out/table.md"
