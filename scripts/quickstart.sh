#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build, then a short
# CEM-SAC training run on InvertedPendulum-v2 (the env server and the trainer, through
# train.launch; a few minutes on a laptop). It prints the learning curve and where the run's bag
# is, and ends by itself when the budget is reached. Extra arguments go to roslaunch, e.g.
#   bash scripts/quickstart.sh env:=Hopper-v3 budget:=50000
# Exit status: the trainer's real outcome, read from the bag by run_outcome (roslaunch itself
# exits 0 even when the trainer fails): 0 finished, 1 failed, 3 interrupted (Ctrl-C), 5 no bag.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
source scripts/env.sh
bag=$HOME/.ros/cemsac/quickstart_$(date +%Y%m%d-%H%M%S).bag
for arg in "$@"; do
  case $arg in bag:=*) bag=${arg#bag:=} ;; esac
done
args=("$@")
case " $* " in *" bag:="*) ;; *) args+=("bag:=$bag") ;; esac
# Ctrl-C stops the trainer cleanly (roslaunch forwards it) and the outcome is checked either way
roslaunch cemsac_ros train.launch "${args[@]}" || true
echo
rosrun cemsac_ros run_outcome "$bag"
