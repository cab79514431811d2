// The trainer configuration: the defaults of each algorithm and profile as the paper and the
// published code state them, and validation errors that name the parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "cemsac/algo/config.hpp"

using cemsac::algo::BudgetRule;
using cemsac::algo::LateTrigger;
using cemsac::algo::StopRule;
using cemsac::algo::TrainerConfig;
using cemsac::es::EpsOrder;
using cemsac::es::VarianceRule;
using cemsac::nn::Activation;
using cemsac::nn::Precision;

namespace {

// `c` with the text of one entry replaced, read back as a checkpoint's entries are (the parse
// path of a stored configuration; the ROS parameter loader parses the same way, test_bad_config).
TrainerConfig withEntry(const TrainerConfig& c, const std::string& key, const std::string& text) {
  auto entries = c.entries();
  bool found = false;
  for (auto& [k, v] : entries) {
    if (k == key) {
      v = text;
      found = true;
    }
  }
  EXPECT_TRUE(found) << key;
  return TrainerConfig::fromEntries(entries);
}

// The message of the std::invalid_argument that f throws ("" and a failure when none).
template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::invalid_argument";
  return "";
}

// Every choice field: its key and names, and a setter that goes through ChoiceRef::set.
struct ChoiceCollector : cemsac::algo::ParamVisitor {
  struct Field {
    std::string key;
    std::vector<std::string> names;
    std::string text;
  };
  std::vector<Field> fields;
  void real(const char*, double&, double, double, const char*) override {}
  void integer(const char*, int64_t&, int64_t, int64_t, const char*) override {}
  void flag(const char*, bool&, const char*) override {}
  void intList(const char*, std::vector<int>&, int, int, const char*) override {}
  void choice(const char* key, cemsac::algo::ChoiceRef v, const char*) override {
    fields.push_back({key, v.names(), v.text()});
  }
};

// Sets one choice field by name through ChoiceRef::set.
struct ChoiceSetter : ChoiceCollector {
  std::string key, name;
  void choice(const char* k, cemsac::algo::ChoiceRef v, const char* doc) override {
    if (key == k) v.set(k, name, doc);
    ChoiceCollector::choice(k, v, doc);
  }
};

}  // namespace

TEST(TrainerConfig, CemSacPaperProfileIsTheText) {
  const TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  EXPECT_EQ(c.alpha, 0.05);
  EXPECT_EQ(c.population, 10);
  EXPECT_EQ(c.batch_size, 256);
  EXPECT_EQ(c.actor_lr, 1e-3);
  EXPECT_EQ(c.critic_lr, 1e-3);
  EXPECT_EQ(c.gamma, 0.99);
  EXPECT_EQ(c.replay_capacity, 1000000);
  EXPECT_EQ(c.budget, 1000000);
  EXPECT_EQ(c.stop_rule, StopRule::kBeatCem);
  EXPECT_EQ(c.updates_per_step, 2);
  EXPECT_EQ(c.updates_per_step_late, 3);
  EXPECT_EQ(c.late_trigger, LateTrigger::kBufferFraction);
  EXPECT_EQ(c.late_trigger_value, 0.1);
  EXPECT_TRUE(c.elitism);
  EXPECT_EQ(c.warmup_steps, 0);
  EXPECT_EQ(c.eval_episodes, 10);
  EXPECT_EQ(c.variance_init, 1e-3);
  EXPECT_EQ(c.hidden, std::vector<int>({256, 256}));
}

TEST(TrainerConfig, CemSacReferenceCodeProfileIsThePublishedCode) {
  const TrainerConfig c = TrainerConfig::defaults("cem_sac", "reference_code");
  EXPECT_EQ(c.alpha, 0.2);
  EXPECT_EQ(c.stop_rule, StopRule::kBlocks);
  EXPECT_EQ(c.block_episodes, 3);
  EXPECT_EQ(c.block_factor, 1.3);
  EXPECT_EQ(c.actor_step_budget, 5000);
  EXPECT_EQ(c.updates_per_step, 1);
  EXPECT_EQ(c.updates_per_step_late, 2);
  // `if env_step >= 0.1 * max_step` at the top of each generation; the budget checked there only
  EXPECT_EQ(c.late_trigger, LateTrigger::kBudgetFraction);
  EXPECT_EQ(c.late_trigger_value, 0.1);
  EXPECT_EQ(c.budget_rule, BudgetRule::kFinishGeneration);
  EXPECT_EQ(c.warmup_steps, 10000);
  EXPECT_FALSE(c.warmup_counted);
  EXPECT_FALSE(c.elitism);
  EXPECT_TRUE(c.cem_eval_stochastic);
  EXPECT_EQ(c.max_generations, 200);
}

