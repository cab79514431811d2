# A reduced Table III: Hopper-v3 and HalfCheetah-v3, the four algorithms (paper profile) plus
# CEM-SAC in the reference_code profile, 3 seeds, 100,000 steps: 30 runs.
#   rosrun cemsac_ros sweep run config/sweeps/table3_reduced.yaml --out ~/cemsac/table3_reduced
name: table3_reduced
tasks: [Hopper-v3, HalfCheetah-v3]
algorithms: [cem_sac, sac]
profiles: [paper]
arms:
  - algo: cem_sac                           # arm cem_sac_reference_code
    profile: reference_code
seeds: [1]   # this session: seed 1 of the CEM-SAC and SAC arms (the question of issue 8)
budget: 100000
threads: 1
env_slots: 5
# These runs were recorded before the GEMM backends existed, on OpenBLAS fp32: to continue them
# with the current code, the spec asks for that backend (docs/sweeps.md).
overrides:
  cem_sac: {gemm_backend: openblas, precision: fp32}
  sac: {gemm_backend: openblas, precision: fp32}
  cem: {gemm_backend: openblas, precision: fp32}
  cem_td3: {gemm_backend: openblas, precision: fp32}
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "08:00:00"
  signal_seconds: 300
