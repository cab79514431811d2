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

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac/nn/gemm/backend.hpp>
#include <cemsac/rl/replay_buffer.hpp>
#include <cemsac/rl/sac.hpp>
#include <cemsac/rl/td3.hpp>

namespace cemsac::algo {

// The choices of a run that only the trainer knows; the learning core's own choices
// (nn::Activation, nn::Precision, rl::AlphaStrategy, es::VarianceRule, es::EpsOrder) are enums
// of their headers. The parameter text of each value is its toString(), which returns
// kUnknownName for a value outside the enum: the names lists count their values from that
// (namesOf in config.cpp), so adding a value is adding its case.
// The algorithm and the GEMM backend are not among them: each is a name of a registry
// (algo/algorithm.hpp, nn/gemm/backend.hpp), which a test or a tool may extend.
enum class Profile { kPaper, kReferenceCode };
enum class StopRule { kBeatCem, kBlocks };
enum class LateTrigger { kBufferFraction, kCountedSteps, kNever, kBudgetFraction };
// When CEM-SAC checks its budget: before each clone and training episode, cutting the last
// generation short (Algorithm 4, `paper`), or only when a generation starts, so that a started
// generation always finishes (the published code's `while env_step < max_step` at the top of
// its loop, `reference_code`). CEM and CEM-TD3 always finish a generation (CEM-RL's rule).
enum class BudgetRule { kCutGeneration, kFinishGeneration };
inline constexpr const char* kUnknownName = "?";
const char* toString(Profile p);

// The profile of a run that names none (the trainer node without `~profile`, train.launch,
// `--print-defaults ALGO`, a sweep arm without `profile:`). `reference_code` is the published
// code's defaults (not known to be what produced Table III: the repository holds no Table III
// configuration, docs/deviations.md), and on the reduced Table III (3 seeds, 100k steps) it beat
// `paper` on both tasks; docs/deviations.md "Which profile is the default" has the figures and the rule.
// A default-constructed TrainerConfig is that run: kDefaultAlgo in kDefaultProfile.
inline constexpr Profile kDefaultProfile = Profile::kReferenceCode;
// The algorithm of a run that names none (train.launch's `algo:=` default).
inline constexpr const char* kDefaultAlgo = "cem_sac";
const char* toString(StopRule r);
const char* toString(LateTrigger t);
const char* toString(BudgetRule r);

// A choice field as a visitor sees it: an enum whose values are 0 .. n-1 in the order of its
// names (the names are the enum's toString() texts), read and written as text. The text is
// parsed once, where a configuration is loaded (ROS parameters, a checkpoint's entries); the
// code that uses a configuration compares enums.
//
// A std::string field with a list of names (the algorithm: the registry's names) is a choice too;
// its index() is names().size() while it holds none of them.
class ChoiceRef {
 public:
  template <class E>
  ChoiceRef(E& value, const std::vector<std::string>& names)
      : names_(names),
        object_(&value),
        get_([](const void* p, const std::vector<std::string>&) {
          return static_cast<size_t>(*static_cast<const E*>(p));
        }),
        set_([](void* p, size_t i, const std::vector<std::string>&) { *static_cast<E*>(p) = static_cast<E>(i); }) {}
  ChoiceRef(std::string& value, const std::vector<std::string>& names)
      : names_(names),
        object_(&value),
        get_([](const void* p, const std::vector<std::string>& n) {
          const auto& v = *static_cast<const std::string*>(p);
          size_t i = 0;
          while (i < n.size() && n[i] != v) ++i;
          return i;
        }),
        set_([](void* p, size_t i, const std::vector<std::string>& n) { *static_cast<std::string*>(p) = n[i]; }),
        string_(&value) {}

  const std::vector<std::string>& names() const { return names_; }
  size_t index() const { return get_(object_, names_); }
  const std::string& text() const { return names_.at(index()); }
  // The value for a message: its text in quotes, or the number an enum holds outside its names.
  std::string valueText() const {
    if (string_) return "'" + *string_ + "'";
    return index() < names_.size() ? "'" + text() + "'" : std::to_string(index());
  }
  // Sets the value named `name`; throws std::invalid_argument naming the parameter `key`, the
  // value and the valid names (the wording of TrainerConfig::validate()) when it is none of them.
  void set(const char* key, const std::string& name, const char* doc);

