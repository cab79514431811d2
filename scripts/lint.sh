#!/usr/bin/env bash
# Style and build-file checks, run by scripts/test.sh (so by CI) before the build:
#   clang-format (.clang-format at the root) on every tracked C++ file, and
#   catkin_lint -W1 --strict on the packages in src (errors and warnings fail; notices do not).
# Exits 1 naming what to fix. `bash scripts/lint.sh --fix` reformats the C++ files in place.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null || find src -name '*.cpp' -o -name '*.hpp')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  echo "lint: reformatted ${#files[@]} C++ files"
  exit 0
fi
fail=0
if ! clang-format --dry-run --Werror "${files[@]}" 2> /tmp/lint-clang-format.$$; then
  grep -E '^[^ ].*: (error|warning):' /tmp/lint-clang-format.$$ | cut -d: -f1 | sort -u | sed 's/^/lint: not formatted: /'
  echo "lint: clang-format: the files above differ from .clang-format's style; run: bash scripts/lint.sh --fix" >&2
  fail=1
fi
rm -f /tmp/lint-clang-format.$$
# catkin_lint reads package.xml and CMakeLists.txt without building; rosdep is not needed
if ! catkin_lint -q -W1 --strict src; then
  echo "lint: catkin_lint: fix the errors and warnings above (docs: man catkin_lint)" >&2
  fail=1
fi
[ "$fail" -eq 0 ] && echo "lint: clang-format and catkin_lint clean (${#files[@]} C++ files, $(ls -d src/*/package.xml | wc -l) packages)"
exit "$fail"
