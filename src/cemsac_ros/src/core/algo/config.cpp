#include "cemsac/algo/config.hpp"
#include "cemsac/algo/algorithm.hpp"
#include "cemsac/rl/replay_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

namespace cemsac::algo {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The shortest text that reads back as the same double (0.99, not 0.98999999999999999).
std::string shortText(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int p = 6; p <= 17; ++p) {
    std::snprintf(buf, sizeof(buf), "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// The same, in a form YAML 1.1 reads as a float (1.0e-05: PyYAML, hence rosparam, reads 1e-05
// as a string).
std::string numberText(double v) {
  std::string s = shortText(v);
  if (s.find_first_of(".n") == std::string::npos) {
    const size_t e = s.find('e');
    s.insert(e == std::string::npos ? s.size() : e, ".0");
  }
  return s;
}

std::string listText(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

[[noreturn]] void notAllowed(const char* key, const std::string& value, const std::string& allowed, const char* doc) {
  throw std::invalid_argument("parameter '" + std::string(key) + "' = " + value + " is not allowed: it must be " +
                              allowed + " (" + doc + ")");
}

// The names of an enum with values 0 .. n-1: their toString() texts, built once. n is counted,
// not written down: the first value whose toString() is kUnknownName ends the list (every
// toString here and in the core's headers is a switch that falls through to kUnknownName, so
// -Wswitch names a value without a case, and the list grows with the enum).
template <class E>
const std::vector<std::string>& namesOf() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (int i = 0;; ++i) {
      const std::string name = toString(static_cast<E>(i));
      if (name == kUnknownName) break;
      v.push_back(name);
    }
    return v;
  }();
  return names;
}

// Throws on the first field outside its range.
class Validator : public ParamVisitor {
 public:
  void real(const char* key, double& v, double lo, double hi, const char* doc) override {
    if (!(v >= lo && v <= hi) && !(std::isinf(v) && v < 0 && std::isinf(lo))) {
      fail(key, shortText(v), "[" + shortText(lo) + ", " + shortText(hi) + "]", doc);
    }
  }
  void integer(const char* key, int64_t& v, int64_t lo, int64_t hi, const char* doc) override {
    if (v < lo || v > hi) fail(key, std::to_string(v), "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", doc);
  }
  void flag(const char*, bool&, const char*) override {}
  void choice(const char* key, ChoiceRef v, const char* doc) override {
    // an enum holds one of its names unless something cast a number into it
    if (v.index() >= v.names().size()) fail(key, v.valueText(), "one of " + join(v.names()), doc);
  }
  void intList(const char* key, std::vector<int>& v, int lo, int hi, const char* doc) override {
    if (v.empty())
      fail(key, "[]", "a non-empty list of sizes in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", doc);
    for (int x : v)
      if (x < lo || x > hi)
        fail(key, listText(v), "sizes in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", doc);
  }

 private:
  [[noreturn]] static void fail(const char* key, const std::string& value, const std::string& allowed,
                                const char* doc) {
    notAllowed(key, value, allowed, doc);
  }
};

class Lister : public ParamVisitor {
 public:
  std::map<std::string, std::string> out;
  void real(const char* k, double& v, double, double, const char*) override { out[k] = numberText(v); }
  void integer(const char* k, int64_t& v, int64_t, int64_t, const char*) override { out[k] = std::to_string(v); }
  void flag(const char* k, bool& v, const char*) override { out[k] = v ? "true" : "false"; }
  void choice(const char* k, ChoiceRef v, const char*) override { out[k] = v.text(); }
  void intList(const char* k, std::vector<int>& v, int, int, const char*) override { out[k] = listText(v); }
};

}  // namespace

const char* toString(Profile p) {
  switch (p) {
    case Profile::kPaper:
      return "paper";
    case Profile::kReferenceCode:
      return "reference_code";
  }
  return kUnknownName;
}

const char* toString(StopRule r) {
  switch (r) {
    case StopRule::kBeatCem:
      return "beat_cem";
    case StopRule::kBlocks:
      return "blocks";
  }
  return kUnknownName;
}

const char* toString(LateTrigger t) {
  switch (t) {
    case LateTrigger::kBufferFraction:
      return "buffer_fraction";
    case LateTrigger::kCountedSteps:
      return "counted_steps";
    case LateTrigger::kNever:
      return "never";
    case LateTrigger::kBudgetFraction:
      return "budget_fraction";
  }
  return kUnknownName;
}

const char* toString(BudgetRule r) {
  switch (r) {
    case BudgetRule::kCutGeneration:
      return "cut_generation";
    case BudgetRule::kFinishGeneration:
      return "finish_generation";
  }
  return kUnknownName;
}

void ChoiceRef::set(const char* key, const std::string& name, const char* doc) {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) notAllowed(key, "'" + name + "'", "one of " + join(names_), doc);
  set_(object_, static_cast<size_t>(it - names_.begin()), names_);
}

