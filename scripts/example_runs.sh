#!/usr/bin/env bash
# Real training runs for docs/analysis.md's example picture and table: every algorithm on
# InvertedPendulum-v2 (the task's 25k-step budget), two seeds each, each through run_one (its own
# ROS master, train.launch, the trainer's real outcome as exit status; an unfinished run resumes
# from its checkpoint, a finished one is skipped); then plot_runs and summarize_runs on their
# bags. Takes about half an hour on a 2-core machine. Exits non-zero if any run did not finish.
#   bash scripts/example_runs.sh [OUTDIR]      (default /tmp/cemsac_example_runs)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
out=${1:-/tmp/cemsac_example_runs}
mkdir -p "$out"
failed=()
for algo in cem_sac sac cem cem_td3; do
  for seed in 1 2; do
    bag="$out/InvertedPendulum-v2_${algo}_s${seed}.bag"
    echo "== $algo seed $seed"
    rc=0
    rosrun cemsac_ros run_one --env InvertedPendulum-v2 --algo "$algo" --seed "$seed" \
      --bag "$bag" --quiet > "$out/${algo}_s${seed}.log" 2>&1 || rc=$?
    tail -n 1 "$out/${algo}_s${seed}.log"
    if [ "$rc" -ne 0 ]; then
      failed+=("$algo seed $seed (exit $rc; see $out/${algo}_s${seed}.log)")
    fi
  done
done
if [ ${#failed[@]} -gt 0 ]; then
  printf 'example_runs: a run did not finish: %s\n' "${failed[@]}" >&2
  exit 1
fi
rosrun cemsac_ros plot_runs "$out" -o docs/images/inverted_pendulum_curves.png
rosrun cemsac_ros summarize_runs "$out" | tee "$out/table.md"
