#!/usr/bin/env bash
# Rewrites src/cemsac_ros/config/ALGO_PROFILE.yaml from the defaults compiled into the trainer
# (TrainerConfig::defaults, the only copy of each default). Run after changing a default; the
# test_bad_config rostest fails while a file and the compiled defaults disagree.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
# the algorithms: the trainer's registry (include/cemsac/algo/algorithm.hpp), never a copy here
algos=$(rosrun cemsac_ros cemsac_trainer --list-algorithms)
[ -n "$algos" ] || { echo "cemsac_trainer --list-algorithms printed nothing: build the workspace" >&2; exit 1; }
for algo in $algos; do
  for prof in paper reference_code; do
    f=src/cemsac_ros/config/${algo}_${prof}.yaml
    {
      echo "# $algo, $prof profile: every hyperparameter of the run, loaded into cemsac_trainer's private"
      echo "# namespace by train.launch (algo:=$algo profile:=$prof). The values are the defaults compiled"
      echo "# into the trainer (TrainerConfig::defaults); the test_bad_config rostest keeps the two equal"
      echo "# (scripts/regenerate_configs.sh rewrites this file). To change values for a run, pass a YAML"
      echo "# file of your own with config:=... (loaded after this one and the task's file)."
      echo "# Each key's comment gives its meaning and allowed range; docs/deviations.md lists where the"
      echo "# paper and the published code differ."
      echo
      rosrun cemsac_ros cemsac_trainer --print-defaults "$algo" "$prof" |
        grep -v '^algo: \|^profile: ' | grep -v "^# the algorithm: \|^# paper: the paper's text"
    } > "$f"
  done
done
echo "regenerated $(ls src/cemsac_ros/config/*_{paper,reference_code}.yaml | wc -l) files"
