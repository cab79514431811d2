# Sourced by the other scripts: Debian's python3 first (a pyenv python3 may come first on PATH
# and lacks the ROS modules), the workspace's devel space if built, and a loopback ROS_HOSTNAME.
export PATH=/usr/bin:$PATH
export ROS_HOSTNAME=${ROS_HOSTNAME:-localhost}
workspace=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ -f "$workspace/devel/setup.bash" ]; then
  set +u
  # shellcheck disable=SC1091
  source "$workspace/devel/setup.bash"
  set -u
fi
