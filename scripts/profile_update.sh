#!/usr/bin/env bash
# Where one SAC update's time goes: perf record of bench_update running one case alone, then the
# shares by library and the top symbols (oneDNN's JIT kernels show as [JIT]).
#   bash scripts/profile_update.sh [TASK] [THREADS] [BACKEND/PRECISION] [SECONDS]
#   bash scripts/profile_update.sh Humanoid 1 onednn/bf16 10
# Needs perf (Debian: apt-get install linux-perf) and a built workspace (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
task=${1:-Humanoid}
threads=${2:-1}
backend=${3:-onednn/bf16}
seconds=${4:-10}
if ! command -v perf > /dev/null; then
  echo "profile_update: perf is not installed; run: apt-get install linux-perf" >&2
  exit 2
fi
bench=devel/lib/cemsac_ros/bench_update
if [ ! -x "$bench" ]; then
  echo "profile_update: $bench is missing; build first: bash scripts/build.sh" >&2
  exit 2
fi
data=$(mktemp /tmp/profile_update.XXXXXX)
trap 'rm -f "$data"' EXIT
source scripts/perf_common.sh
echo "# $(cpu_line)${ONEDNN_MAX_CPU_ISA:+ isa_limit=ONEDNN_MAX_CPU_ISA=$ONEDNN_MAX_CPU_ISA} task=$task threads=$threads backend=$backend seconds=$seconds"
perf record -q -o "$data" -F 2000 -- "$bench" --tasks "$task" --threads "$threads" --backends "$backend" --no-peaks \
  --no-td3 --no-replay --reps 1 --seconds "$seconds" | grep '^sac_update'
perf_shares "$data"
