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
# the environment that ctest runs the tests in is cached at configure time; on the first
# configure the devel space did not exist yet, so it holds empty paths (no generated Python
# messages for the rostests): configure once more now that it exists
force=()
if grep -q "^export PYTHONPATH=''" build/catkin_generated/setup_cached.sh 2>/dev/null; then
  force=(--force-cmake)
fi
catkin_make "${args[@]}" "${force[@]}" -j"$jobs" tests
