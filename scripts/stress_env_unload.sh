#!/usr/bin/env bash
# Unloads and reloads the env server nodelet N times under a running CEM trainer in the same
# nodelet manager (train.launch transport:=nodelet), and says whether the manager lived through
# it. CEM steps the env without pause, so an unload often lands while an in-process call is in
# flight: the case that crashed the manager with SIGSEGV before the handle gate
# (src/mujoco_env_server/src/node/handle_gate.hpp). Prints "survived N unloads" or the unload
# it died at with its exit code; exits 1 if it died.
#   bash scripts/stress_env_unload.sh [N]       (default 30; about 3 s per unload)
# Starts its own master on a free port; needs a built workspace.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
n=${1:-30}
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
work=$(mktemp -d)
trap 'kill -INT $launch_pid 2>/dev/null; sleep 3; kill -9 $launch_pid 2>/dev/null;
      pkill -f "__name:=env __master:=$ROS_MASTER_URI" 2>/dev/null; kill $master_pid 2>/dev/null; rm -rf "$work"' EXIT
roscore -p "$port" > "$work/master.log" 2>&1 &
master_pid=$!
sleep 4
# a budget far past what N unloads take: the run must still be going at the last one
roslaunch cemsac_ros train.launch env:=InvertedPendulum-v2 algo:=cem budget:=50000000 seed:=4 num_envs:=2 \
  transport:=nodelet bag:="$work/unload.bag" > "$work/launch.log" 2>&1 &
launch_pid=$!
for _ in $(seq 1 120); do grep -q " gen 1" "$work/launch.log" && break; sleep 1; done
for i in $(seq 1 "$n"); do
  rosrun nodelet nodelet unload /env cemsac_manager > /dev/null 2>&1
  sleep 0.3
  # the reloaded nodelet reads the parameters that the launch left under /env
  setsid rosrun nodelet nodelet load mujoco_env_server/EnvServer cemsac_manager __name:=env \
    __master:="$ROS_MASTER_URI" > /dev/null 2>&1 &
  sleep 2.5
  if grep -q 'has died' "$work/launch.log"; then
    echo "the manager died at unload $i of $n: $(grep -o 'exit code [-0-9]*' "$work/launch.log" | head -1)"
    exit 1
  fi
done
echo "survived $n unloads ($(grep -c 'is back; repeating' "$work/launch.log") times the trainer saw its server come back)"
