# Seed 2 of the reduced Table III's Hopper-v3 CEM-SAC paper arm, on the default GEMM backend
# (see spec_s12.yaml).
#   rosrun cemsac_ros sweep run docs/results/table3_reduced/spec_s2_hopper_cem_sac.yaml --out DIR
name: table3_reduced_s2_hopper_cem_sac
tasks: [Hopper-v3]
algorithms: [cem_sac]
profiles: [paper]
seeds: [2]
budget: 100000
threads: 1
env_slots: 5