 private:
  const std::vector<std::string>& names_;
  void* object_;
  size_t (*get_)(const void*, const std::vector<std::string>&);
  void (*set_)(void*, size_t, const std::vector<std::string>&);
  const std::string* string_ = nullptr;  // the field, when it is a std::string
};

// Visits every field of a TrainerConfig with its key, range and documentation.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  virtual void real(const char* key, double& value, double lo, double hi, const char* doc) = 0;
  virtual void integer(const char* key, int64_t& value, int64_t lo, int64_t hi, const char* doc) = 0;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void choice(const char* key, ChoiceRef value, const char* doc) = 0;
  virtual void intList(const char* key, std::vector<int>& value, int lo, int hi, const char* doc) = 0;
};

struct TrainerConfig {
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // The configuration of a run that names nothing: defaults(kDefaultAlgo, kDefaultProfile), the
  // same values as `cemsac_trainer --print-defaults` and train.launch without arguments.
  TrainerConfig();

 private:
  // The field initialisers alone: the `paper` profile's values, which defaults() starts every
  // algorithm and profile from before the algorithm's set_defaults (algo/algorithm.hpp). Not a
  // configuration of its own, hence private.
  struct InitialisersOnly {};
  explicit TrainerConfig(InitialisersOnly) {}

 public:
  // --- the run
  std::string algo = kDefaultAlgo;    // a name of the algorithm registry (algo/algorithm.hpp): the method
  Profile profile = Profile::kPaper;  // the initialisers' profile (TrainerConfig() sets kDefaultProfile)
  int64_t seed = 0;                   // root of every random stream of the run
  int64_t budget = 1000000;           // interaction steps counted towards the stopping rule
  BudgetRule budget_rule = BudgetRule::kCutGeneration;  // where the budget is checked (above)
  int64_t eval_episodes = 10;                           // deterministic episodes per learning-curve point (not counted)
  int64_t eval_every = 0;                               // counted steps between evaluations; 0 = after every generation
  int64_t max_generations = 0;                          // 0 = no limit (reference code: 200)
  int64_t threads = rl::SacConfig{}.threads;            // threads per gradient update
  // GEMM kernels of the float networks (nn/gemm/backend.hpp): auto | openblas | onednn, and
  // fp32 | bf16 (bf16 matmul inputs, fp32 accumulation and master weights; oneDNN only)
  std::string gemm_backend = nn::gemm_backend::kAuto;  // a name of the backend registry, or auto
  nn::Precision precision = nn::GemmConfig{}.precision;
  double env_timeout = 60.0;      // seconds to wait for a vanished env server before giving up
  bool checkpoint_replay = true;  // store the replay buffer in checkpoints (exact resume)
  // Not a run parameter (no key: not visited, not in entries() or checkpoints). Set by the tools
  // that only load a checkpoint's policy and act with it (policy_node, cemsac_evaluate,
  // render_policy): the trainer then allocates no replay buffer (gigabytes for Humanoid), skips
  // a stored one when it loads, and is done() from the start (it cannot train).
  bool policy_only = false;

  // --- networks and optimisers (actor and critics): SacConfig's defaults, which Td3Config shares
  std::vector<int> hidden = rl::SacConfig{}.hidden;
  // hidden activations, relu | tanh | leaky_relu: ReLU for SAC and CEM-SAC (the only choice
  // there), CEM-RL's for CEM and CEM-TD3 (tanh actor, leaky ReLU critics)
  nn::Activation actor_activation = nn::Activation::kRelu;
  nn::Activation critic_activation = nn::Activation::kRelu;
  double actor_lr = rl::SacConfig{}.actor_lr;
  double critic_lr = rl::SacConfig{}.critic_lr;
  double gamma = rl::SacConfig{}.gamma;
  double tau = rl::SacConfig{}.tau;
  int64_t batch_size = rl::SacConfig{}.batch_size;  // CEM-TD3: Td3Config's

