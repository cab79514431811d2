// The configuration of a training run: one plain struct for the four algorithms, holding the only
// copy of every default (per algorithm and profile), with a visitor that gives every field its
// parameter name, allowed range and one-line doc. The ROS parameter loader, validate(), the run
// bag's RunConfig message and `cemsac_trainer --print-defaults` are all built on that visitor,
// so a parameter is declared once.
//
// Profiles: `paper` follows the paper's text and Table II; `reference_code` follows the
// published code (Tianshou 0.4.2 / CEM-RL) where it differs. docs/deviations.md lists every
// difference and every choice made where both are silent.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac/nn/gemm_backend.hpp>
#include <cemsac/rl/replay_buffer.hpp>
#include <cemsac/rl/sac.hpp>
#include <cemsac/rl/td3.hpp>

namespace cemsac::algo {

// Visits every field of a TrainerConfig with its key, range and documentation.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  virtual void real(const char* key, double& value, double lo, double hi, const char* doc) = 0;
  virtual void integer(const char* key, int64_t& value, int64_t lo, int64_t hi, const char* doc) = 0;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void choice(const char* key, std::string& value, const std::vector<std::string>& choices,
                      const char* doc) = 0;
  virtual void intList(const char* key, std::vector<int>& value, int lo, int hi, const char* doc) = 0;
};

struct TrainerConfig {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // --- the run
  std::string algo = "cem_sac";   // cem_sac | sac | cem | cem_td3
  std::string profile = "paper";  // paper | reference_code
  int64_t seed = 0;               // root of every random stream of the run
  int64_t budget = 1000000;       // interaction steps counted towards the stopping rule
  int64_t eval_episodes = 10;     // deterministic episodes per learning-curve point (not counted)
  int64_t eval_every = 0;         // counted steps between evaluations; 0 = after every generation
  int64_t max_generations = 0;    // 0 = no limit (reference code: 200)
  int64_t threads = 1;            // threads per gradient update
  // GEMM kernels of the float networks (nn/gemm_backend.hpp): auto | openblas | onednn, and
  // fp32 | bf16 (bf16 matmul inputs, fp32 accumulation and master weights; oneDNN only)
  std::string gemm_backend = "auto";
  std::string precision = "fp32";
  double env_timeout = 60.0;      // seconds to wait for a vanished env server before giving up
  bool checkpoint_replay = true;  // store the replay buffer in checkpoints (exact resume)

  // --- networks and optimisers (actor and critics)
  std::vector<int> hidden{256, 256};
  // hidden activations, relu | tanh | leaky_relu: ReLU for SAC and CEM-SAC (the only choice
  // there), CEM-RL's for CEM and CEM-TD3 (tanh actor, leaky ReLU critics)
  std::string actor_activation = "relu";
  std::string critic_activation = "relu";
  double actor_lr = 1e-3;
  double critic_lr = 1e-3;
  double gamma = 0.99;
  double tau = 0.005;
  int64_t batch_size = 256;

  // --- SAC
  double alpha = 0.05;
  std::string alpha_strategy = "fixed";  // fixed | auto
  double target_entropy = -kInf;         // auto: target entropy; -inf = -action_dim
  double alpha_lr = 3e-4;

  // --- TD3 (CEM-TD3)
  double policy_noise = 0.2;
  double noise_clip = 0.5;
  int64_t td3_start_steps = 10000;  // counted steps before the first gradient step

  // --- CEM
  int64_t population = 10;
  double sigma_init = 1e-3;  // a variance
  double eps_init = 1e-3;
  double eps_final = 1e-5;
  double eps_decay = 0.95;
  bool antithetic = true;
  bool elitism = true;
  std::string variance_rule = "paper";       // paper | cemrl_code
  std::string eps_order = "add_then_decay";  // add_then_decay (paper) | decay_then_add (CEM-RL code)

  // --- replay buffer and warm-up
  int64_t replay_capacity = 1000000;
  int64_t warmup_steps = 0;       // uniform random steps before learning
  bool warmup_counted = false;    // whether warm-up steps count towards the budget
  int64_t learning_starts = 256;  // stored transitions needed before the first update

  // --- gradient updates per env step (SAC training)
  int64_t updates_per_step = 2;
  int64_t updates_per_step_late = 3;
  std::string late_trigger = "buffer_fraction";  // buffer_fraction | counted_steps | never
  double late_trigger_value = 0.1;

  // --- CEM-SAC: SAC training of each cloned actor
  std::string stop_rule = "beat_cem";  // beat_cem | blocks
  int64_t max_training_episodes = 5;   // beat_cem: at most this many training episodes; 0 = no limit
  int64_t actor_step_budget = 5000;    // training steps per actor (both rules)
  int64_t block_episodes = 3;          // blocks: training episodes per block
  double block_factor = 1.3;           // blocks: stop when score >= block_factor * f_CEM
  bool cem_eval_stochastic = false;    // CEM and scoring episodes act stochastically (code) or with tanh(mean)

  // Defaults of an algorithm and profile; throws std::invalid_argument naming the valid ones.
  static TrainerConfig defaults(const std::string& algo, const std::string& profile);
  static const std::vector<std::string>& algos();
  static const std::vector<std::string>& profiles();

  // Every field, with key, range and doc (the keys are the ROS parameter names).
  void visit(ParamVisitor& v);
  // Range checks of every field and cross-field checks; throws std::invalid_argument with the
  // parameter's name, its value, and the allowed range or values.
  void validate() const;
  // key -> value as text, sorted by key (for the run bag and checkpoints).
  std::vector<std::pair<std::string, std::string>> entries() const;
  // The configuration whose entries() are these (a checkpoint's); unknown keys or bad values
  // throw std::invalid_argument.
  static TrainerConfig fromEntries(const std::vector<std::pair<std::string, std::string>>& entries);
  // The whole configuration as one YAML document (keys sorted).
  std::string yaml() const;
  // The same, in visiting order, each key preceded by its doc and allowed range as a comment.
  std::string documentedYaml() const;

  // The learning core's configurations.
  rl::SacConfig sacConfig() const;
  rl::Td3Config td3Config() const;
  es::CemConfig cemConfig() const;
  nn::Activation actorActivation() const;
  nn::Activation criticActivation() const;
  rl::ReplayConfig replayConfig() const;
  // gemm_backend, precision and threads (the row split the oneDNN plans are built for).
  nn::GemmConfig gemmConfig() const;

  bool usesReplay() const { return algo != "cem"; }
};

}  // namespace cemsac::algo