TEST(TrainerConfig, BaselineDefaults) {
  const TrainerConfig sac = TrainerConfig::defaults("sac", "paper");
  EXPECT_EQ(sac.eval_every, 5000);
  EXPECT_EQ(sac.warmup_steps, 10000);
  EXPECT_EQ(sac.updates_per_step, 1);
  EXPECT_EQ(TrainerConfig::defaults("sac", "reference_code").alpha, 0.2);
  const TrainerConfig td3 = TrainerConfig::defaults("cem_td3", "paper");
  EXPECT_EQ(td3.batch_size, 100);
  EXPECT_EQ(td3.policy_noise, 0.2);
  EXPECT_EQ(td3.noise_clip, 0.5);
  EXPECT_EQ(td3.td3_start_steps, 10000);
  EXPECT_EQ(TrainerConfig::defaults("cem_td3", "reference_code").eval_every, 5000);
  EXPECT_EQ(TrainerConfig::defaults("cem", "paper").population, 10);
}

TEST(TrainerConfig, BadValuesNameTheParameterAndTheRange) {
  TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  c.alpha = -1;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'alpha' = -1"), std::string::npos) << m;
    EXPECT_NE(m.find("[1e-09, "), std::string::npos) << m;
  }
  c = TrainerConfig::defaults("cem_sac", "paper");
  const std::string m = errorOf([&] { withEntry(c, "stop_rule", "never"); });
  EXPECT_NE(m.find("parameter 'stop_rule' = 'never' is not allowed: it must be one of beat_cem, blocks"),
            std::string::npos)
      << m;
  c = TrainerConfig::defaults("cem_sac", "paper");
  c.population = 9;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = TrainerConfig::defaults("cem_sac", "paper");
  c.hidden = {};
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(TrainerConfig::defaults("ppo", "paper"), std::invalid_argument);
  EXPECT_THROW(TrainerConfig::defaults("sac", "tianshou"), std::invalid_argument);
  for (const auto& a : TrainerConfig::algos())
    for (const auto& p : TrainerConfig::profiles()) EXPECT_NO_THROW(TrainerConfig::defaults(a, p).validate());
}

TEST(TrainerConfig, EntriesAndYamlListEveryKeyOnce) {
  const TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  const auto entries = c.entries();
  EXPECT_GT(entries.size(), 40u);
  for (size_t i = 1; i < entries.size(); ++i) EXPECT_LT(entries[i - 1].first, entries[i].first);
  const std::string yaml = c.yaml();
  for (const auto& [k, v] : entries) EXPECT_NE(yaml.find(k + ": "), std::string::npos) << k;
  EXPECT_NE(c.documentedYaml().find("# SAC entropy coefficient"), std::string::npos);
}

TEST(TrainerConfig, CoreConfigsCarryTheValues) {
  TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  c.alpha_strategy = cemsac::rl::AlphaStrategy::kAuto;
  c.threads = 2;
  const auto sac = c.sacConfig();
  EXPECT_EQ(sac.alpha, 0.05);
  EXPECT_EQ(sac.threads, 2);
  EXPECT_EQ(sac.alpha_strategy, cemsac::rl::AlphaStrategy::kAuto);
  EXPECT_FALSE(sac.target_entropy.has_value());
  const auto cem = c.cemConfig();
  EXPECT_EQ(cem.parents, 5);
  EXPECT_TRUE(cem.elitism);
  EXPECT_NO_THROW(sac.validate());
  EXPECT_NO_THROW(cem.validate());
}

