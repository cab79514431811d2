#!/usr/bin/env bash
# Installs the Debian 12 packages the workspace needs (only those missing). Safe to rerun.
# Everything comes from Debian's own archive: ROS 1 (ros_comm 1.15, catkin), MuJoCo 2.2.2,
# Eigen 3.4, OpenBLAS, GoogleTest, Debian's matplotlib/numpy/scipy for the analysis tools, and
# Slurm (slurm-wlm 22.05) + munge for the sweep tool's slurm engine test (the test writes its
# own slurm.conf and munge key; the packages' system services are not used), and rviz, OSMesa,
# ffmpeg and Xvfb for seeing the robot, and clang-format and catkin_lint for scripts/lint.sh.
set -euo pipefail

packages=(
  build-essential cmake pkg-config libgtest-dev
  catkin ros-message-generation ros-message-runtime
  ros-std-msgs libstd-msgs-dev python3-std-msgs
  libroscpp-dev python3-rospy rosout python3-rosmaster python3-roslaunch rosbash
  python3-rostopic python3-rosservice python3-rosnode python3-rosparam
  librosbag-dev python3-rosbag librostest-dev python3-rostest
  # nodelets: the env server and the trainer in one process (train.launch transport:=nodelet)
  libnodeletlib-dev libnodeletlib-tools
  libmujoco-dev libeigen3-dev libopenblas-dev libdnnl-dev
  # task files (mujoco_env_server: docs/task_files.md)
  libyaml-cpp-dev
  python3-numpy python3-matplotlib python3-scipy python3-yaml python3-rosunit procps
  # the sweep tool's slurm engine test starts a throwaway single-node cluster of its own
  slurmctld slurmd slurm-client munge
  # seeing the robot: rviz and its messages, MuJoCo's renderer off-screen (OSMesa), videos
  # (ffmpeg), and for the tests a private X server, screenshots and window listing
  rviz libtf2-ros-dev python3-tf2-ros libtf2-msgs-dev python3-tf2-msgs
  libvisualization-msgs-dev python3-visualization-msgs libgeometry-msgs-dev python3-geometry-msgs
  libosmesa6-dev ffmpeg xvfb xauth imagemagick x11-utils
  # style and build-file checks (scripts/lint.sh)
  clang-format catkin-lint
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} Debian packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
