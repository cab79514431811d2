#!/usr/bin/env bash
# Where a live training run's time goes: perf record attached to its process (the trainer, or the
# nodelet manager that holds it) for SECONDS, then the shares by library and the top symbols
# (oneDNN's JIT kernels show as [JIT]). It reads the run without changing it: a sweep's run goes
# on, a little slower while perf samples.
#   bash scripts/profile_run.sh [PID] [SECONDS]      (default: the newest cemsac_nodelet_manager
#                                                     or cemsac_trainer process, 20 s)
# Needs perf (Debian: apt-get install linux-perf).
set -euo pipefail
pid=${1:-$(pgrep -n -f '^[^ ]*/(cemsac_nodelet_manager|cemsac_trainer)( |$)' || true)}
seconds=${2:-20}
if ! command -v perf > /dev/null; then
  echo "profile_run: perf is not installed; run: apt-get install linux-perf" >&2
  exit 2
fi
if [ -z "$pid" ] || ! kill -0 "$pid" 2> /dev/null; then
  echo "profile_run: no training process${pid:+ $pid} to attach to; give its PID (pgrep -af cemsac)" >&2
  exit 2
fi
data=$(mktemp /tmp/profile_run.XXXXXX)
trap 'rm -f "$data"' EXIT
source "$(dirname "$0")/perf_common.sh"
echo "# $(cpu_line) pid=$pid seconds=$seconds load=$(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $(tr '\0' ' ' < /proc/$pid/cmdline | cut -c1-200)"
perf record -q -o "$data" -F 999 -p "$pid" -- sleep "$seconds"
perf_shares "$data" 8 14
