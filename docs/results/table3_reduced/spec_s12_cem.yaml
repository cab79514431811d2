# Seeds 1 and 2 of the reduced Table III's CEM arm, on the default GEMM backend (see
# spec_s12_key.yaml). CEM makes no gradient updates, so these are the cheapest runs.
#   rosrun cemsac_ros sweep run docs/results/table3_reduced/spec_s12_cem.yaml --out DIR
name: table3_reduced_s12_cem
tasks: [Hopper-v3, HalfCheetah-v3]
algorithms: [cem]
profiles: [paper]
seeds: [1, 2]
budget: 100000
threads: 1
env_slots: 5
