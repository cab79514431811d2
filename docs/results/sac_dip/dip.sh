#!/usr/bin/env bash
# Issue 19, section 2: what a SAC "collapse" on Hopper-v3 is, at the dip itself.
#
#   bash docs/results/sac_dip/dip.sh [OUT_DIR] [SEED]      (default /tmp/sac_dip, seed 6)
#
# 1. trains SAC reference_code on Hopper-v3 to 100,000 steps, keeping the checkpoint of every
#    learning-curve point (keep_checkpoint_every:=5000, RUN.policies/);
# 2. finds the dips of the learning curve: points after the first 30,000 steps below half of
#    the best return reached before them;
# 3. evaluates the kept checkpoint at each dip, and at the points before and after it, with the
#    deterministic policy (actor) and the stochastic one (actor_stochastic), 10 episodes each,
#    printing every episode's return, length and seed.
# About 10 minutes on 2 idle cores (the training), plus a minute per evaluated checkpoint.
set -euo pipefail
cd "$(dirname "$0")/../../.."
source scripts/env.sh
out=${1:-/tmp/sac_dip}
seed=${2:-6}
bag=$out/s$seed.bag
mkdir -p "$out"
if [ ! -f "$bag" ] || ! grep -q . <(ls "$out/s$seed.policies" 2>/dev/null); then
  roslaunch cemsac_ros train.launch env:=Hopper-v3 algo:=sac profile:=reference_code seed:="$seed" \
    budget:=100000 threads:=1 bag:="$bag" keep_checkpoint_every:=5000 overwrite:=true
fi
/usr/bin/python3 - "$bag" <<'PY' > "$out/dips.txt"
import glob, os, sys
from cemsac_analysis.runs import load_run
bag = sys.argv[1]
run = load_run(bag)
kept = sorted(glob.glob(bag[:-4] + '.policies/steps_*.ckpt'))
at = {int(os.path.basename(k)[6:13]): k for k in kept}
best = -1e18
points = list(zip(run.steps.tolist(), run.returns.tolist()))
for i, (s, r) in enumerate(points):
    if s > 30000 and r < 0.5 * best and s in at:
        for j in (i - 1, i, i + 1):
            if 0 <= j < len(points) and points[j][0] in at:
                print('%d %.1f %s %s' % (points[j][0], points[j][1], 'dip' if j == i else 'near', at[points[j][0]]))
    best = max(best, r)
PY
echo "learning curve of $bag:"
/usr/bin/python3 -c "
from cemsac_analysis.runs import load_run; import sys
r = load_run(sys.argv[1]); print(' '.join('%d:%.0f' % (s, v) for s, v in zip(r.steps, r.returns)))" "$bag"
if [ ! -s "$out/dips.txt" ]; then echo "no dip below half the best return after 30,000 steps"; exit 0; fi
sort -u -n "$out/dips.txt" | while read -r steps ret kind ckpt; do
  for policy in actor actor_stochastic; do
    echo "== $steps steps (curve point $ret, $kind), policy $policy"
    roslaunch cemsac_ros evaluate.launch checkpoint:="$ckpt" env:=Hopper-v3 policy:=$policy episodes:=10 \
      record:=false 2>&1 | grep -E '^(episode|mean return)'
  done
done
