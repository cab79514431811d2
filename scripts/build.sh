#!/usr/bin/env bash
# Builds the workspace (Release) and its test executables with catkin_make.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
jobs=${JOBS:-$(nproc)}
args=(-DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3)
# a configure that once ran with another python caches it: start over in that case
if [ -f build/CMakeCache.txt ] && ! grep -q 'PYTHON_EXECUTABLE:FILEPATH=/usr/bin/python3' build/CMakeCache.txt; then
  rm -rf build devel
fi
catkin_make "${args[@]}" -j"$jobs"
catkin_make "${args[@]}" -j"$jobs" tests