const std::vector<std::string>& TrainerConfig::algos() { return algorithmNames(); }

const std::vector<std::string>& TrainerConfig::profiles() { return namesOf<Profile>(); }

bool TrainerConfig::usesReplay() const { return findAlgorithm(algo).uses_replay; }

void TrainerConfig::visit(ParamVisitor& v) {
  // the largest integer a ROS parameter carries (XML-RPC's i4): a larger documented maximum
  // would be accepted here but die in roslaunch
  const int64_t big = 2147483647;
  v.choice("algo", {algo, algos()}, "the algorithm: CEM-SAC (Algorithm 4) or a baseline");
  v.choice("profile", {profile, profiles()},
           "paper: the paper's text and Table II; reference_code: the published code's defaults");
  v.integer("seed", seed, 0, big, "root seed of every random stream of the run");
  v.integer("budget", budget, 1, big, "interaction steps counted towards the stopping rule (paper: 1e6)");
  v.choice("budget_rule", {budget_rule, namesOf<BudgetRule>()},
           "CEM-SAC: check the budget before each clone and training episode, cutting the last generation "
           "(cut_generation, Algorithm 4), or only when a generation starts (finish_generation, the published code); "
           "CEM and CEM-TD3 always finish a generation");
  v.integer("eval_episodes", eval_episodes, 1, 1000, "deterministic, uncounted episodes per learning-curve point");
  v.integer("eval_every", eval_every, 0, big,
            "counted steps between learning-curve points; 0 = after every generation");
  v.integer("max_generations", max_generations, 0, big, "stop after this many generations; 0 = no limit");
  v.integer("threads", threads, 1, 8, "threads per gradient update (2 on a 2-core machine)");
  v.choice("gemm_backend", {gemm_backend, nn::gemmBackendNames()},
           "GEMM kernels of the networks; auto: onednn where oneDNN runs AVX-512 kernels, else openblas");
  v.choice(
      "precision", {precision, namesOf<nn::Precision>()},
      "matmul inputs of the networks: fp32, or bf16 with fp32 accumulation and fp32 master weights (onednn or auto)");
  v.real("env_timeout", env_timeout, 0.0, 86400.0, "seconds to wait for a vanished env server before giving up");
  v.flag("checkpoint_replay", checkpoint_replay, "store the replay buffer in checkpoints, for an exact resume");
  v.intList("hidden", hidden, 1, 4096, "hidden layer sizes of the actor and of each critic (paper: 256, 256)");
  v.choice("actor_activation", {actor_activation, namesOf<nn::Activation>()},
           "hidden activation of the actor (CEM, CEM-TD3: tanh as CEM-RL; SAC, CEM-SAC: relu only)");
  v.choice("critic_activation", {critic_activation, namesOf<nn::Activation>()},
           "hidden activation of the critics (CEM-TD3: leaky_relu, slope 0.01, as CEM-RL; SAC, CEM-SAC: relu only)");
  v.real("actor_lr", actor_lr, 1e-9, 1.0, "Adam learning rate of the actor");
  v.real("critic_lr", critic_lr, 1e-9, 1.0, "Adam learning rate of the critics");
  v.real("gamma", gamma, 0.0, 1.0, "discount factor");
  v.real("tau", tau, 1e-9, 1.0, "Polyak factor of the target networks");
  v.integer("batch_size", batch_size, 1, 65536, "minibatch size (SAC 256, TD3 100)");
  v.real("alpha", alpha, 1e-9, 1e6, "SAC entropy coefficient (paper 0.05; code 0.2); initial value when automatic");
  v.choice("alpha_strategy", {alpha_strategy, namesOf<rl::AlphaStrategy>()},
           "fixed alpha, or automatic entropy tuning");
  v.real("target_entropy", target_entropy, -kInf, 1e6, "automatic alpha: target entropy; -inf means -action_dim");
  v.real("alpha_lr", alpha_lr, 1e-9, 1.0, "Adam learning rate of log alpha (automatic tuning)");
  v.real("policy_noise", policy_noise, 0.0, 10.0, "TD3 target smoothing noise std, fraction of the box half-width");
  v.real("noise_clip", noise_clip, 0.0, 10.0, "TD3 target smoothing noise clip, fraction of the box half-width");
  v.integer("td3_start_steps", td3_start_steps, 0, big, "CEM-TD3: counted steps before the first gradient step");
  v.integer("population", population, 2, 1000, "CEM population N (CEM-SAC samples N/2 and trains N/2 clones)");
  // the key keeps its historical name (bags, checkpoints and sweep specs carry it); the field says
  // what it holds
  v.real("sigma_init", variance_init, 1e-12, 1e6, "initial CEM variance (a variance, not a std)");
  v.real("eps_init", eps_init, 0.0, 1e6, "initial extra variance added to the CEM variance");
  v.real("eps_final", eps_final, 0.0, 1e6, "limit of the extra variance");
  v.real("eps_decay", eps_decay, 0.0, 1.0, "eps <- eps_decay * eps + (1 - eps_decay) * eps_final per generation");
  v.flag("antithetic", antithetic,
         "CEM samples in mirrored pairs when their number is even (an odd number: plain draws)");
  v.flag("elitism", elitism, "the previous generation's best replaces the last CEM sample");
  v.choice("variance_rule", {variance_rule, namesOf<es::VarianceRule>()},
           "CEM variance update: the paper's, or the CEM-RL code's with an extra 1/Ne");
  v.choice(
      "eps_order", {eps_order, namesOf<es::EpsOrder>()},
      "CEM extra variance: added then decayed (paper: eps_init in the first update) or decayed first (CEM-RL code)");
  v.integer("replay_capacity", replay_capacity, 1, big, "replay buffer capacity in transitions");
  v.integer("warmup_steps", warmup_steps, 0, big, "uniform random steps before learning starts");
  v.flag("warmup_counted", warmup_counted, "warm-up steps count towards the budget");
  v.integer("learning_starts", learning_starts, 1, big, "stored transitions needed before the first update");
  v.integer("updates_per_step", updates_per_step, 0, 1000, "gradient updates per SAC training step");
  v.integer("updates_per_step_late", updates_per_step_late, 0, 1000, "updates per step once late_trigger fires");
  v.choice("late_trigger", {late_trigger, namesOf<LateTrigger>()},
           "when updates_per_step_late takes over: buffer_fraction of its capacity stored (paper), counted_steps "
           "counted, budget_fraction of the budget counted at a generation start (code), never");
  v.real("late_trigger_value", late_trigger_value, 0.0, 1e12,
         "buffer fraction (paper: 0.1), counted steps, or budget fraction (code: 0.1) of the late trigger");
  v.choice("stop_rule", {stop_rule, namesOf<StopRule>()},
           "CEM-SAC: stop training an actor when f_RL > f_CEM after an episode (paper), or per block (code)");
  v.integer("max_training_episodes", max_training_episodes, 0, 1000000,
            "CEM-SAC beat_cem: at most this many training episodes per actor; 0 = no limit");
  v.integer("actor_step_budget", actor_step_budget, 1, big, "CEM-SAC: training steps per actor and generation");
  v.integer("block_episodes", block_episodes, 1, 1000, "CEM-SAC blocks: training episodes before each scoring episode");
  v.real("block_factor", block_factor, 0.0, 1e6, "CEM-SAC blocks: stop when the score reaches block_factor * f_CEM");
  v.flag("cem_eval_stochastic", cem_eval_stochastic,
         "CEM-SAC: CEM and scoring episodes sample actions (code) instead of tanh(mean)");
}

