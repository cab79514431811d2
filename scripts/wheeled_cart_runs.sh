#!/usr/bin/env bash
# The longer run of the README's task-file example (docs/results/wheeled_cart/): CEM-SAC on the
# example robot WheeledCart-v0, 3 seeds at 50,000 steps, through the sweep tool (each run its
# own ROS master and train.launch env:=TASK_FILE), copied into docs/results/wheeled_cart/, then
# summarize_runs and plot_runs on them. About 10 minutes on a 2-core machine (one run at a time).
#   bash scripts/wheeled_cart_runs.sh [SWEEP_OUTDIR]     (default /tmp/cemsac_wheeled_cart)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
out=${1:-/tmp/cemsac_wheeled_cart}
results=docs/results/wheeled_cart
rosrun cemsac_ros sweep run "$results/spec.yaml" --out "$out" --workers 1
/usr/bin/python3 scripts/collect_runs.py "$results" "$out"
rosrun cemsac_ros summarize_runs --format markdown "$results" | tee "$results/table.md"
rosrun cemsac_ros plot_runs "$results" -o "$results/curves.png"
