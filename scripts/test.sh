#!/usr/bin/env bash
# Installs what is missing, checks style and build files (scripts/lint.sh), builds, and runs
# every test (gtests and rostests) through ctest.
# Exits non-zero if any test fails. This is exactly what CI runs (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/lint.sh
bash scripts/build.sh
source scripts/env.sh
cd build
# rostests start their own master on a free port; tests run one at a time on this 2-core
# machine so that timing-sensitive ROS tests do not starve each other
ctest --output-on-failure ${CTEST_ARGS:-}