TrainerConfig TrainerConfig::defaults(const std::string& algo, const std::string& profile) {
  findAlgorithm(algo);  // an unknown algo first: "unknown algo 'x': valid algos are ..."
  const auto p = std::find(profiles().begin(), profiles().end(), profile);
  if (p == profiles().end()) {
    throw std::invalid_argument("unknown profile '" + profile + "': valid profiles are " + join(profiles()));
  }
  return defaults(algo, static_cast<Profile>(p - profiles().begin()));
}

TrainerConfig::TrainerConfig() { *this = defaults(kDefaultAlgo, kDefaultProfile); }

TrainerConfig TrainerConfig::defaults(const std::string& algo, Profile profile) {
  const Algorithm& a = findAlgorithm(algo);
  TrainerConfig c{InitialisersOnly{}};
  c.algo = a.name;
  c.profile = profile;
  a.set_defaults(profile, c);
  return c;
}

TrainerConfig::MemoryEstimate TrainerConfig::estimateMemory(int obs_dim, int act_dim) const {
  auto params = [&](int in, int out) {
    double p = 0;
    int prev = in;
    for (int h : hidden) {
      p += (prev + 1.0) * h;
      prev = h;
    }
    return p + (prev + 1.0) * out;
  };
  const double actor = params(obs_dim, 2 * act_dim);  // SAC's mean and log-std (TD3's: fewer)
  const double critic = params(obs_dim + act_dim, 1);
  MemoryEstimate m;
  const Algorithm& a = findAlgorithm(algo);
  if (a.uses_replay) {
    m.replay = static_cast<double>(replay_capacity) * rl::ReplayBuffer::bytesPerTransition(obs_dim, act_dim);
  }
  // fp32 values: the population's actors with the CEM mean and variance, a trained actor with
  // its gradient and Adam's two moments, two critics and their targets with gradients and
  // moments; then the activations of a minibatch (a few buffers per layer of the widest width)
  const double individuals = a.uses_population ? static_cast<double>(population) + 2.0 : 0.0;
  const double widest = hidden.empty() ? 1.0 : *std::max_element(hidden.begin(), hidden.end());
  m.networks = 4.0 * (actor * (individuals + 4.0) + critic * 2.0 * 5.0) +
               4.0 * static_cast<double>(batch_size) * widest * (hidden.size() + 1.0) * 8.0;
  return m;
}

