# Does bf16 learn as fp32 does? SAC on Hopper-v3, 100,000 steps, 3 seeds, on the oneDNN backend
# in fp32 (arm sac_paper) and in bf16 (arm sac_paper_bf16): bf16 matmul inputs, fp32
# accumulation, fp32 master weights, gradients and Adam state (docs/learning_core.md).
#   rosrun cemsac_ros sweep run config/sweeps/bf16_parity.yaml --out ~/cemsac/bf16_parity
#   rosrun cemsac_ros summarize_runs ~/cemsac/bf16_parity
# Where oneDNN cannot dispatch AVX-512 the runs are refused at start (bf16 needs oneDNN).
name: bf16_parity
tasks: [Hopper-v3]
arms:
  - algo: sac                     # arm sac_paper: oneDNN fp32
    profile: paper
    overrides: {gemm_backend: onednn, precision: fp32}
  - name: sac_paper_bf16
    algo: sac
    profile: paper
    overrides: {gemm_backend: onednn, precision: bf16}
seeds: 3
budget: 100000
threads: 1
env_slots: 5
slurm:
  cpus_per_task: 2
  mem: 4G
  time: "04:00:00"
  signal_seconds: 300
