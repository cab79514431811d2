# Seeds 1 and 2 of the reduced Table III (config/sweeps/table3_reduced.yaml), the arms of issue
# 8's question first: CEM-SAC in both profiles and SAC. Run in a later session on the default
# GEMM backend (`auto`: oneDNN fp32 on this AVX-512 machine; seed 0 ran on OpenBLAS fp32, see
# README.md here). Two runs come from other specs so that none is made twice:
#   - Hopper-v3 SAC seeds 0-2 are the fp32 arm of config/sweeps/bf16_parity.yaml (issue 12);
#   - Hopper-v3 CEM-SAC paper seed 1 already ran (OpenBLAS); seed 2 is spec_s2_hopper_cem_sac.yaml.
# CEM and CEM-TD3 seeds 1-2 are spec_s12_cem.yaml and spec_s12_cem_td3.yaml.
#   rosrun cemsac_ros sweep run docs/results/table3_reduced/spec_s12_key.yaml --out DIR
name: table3_reduced_s12_key
tasks: [Hopper-v3, HalfCheetah-v3]
arms:
  - algo: cem_sac                 # arm cem_sac_paper (Hopper-v3: see above)
    profile: paper
    tasks: [HalfCheetah-v3]
  - algo: cem_sac                 # arm cem_sac_reference_code
    profile: reference_code
  - algo: sac                     # arm sac_paper (Hopper-v3: see bf16_parity.yaml)
    profile: paper
    tasks: [HalfCheetah-v3]
seeds: [1, 2]
budget: 100000
threads: 1
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
  signal_seconds: 300
