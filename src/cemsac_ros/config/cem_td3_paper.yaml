# cem_td3, paper profile: every hyperparameter of the run, loaded into cemsac_trainer's private
# namespace by train.launch (algo:=cem_td3 profile:=paper). The values are the defaults compiled
# into the trainer (TrainerConfig::defaults); the test_bad_config rostest keeps the two equal
# (scripts/regenerate_configs.sh rewrites this file). To change values for a run, pass a YAML
# file of your own with config:=... (loaded after this one and the task's file).
# Each key's comment gives its meaning and allowed range; docs/deviations.md lists where the
# paper and the published code differ.

# root seed of every random stream of the run ([0, 2147483647])
seed: 0
# interaction steps counted towards the stopping rule (paper: 1e6) ([1, 2147483647])
budget: 1000000
# CEM-SAC: check the budget before each clone and training episode, cutting the last generation (cut_generation, Algorithm 4), or only when a generation starts (finish_generation, the published code); CEM and CEM-TD3 always finish a generation (cut_generation | finish_generation)
budget_rule: "finish_generation"
# deterministic, uncounted episodes per learning-curve point ([1, 1000])
eval_episodes: 10
# counted steps between learning-curve points; 0 = after every generation ([0, 2147483647])
eval_every: 0
# stop after this many generations; 0 = no limit ([0, 2147483647])
max_generations: 0
# threads per gradient update (2 on a 2-core machine) ([1, 8])
threads: 1
# GEMM kernels of the networks; auto: onednn where oneDNN runs AVX-512 kernels, else openblas (auto | openblas | onednn)
gemm_backend: "auto"
# matmul inputs of the networks: fp32, or bf16 with fp32 accumulation and fp32 master weights (onednn or auto) (fp32 | bf16)
precision: "fp32"
# seconds to wait for a vanished env server before giving up ([0, 86400])
env_timeout: 60.0
# store the replay buffer in checkpoints, for an exact resume (true | false)
checkpoint_replay: true
# hidden layer sizes of the actor and of each critic (paper: 256, 256) (sizes in [1, 4096])
hidden: [256, 256]
# hidden activation of the actor (CEM, CEM-TD3: tanh as CEM-RL; SAC, CEM-SAC: relu only) (relu | tanh | leaky_relu)
actor_activation: "tanh"
# hidden activation of the critics (CEM-TD3: leaky_relu, slope 0.01, as CEM-RL; SAC, CEM-SAC: relu only) (relu | tanh | leaky_relu)
critic_activation: "leaky_relu"
# Adam learning rate of the actor ([1e-09, 1])
actor_lr: 0.001
# Adam learning rate of the critics ([1e-09, 1])
critic_lr: 0.001
# discount factor ([0, 1])
gamma: 0.99
# Polyak factor of the target networks ([1e-09, 1])
tau: 0.005
# minibatch size (SAC 256, TD3 100) ([1, 65536])
batch_size: 100
# SAC entropy coefficient (paper 0.05; code 0.2); initial value when automatic ([1e-09, 1e+06])
alpha: 0.05
# fixed alpha, or automatic entropy tuning (fixed | auto)
alpha_strategy: "fixed"
# automatic alpha: target entropy; -inf means -action_dim ([-inf, 1e+06])
target_entropy: "-inf"
# Adam learning rate of log alpha (automatic tuning) ([1e-09, 1])
alpha_lr: 0.0003
# TD3 target smoothing noise std, fraction of the box half-width ([0, 10])
policy_noise: 0.2
# TD3 target smoothing noise clip, fraction of the box half-width ([0, 10])
noise_clip: 0.5
# CEM-TD3: counted steps before the first gradient step ([0, 2147483647])
td3_start_steps: 10000
# CEM population N (CEM-SAC samples N/2 and trains N/2 clones) ([2, 1000])
population: 10
# initial CEM variance (a variance, not a std) ([1e-12, 1e+06])
sigma_init: 0.001
# initial extra variance added to the CEM variance ([0, 1e+06])
eps_init: 0.001
# limit of the extra variance ([0, 1e+06])
eps_final: 1.0e-05
# eps <- eps_decay * eps + (1 - eps_decay) * eps_final per generation ([0, 1])
eps_decay: 0.95
# CEM samples in mirrored pairs when their number is even (an odd number: plain draws) (true | false)
antithetic: true
# the previous generation's best replaces the last CEM sample (true | false)
elitism: false
# CEM variance update: the paper's, or the CEM-RL code's with an extra 1/Ne (paper | cemrl_code)
variance_rule: "paper"
# CEM extra variance: added then decayed (paper: eps_init in the first update) or decayed first (CEM-RL code) (add_then_decay | decay_then_add)
eps_order: "add_then_decay"
# replay buffer capacity in transitions ([1, 2147483647])
replay_capacity: 1000000
# uniform random steps before learning starts ([0, 2147483647])
warmup_steps: 0
# warm-up steps count towards the budget (true | false)
warmup_counted: false
# stored transitions needed before the first update ([1, 2147483647])
learning_starts: 256
# gradient updates per SAC training step ([0, 1000])
updates_per_step: 2
# updates per step once late_trigger fires ([0, 1000])
updates_per_step_late: 3
# when updates_per_step_late takes over: buffer_fraction of its capacity stored (paper), counted_steps counted, budget_fraction of the budget counted at a generation start (code), never (buffer_fraction | counted_steps | never | budget_fraction)
late_trigger: "buffer_fraction"
# buffer fraction (paper: 0.1), counted steps, or budget fraction (code: 0.1) of the late trigger ([0, 1e+12])
late_trigger_value: 0.1
# CEM-SAC: stop training an actor when f_RL > f_CEM after an episode (paper), or per block (code) (beat_cem | blocks)
stop_rule: "beat_cem"
# CEM-SAC beat_cem: at most this many training episodes per actor; 0 = no limit ([0, 1000000])
max_training_episodes: 5
# CEM-SAC: training steps per actor and generation ([1, 2147483647])
actor_step_budget: 5000
# CEM-SAC blocks: training episodes before each scoring episode ([1, 1000])
block_episodes: 3
# CEM-SAC blocks: stop when the score reaches block_factor * f_CEM ([0, 1e+06])
block_factor: 1.3
# CEM-SAC: CEM and scoring episodes sample actions (code) instead of tanh(mean) (true | false)
cem_eval_stochastic: false
