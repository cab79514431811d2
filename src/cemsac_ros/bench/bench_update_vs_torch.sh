#!/bin/bash
# bench_update side by side with the PyTorch peer (shared/bench/sac_torch/run.sh) in one run:
# prints our lines, the peer's medians, ratio lines and whether each speed goal was met.
# Usage: bench_update_vs_torch.sh [bench_update options]; ROUNDS/SECS are passed to the peer.
# OPENBLAS_CORETYPE, if set, applies to both sides (the peer inherits the environment).
# Same as: rosrun cemsac_ros bench_update --torch
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${BENCH_UPDATE:-}"
if [ -z "$bin" ]; then
  # installed next to this script, or in the devel space of the workspace this source tree is in
  for c in "$here/bench_update" "$here/../../../devel/lib/cemsac_ros/bench_update" "$(command -v bench_update || true)"; do
    if [ -n "$c" ] && [ -x "$c" ]; then bin="$c"; break; fi
  done
fi
if [ -z "$bin" ]; then
  echo "bench_update not found: set BENCH_UPDATE=/path/to/bench_update or use rosrun cemsac_ros bench_update --torch" >&2
  exit 2
fi
if ! dpkg -s python3-torch >/dev/null 2>&1; then
  echo "python3-torch is not installed: apt-get install -y python3-torch" >&2
  exit 2
fi
exec "$bin" --torch "$@"
