#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build, then start the env
# server on Hopper-v3 and drive a few random episodes through its services, printing returns.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
source scripts/env.sh
roslaunch mujoco_env_server random_episodes.launch env:=${ENV_ID:-Hopper-v3}