// CEM-RL's networks (models.py: tanh actor, leaky ReLU critics) for CEM and CEM-TD3 in both
// profiles; SAC and CEM-SAC keep the paper's ReLU networks and refuse another activation.
TEST(TrainerConfig, HiddenActivationsPerAlgorithm) {
  for (const auto& p : TrainerConfig::profiles()) {
    for (const char* algo : {"cem", "cem_td3"}) {
      const TrainerConfig c = TrainerConfig::defaults(algo, p);
      EXPECT_EQ(c.actor_activation, Activation::kTanh) << algo << " " << p;
      EXPECT_EQ(c.critic_activation, Activation::kLeakyRelu) << algo << " " << p;
      EXPECT_EQ(c.actorActivation(), cemsac::nn::Activation::kTanh);
    }
    const auto td3 = TrainerConfig::defaults("cem_td3", p).td3Config();
    EXPECT_EQ(td3.actor_activation, cemsac::nn::Activation::kTanh);
    EXPECT_EQ(td3.critic_activation, cemsac::nn::Activation::kLeakyRelu);
    for (const char* algo : {"sac", "cem_sac"}) {
      const TrainerConfig c = TrainerConfig::defaults(algo, p);
      EXPECT_EQ(c.actor_activation, Activation::kRelu) << algo << " " << p;
      EXPECT_EQ(c.critic_activation, Activation::kRelu) << algo << " " << p;
    }
  }
  TrainerConfig c = TrainerConfig::defaults("cem_td3", "paper");
  {
    const std::string m = errorOf([&] { withEntry(c, "critic_activation", "sigmoid"); });
    EXPECT_NE(
        m.find("parameter 'critic_activation' = 'sigmoid' is not allowed: it must be one of relu, tanh, leaky_relu"),
        std::string::npos)
        << m;
  }
  c = TrainerConfig::defaults("cem_td3", "paper");
  c.actor_activation = Activation::kRelu;  // any activation is accepted for the deterministic actor
  EXPECT_NO_THROW(c.validate());
  for (const char* algo : {"sac", "cem_sac"}) {
    TrainerConfig s = TrainerConfig::defaults(algo, "paper");
    s.actor_activation = Activation::kTanh;
    try {
      s.validate();
      FAIL() << algo;
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("parameter 'actor_activation' = 'tanh' is not allowed for " + std::string(algo)),
                std::string::npos)
          << m;
      EXPECT_NE(m.find("set it to relu"), std::string::npos) << m;
    }
    s = TrainerConfig::defaults(algo, "paper");
    s.critic_activation = Activation::kLeakyRelu;
    EXPECT_THROW(s.validate(), std::invalid_argument) << algo;
  }
}

// reference_code: both published codes' sepCEM.tell, cov = 1/Ne * w @ (z * z) + damp with damp
// decayed first, for CEM, CEM-TD3 and CEM-SAC; paper: the paper's rule and eps_t.
TEST(TrainerConfig, CemVarianceRuleAndEpsOrderPerProfile) {
  for (const char* algo : {"cem", "cem_td3", "cem_sac"}) {
    const TrainerConfig paper = TrainerConfig::defaults(algo, "paper");
    EXPECT_EQ(paper.variance_rule, VarianceRule::kPaper) << algo;
    EXPECT_EQ(paper.eps_order, EpsOrder::kAddThenDecay) << algo;
    EXPECT_EQ(paper.cemConfig().variance_rule, cemsac::es::VarianceRule::kPaper) << algo;
    EXPECT_EQ(paper.cemConfig().eps_order, cemsac::es::EpsOrder::kAddThenDecay) << algo;
    const TrainerConfig code = TrainerConfig::defaults(algo, "reference_code");
    EXPECT_EQ(code.variance_rule, VarianceRule::kCemRlCode) << algo;
    EXPECT_EQ(code.eps_order, EpsOrder::kDecayThenAdd) << algo;
    EXPECT_EQ(code.cemConfig().variance_rule, cemsac::es::VarianceRule::kCemRlCode) << algo;
    EXPECT_EQ(code.cemConfig().eps_order, cemsac::es::EpsOrder::kDecayThenAdd) << algo;
  }
  const TrainerConfig c = TrainerConfig::defaults("cem", "paper");
  const std::string m = errorOf([&] { withEntry(c, "eps_order", "decay_first"); });
  EXPECT_NE(m.find("'eps_order' = 'decay_first' is not allowed: it must be one of add_then_decay, decay_then_add"),
            std::string::npos)
      << m;
}

