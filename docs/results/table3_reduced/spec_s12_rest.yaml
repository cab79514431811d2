# Seeds 1 and 2 of the reduced Table III's CEM and CEM-TD3 arms, on the default GEMM backend
# (see spec_s12_key.yaml).
#   rosrun cemsac_ros sweep run docs/results/table3_reduced/spec_s12_rest.yaml --out DIR
name: table3_reduced_s12_rest
tasks: [Hopper-v3, HalfCheetah-v3]
algorithms: [cem_td3, cem]
profiles: [paper]
seeds: [1, 2]
budget: 100000
threads: 1
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
  signal_seconds: 300