void TrainerConfig::validate() const {
  TrainerConfig copy = *this;
  Validator v;
  copy.visit(v);
  // the algorithm's own checks (the Validator made sure that algo names a registered one)
  const Algorithm& a = findAlgorithm(algo);
  if (a.check) a.check(*this);
  if (late_trigger == LateTrigger::kBudgetFraction && late_trigger_value > 1.0) {
    throw std::invalid_argument("parameter 'late_trigger_value' = " + numberText(late_trigger_value) +
                                " is a fraction of the budget with late_trigger: budget_fraction; use a value in "
                                "[0, 1] (the code's 0.1)");
  }
  if (precision == nn::Precision::kBf16 && gemm_backend != nn::gemm_backend::kAuto &&
      !nn::findGemmBackend(gemm_backend).bf16) {
    throw std::invalid_argument("parameter 'precision' = 'bf16' needs gemm_backend onednn or auto (" + gemm_backend +
                                " has no bf16 GEMM here); set gemm_backend: onednn, or precision: fp32");
  }
}

std::vector<std::pair<std::string, std::string>> TrainerConfig::entries() const {
  TrainerConfig copy = *this;
  Lister l;
  copy.visit(l);
  return {l.out.begin(), l.out.end()};
}

std::string TrainerConfig::yaml() const {
  std::string s;
  for (const auto& [k, v] : entries()) {
    const bool quote = k == "algo" || k == "profile" || v.find_first_of(":#") != std::string::npos;
    s += k + ": " + (quote ? "\"" + v + "\"" : v) + "\n";
  }
  return s;
}