TEST(TrainerConfig, GemmBackendAndPrecisionAreValidatedAndRecorded) {
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  EXPECT_EQ(c.gemm_backend, cemsac::nn::gemm_backend::kAuto);
  EXPECT_EQ(c.precision, Precision::kFp32);
  bool listed_backend = false, listed_precision = false;
  for (const auto& [k, v] : c.entries()) {
    listed_backend = listed_backend || (k == "gemm_backend" && v == "auto");
    listed_precision = listed_precision || (k == "precision" && v == "fp32");
  }
  EXPECT_TRUE(listed_backend && listed_precision);
  {
    const std::string m = errorOf([&] { withEntry(c, "gemm_backend", "mkl"); });
    EXPECT_NE(m.find("gemm_backend"), std::string::npos) << m;
    EXPECT_NE(m.find("onednn"), std::string::npos) << m;
  }
  c.gemm_backend = cemsac::nn::gemm_backend::kOpenBlas;
  c.precision = Precision::kBf16;
  try {
    c.validate();
    ADD_FAILURE() << "openblas + bf16 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("precision"), std::string::npos) << e.what();
  }
  c.gemm_backend = cemsac::nn::gemm_backend::kOneDnn;
  EXPECT_NO_THROW(c.validate());
  const auto g = c.gemmConfig();
  EXPECT_EQ(g.backend, cemsac::nn::gemm_backend::kOneDnn);
  EXPECT_EQ(g.precision, cemsac::nn::Precision::kBf16);
  // a checkpoint's entries give back the same choice
  const TrainerConfig back = TrainerConfig::fromEntries(c.entries());
  EXPECT_EQ(back.gemm_backend, cemsac::nn::gemm_backend::kOneDnn);
  EXPECT_EQ(back.precision, Precision::kBf16);
}

// Every choice field is an enum with its parameter names: each name parses to a value that
// prints as the same name (through ChoiceRef and through a checkpoint's entries), the names are
// the ones the files in config/ use, and a bad name is refused with a message naming the
// parameter, the value and every valid name.
TEST(TrainerConfig, EveryChoiceRoundTripsAndABadNameListsTheValidOnes) {
  const std::map<std::string, std::vector<std::string>> expected = {
      {"algo", {"cem_sac", "sac", "cem", "cem_td3"}},
      {"profile", {"paper", "reference_code"}},
      {"gemm_backend", {"auto", "openblas", "onednn"}},
      {"precision", {"fp32", "bf16"}},
      {"actor_activation", {"relu", "tanh", "leaky_relu"}},
      {"critic_activation", {"relu", "tanh", "leaky_relu"}},
      {"alpha_strategy", {"fixed", "auto"}},
      {"variance_rule", {"paper", "cemrl_code"}},
      {"eps_order", {"add_then_decay", "decay_then_add"}},
      {"late_trigger", {"buffer_fraction", "counted_steps", "never", "budget_fraction"}},
      {"budget_rule", {"cut_generation", "finish_generation"}},
      {"stop_rule", {"beat_cem", "blocks"}},
  };
  // CEM-TD3 accepts every value of every choice but algo (SAC's networks are ReLU only) and
  // budget_rule: cut_generation (it always finishes a generation)
  const TrainerConfig base = TrainerConfig::defaults("cem_td3", "paper");
  ChoiceCollector all;
  TrainerConfig(base).visit(all);
  ASSERT_EQ(all.fields.size(), expected.size());
  for (const auto& f : all.fields) {
    ASSERT_TRUE(expected.count(f.key)) << "untested choice " << f.key;
    EXPECT_EQ(f.names, expected.at(f.key)) << f.key;
    for (const auto& name : f.names) {
      ChoiceSetter set;
      set.key = f.key;
      set.name = name;
      TrainerConfig c = base;
      c.visit(set);
      ChoiceCollector after;
      c.visit(after);
      for (const auto& g : after.fields) {
        if (g.key == f.key) {
          EXPECT_EQ(g.text, name) << f.key;
        }
      }
      if (f.key == "algo" || (f.key == "budget_rule" && name == "cut_generation")) continue;
      const auto entries = withEntry(base, f.key, name).entries();
      for (const auto& [k, v] : entries) {
        if (k == f.key) {
          EXPECT_EQ(v, name) << f.key;
        }
      }
    }
    std::string all_names;
    for (const auto& n : f.names) all_names += (all_names.empty() ? "" : ", ") + n;
    ChoiceSetter bad;
    bad.key = f.key;
    bad.name = "no_such_" + f.key;
    TrainerConfig c = base;
    const std::string m = errorOf([&] { c.visit(bad); });
    EXPECT_NE(
        m.find("parameter '" + f.key + "' = 'no_such_" + f.key + "' is not allowed: it must be one of " + all_names),
        std::string::npos)
        << m;
    EXPECT_EQ(TrainerConfig(c).entries(), base.entries()) << f.key << ": a refused name changed the value";
  }
  // the run's choices as the core's enums see them
  EXPECT_EQ(withEntry(base, "late_trigger", "never").late_trigger, LateTrigger::kNever);
  EXPECT_EQ(withEntry(base, "critic_activation", "tanh").td3Config().critic_activation, Activation::kTanh);
  EXPECT_EQ(withEntry(base, "variance_rule", "cemrl_code").cemConfig().variance_rule, VarianceRule::kCemRlCode);
}

