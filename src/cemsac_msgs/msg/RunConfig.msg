# The resolved configuration of a training run: the first message of every run bag (topic
# /cemsac/config), so that a bag describes itself. Also published latched on /cemsac/config.
#
# run_id: unique id of the run (env, algo, seed, start time); resumed runs keep their run_id.
# env_id, algo, profile, seed, budget: the run's identity, used by the analysis tools to group
#   runs (one curve per algo+profile, one panel per env_id, seeds pooled).
# contact_forces: "benchmark" or "computed" (see the env server's ~get_spec).
# keys / values: every resolved parameter as strings, sorted by key (for example
#   "sac.alpha" -> "0.05"), then what the machine resolved: env_slots (the env server's slots),
#   gemm_backend_resolved (the backend `gemm_backend: auto` chose here: openblas or onednn),
#   cpu_family (/proc/cpuinfo; 25 Zen 4, 26 Zen 5) and onednn_isa (oneDNN's kernel ISA here).
# yaml: the same configuration as one YAML document.
Header header
string run_id
string env_id
string algo
string profile
int64 seed
uint64 budget
string contact_forces
string[] keys
string[] values
string yaml