namespace {
class DocPrinter : public ParamVisitor {
 public:
  std::string out;
  void real(const char* k, double& v, double lo, double hi, const char* doc) override {
    line(k, numberText(v), doc, "[" + shortText(lo) + ", " + shortText(hi) + "]");
  }
  void integer(const char* k, int64_t& v, int64_t lo, int64_t hi, const char* doc) override {
    line(k, std::to_string(v), doc, "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void flag(const char* k, bool& v, const char* doc) override { line(k, v ? "true" : "false", doc, "true | false"); }
  void choice(const char* k, ChoiceRef v, const char* doc) override {
    std::string all;
    for (const auto& x : v.names()) all += (all.empty() ? "" : " | ") + x;
    line(k, "\"" + v.text() + "\"", doc, all);
  }
  void intList(const char* k, std::vector<int>& v, int lo, int hi, const char* doc) override {
    line(k, listText(v), doc, "sizes in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }

 private:
  void line(const char* k, const std::string& v, const char* doc, const std::string& range) {
    out += std::string("# ") + doc + " (" + range + ")\n" + k + ": " +
           (v == "-inf" || v == "inf" ? "\"" + v + "\"" : v) + "\n";
  }
};
}  // namespace

std::string TrainerConfig::documentedYaml() const {
  TrainerConfig copy = *this;
  DocPrinter p;
  copy.visit(p);
  return p.out;
}

namespace {
// Sets fields from their entries() text.
class Setter : public ParamVisitor {
 public:
  explicit Setter(const std::map<std::string, std::string>& m) : m_(m) {}
  void real(const char* k, double& v, double, double, const char*) override {
    if (auto* t = find(k)) v = *t == "inf" ? HUGE_VAL : *t == "-inf" ? -HUGE_VAL : std::stod(*t);
  }
  void integer(const char* k, int64_t& v, int64_t, int64_t, const char*) override {
    if (auto* t = find(k)) v = std::stoll(*t);
  }
  void flag(const char* k, bool& v, const char*) override {
    if (auto* t = find(k)) v = *t == "true";
  }
  void choice(const char* k, ChoiceRef v, const char* doc) override {
    if (auto* t = find(k)) v.set(k, *t, doc);
  }
  void intList(const char* k, std::vector<int>& v, int, int, const char*) override {
    if (auto* t = find(k)) {
      v.clear();
      std::string s = *t;
      for (char& c : s)
        if (c == '[' || c == ']' || c == ',') c = ' ';
      std::istringstream is(s);
      int x;
      while (is >> x) v.push_back(x);
    }
  }
  size_t used = 0;

 private:
  const std::string* find(const char* k) {
    auto it = m_.find(k);
    if (it == m_.end()) return nullptr;
    ++used;
    return &it->second;
  }
  const std::map<std::string, std::string>& m_;
};
}  // namespace

TrainerConfig TrainerConfig::fromEntries(const std::vector<std::pair<std::string, std::string>>& entries) {
  const std::map<std::string, std::string> m(entries.begin(), entries.end());
  auto get = [&](const char* k, const char* fallback) {
    auto it = m.find(k);
    return it == m.end() ? std::string(fallback) : it->second;
  };
  // entries written before algorithms and profiles were recorded are CEM-SAC in `paper` (the
  // only profile there was then), whatever the defaults of a run are now
  TrainerConfig c = defaults(get("algo", "cem_sac"), get("profile", toString(Profile::kPaper)));
  Setter s(m);
  try {
    c.visit(s);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("a stored configuration has an unreadable value: ") + e.what());
  }
  if (s.used != m.size()) throw std::invalid_argument("a stored configuration has keys this version does not know");
  c.validate();
  return c;
}

namespace {
// The fields SAC and TD3 configurations share: networks, optimisers, discounting, threads.
template <class C>
C withNetworkFields(const TrainerConfig& t) {
  C c;
  c.hidden = t.hidden;
  c.actor_lr = t.actor_lr;
  c.critic_lr = t.critic_lr;
  c.gamma = t.gamma;
  c.tau = t.tau;
  c.batch_size = static_cast<int>(t.batch_size);
  c.threads = static_cast<int>(t.threads);
  c.gemm = t.gemmConfig();
  return c;
}
}  // namespace

rl::SacConfig TrainerConfig::sacConfig() const {
  rl::SacConfig c = withNetworkFields<rl::SacConfig>(*this);
  c.alpha_strategy = alpha_strategy;
  c.alpha = alpha;
  if (!std::isinf(target_entropy)) c.target_entropy = target_entropy;
  c.alpha_lr = alpha_lr;
  return c;
}

rl::Td3Config TrainerConfig::td3Config() const {
  rl::Td3Config c = withNetworkFields<rl::Td3Config>(*this);
  c.policy_noise = policy_noise;
  c.noise_clip = noise_clip;
  c.actor_activation = actorActivation();
  c.critic_activation = criticActivation();
  return c;
}

nn::Activation TrainerConfig::actorActivation() const { return actor_activation; }
nn::Activation TrainerConfig::criticActivation() const { return critic_activation; }

es::CemConfig TrainerConfig::cemConfig() const {
  es::CemConfig c;
  c.population = static_cast<int>(population);
  c.parents = static_cast<int>(population / 2);
  c.variance_init = variance_init;
  c.eps_init = eps_init;
  c.eps_final = eps_final;
  c.eps_decay = eps_decay;
  c.antithetic = antithetic;
  c.elitism = elitism;
  c.variance_rule = variance_rule;
  c.eps_order = eps_order;
  return c;
}

nn::GemmConfig TrainerConfig::gemmConfig() const {
  nn::GemmConfig c;
  c.backend = gemm_backend;
  c.precision = precision;
  c.threads = static_cast<int>(threads);
  return c;
}

rl::ReplayConfig TrainerConfig::replayConfig() const {
  rl::ReplayConfig c;
  c.capacity = replay_capacity;
  return c;
}

}  // namespace cemsac::algo