  // --- SAC
  double alpha = rl::SacConfig{}.alpha;  // the paper's; the reference_code profile: 0.2
  rl::AlphaStrategy alpha_strategy = rl::SacConfig{}.alpha_strategy;
  double target_entropy = -kInf;  // auto: target entropy; -inf = -action_dim
  double alpha_lr = rl::SacConfig{}.alpha_lr;

  // --- TD3 (CEM-TD3)
  double policy_noise = rl::Td3Config{}.policy_noise;
  double noise_clip = rl::Td3Config{}.noise_clip;
  int64_t td3_start_steps = 10000;  // counted steps before the first gradient step

  // --- CEM
  int64_t population = es::CemConfig{}.population;
  double variance_init = es::CemConfig{}.variance_init;  // parameter `sigma_init`: a variance, not a std
  double eps_init = es::CemConfig{}.eps_init;
  double eps_final = es::CemConfig{}.eps_final;
  double eps_decay = es::CemConfig{}.eps_decay;
  bool antithetic = es::CemConfig{}.antithetic;
  bool elitism = es::CemConfig{}.elitism;
  es::VarianceRule variance_rule = es::CemConfig{}.variance_rule;
  es::EpsOrder eps_order = es::CemConfig{}.eps_order;  // the paper's; the CEM-RL code decays first

  // --- replay buffer and warm-up
  int64_t replay_capacity = 1000000;
  int64_t warmup_steps = 0;       // uniform random steps before learning
  bool warmup_counted = false;    // whether warm-up steps count towards the budget
  int64_t learning_starts = 256;  // stored transitions needed before the first update

  // --- gradient updates per env step (SAC training)
  int64_t updates_per_step = 2;
  int64_t updates_per_step_late = 3;
  // buffer_fraction: the buffer holds late_trigger_value of its capacity (paper); counted_steps:
  // late_trigger_value steps counted; budget_fraction: at the first generation start with at
  // least late_trigger_value x budget steps counted (the published code's `env_step >= 0.1 *
  // max_step`, tested at the top of each generation); never
  LateTrigger late_trigger = LateTrigger::kBufferFraction;
  double late_trigger_value = 0.1;

  // --- CEM-SAC: SAC training of each cloned actor
  StopRule stop_rule = StopRule::kBeatCem;
  int64_t max_training_episodes = 5;  // beat_cem: at most this many training episodes; 0 = no limit
  int64_t actor_step_budget = 5000;   // training steps per actor (both rules)
  int64_t block_episodes = 3;         // blocks: training episodes per block
  double block_factor = 1.3;          // blocks: stop when score >= block_factor * f_CEM
  bool cem_eval_stochastic = false;   // CEM and scoring episodes act stochastically (code) or with tanh(mean)

  // Defaults of an algorithm and profile (the initialisers above, then the algorithm's
  // set_defaults); throws std::invalid_argument naming the valid algorithms.
  static TrainerConfig defaults(const std::string& algo, Profile profile);
  // The same from their names; throws std::invalid_argument naming the valid ones.
  static TrainerConfig defaults(const std::string& algo, const std::string& profile);
  static const std::vector<std::string>& algos();  // the registry's names
  static const std::vector<std::string>& profiles();

  // Every field, with key, range and doc (the keys are the ROS parameter names).
  void visit(ParamVisitor& v);
  // Range checks of every field and cross-field checks; throws std::invalid_argument with the
  // parameter's name, its value, and the allowed range or values.
  void validate() const;

  // About how much memory a run of this configuration holds on a task of these sizes, in bytes:
  // the replay buffer (allocated whole at start) and the networks (the CEM population and
  // distribution, the trained actors and critics with their targets, gradients and Adam moments,
  // the minibatch activations). An estimate, for refusing at start what the machine cannot hold.
  struct MemoryEstimate {
    double replay = 0, networks = 0;
    double total() const { return replay + networks; }
  };
  MemoryEstimate estimateMemory(int obs_dim, int act_dim) const;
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

  // The algorithm keeps a replay buffer (its registry record's uses_replay).
  bool usesReplay() const;
};

}  // namespace cemsac::algo
