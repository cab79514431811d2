#!/usr/bin/env bash
# Trains CEM-SAC on InvertedPendulum-v2 (reference_code, seed 3) to its first generation, sends
# SIGINT, and counts the runs that did not end cleanly (a signal or glibc's heap-corruption
# abort) out of N. Extra arguments are trainer parameters, e.g. _gemm_backend:=onednn.
#   bash scripts/stress_sigint.sh N [_param:=value ...]
# Starts its own master on a free port and its own env server; needs a built workspace.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
n=${1:?usage: stress_sigint.sh N [_param:=value ...]}
shift
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
work=$(mktemp -d)
trap 'kill -INT $env_pid 2>/dev/null; kill $master_pid 2>/dev/null; rm -rf "$work"' EXIT
roscore -p "$port" > "$work/master.log" 2>&1 &
master_pid=$!
sleep 4
rosrun mujoco_env_server env_server __name:=stress_env _env:=InvertedPendulum-v2 _num_envs:=2 > "$work/env.log" 2>&1 &
env_pid=$!
sleep 3
bin=devel/lib/cemsac_ros/cemsac_trainer
bad=0
for i in $(seq 1 "$n"); do
  run="$work/run$i"
  mkdir -p "$run"
  (cd "$run" && exec setsid "$OLDPWD/$bin" __name:=stress_trainer _env_server:=/stress_env _env_timeout:=30 \
     _env:=InvertedPendulum-v2 _seed:=3 _budget:=6000 _bag:="$run/run.bag" "$@" > "$run/out.log" 2>&1) &
  pid=$!
  for _ in $(seq 1 600); do grep -q " gen 1" "$run/out.log" && break; sleep 1; done
  kill -INT "$(pgrep -P $pid || echo $pid)" 2>/dev/null
  wait $pid
  rc=$?
  if [ $rc -ne 0 ]; then
    bad=$((bad + 1))
    echo "run $i: exit status $rc: $(grep -m1 -E 'corrupted|invalid pointer|double free|malloc|FATAL' "$run/out.log")"
  else
    echo "run $i: clean"
  fi
done
echo "stress_sigint: $bad of $n runs did not end cleanly ($* on $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
