#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build, then a short
# CEM-SAC training run on InvertedPendulum-v2 (the env server and the trainer, through
# train.launch; a few minutes on a laptop). It prints the learning curve and where the run's bag
# is, and ends by itself when the budget is reached. Extra arguments go to roslaunch, e.g.
#   bash scripts/quickstart.sh env:=Hopper-v3 budget:=50000
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
source scripts/env.sh
exec roslaunch cemsac_ros train.launch "$@"