namespace {

// Every numeric field's key and allowed range, and a setter for one of them.
struct RangeCollector : cemsac::algo::ParamVisitor {
  struct Field {
    std::string key;
    double lo, hi;
  };
  std::vector<Field> fields;
  std::string key;  // the field to set, and its value
  double value = 0;
  void real(const char* k, double& v, double lo, double hi, const char*) override {
    fields.push_back({k, lo, hi});
    if (key == k) v = value;
  }
  void integer(const char* k, int64_t& v, int64_t lo, int64_t hi, const char*) override {
    fields.push_back({k, static_cast<double>(lo), static_cast<double>(hi)});
    if (key == k) v = static_cast<int64_t>(value);
  }
  void flag(const char*, bool&, const char*) override {}
  void intList(const char*, std::vector<int>&, int, int, const char*) override {}
  void choice(const char*, cemsac::algo::ChoiceRef, const char*) override {}
};

}  // namespace

// The ranges are stated twice on purpose: the learning core's validate() holds its invariants
// (a learning rate > 0 and finite, ...), the trainer's parameter ranges are the narrower window a
// run may use. What the trainer accepts, the core must accept too (a run never passes the
// parameter check and then fails in the core with the core's wording): every numeric field at
// either end of its range, one at a time, in every algorithm and profile.
TEST(TrainerConfig, EveryValueTheTrainerAcceptsTheCoreAccepts) {
  RangeCollector all;
  TrainerConfig probe;
  probe.visit(all);
  ASSERT_GT(all.fields.size(), 30u);
  int checked = 0;
  for (const auto& algo : TrainerConfig::algos()) {
    for (const auto& profile : TrainerConfig::profiles()) {
      for (const auto& f : all.fields) {
        if (f.key == "seed" || f.key == "budget") continue;  // no core config holds them
        for (const double end : {f.lo, f.hi}) {
          if (!std::isfinite(end)) continue;  // target_entropy's -inf means "-action_dim"
          TrainerConfig c = TrainerConfig::defaults(algo, profile);
          RangeCollector set;
          set.key = f.key;
          set.value = end;
          c.visit(set);
          try {
            c.validate();
          } catch (const std::invalid_argument&) {
            continue;  // a cross-field check refused the combination: the run would not start
          }
          const std::string where = algo + "/" + profile + " " + f.key + " = " + std::to_string(end);
          EXPECT_NO_THROW(c.sacConfig().validate()) << where;
          EXPECT_NO_THROW(c.td3Config().validate()) << where;
          EXPECT_NO_THROW(c.cemConfig().validate()) << where;
          EXPECT_NO_THROW(c.replayConfig().validate()) << where;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 200);
}
