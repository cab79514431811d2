// The trainer configuration: the defaults of each algorithm and profile as the paper and the
// published code state them, and validation errors that name the parameter.
#include <gtest/gtest.h>

#include "cemsac/algo/config.hpp"

using cemsac::algo::TrainerConfig;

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
  EXPECT_EQ(c.stop_rule, "beat_cem");
  EXPECT_EQ(c.updates_per_step, 2);
  EXPECT_EQ(c.updates_per_step_late, 3);
  EXPECT_EQ(c.late_trigger, "buffer_fraction");
  EXPECT_EQ(c.late_trigger_value, 0.1);
  EXPECT_TRUE(c.elitism);
  EXPECT_EQ(c.warmup_steps, 0);
  EXPECT_EQ(c.eval_episodes, 10);
  EXPECT_EQ(c.sigma_init, 1e-3);
  EXPECT_EQ(c.hidden, std::vector<int>({256, 256}));
}

TEST(TrainerConfig, CemSacReferenceCodeProfileIsThePublishedCode) {
  const TrainerConfig c = TrainerConfig::defaults("cem_sac", "reference_code");
  EXPECT_EQ(c.alpha, 0.2);
  EXPECT_EQ(c.stop_rule, "blocks");
  EXPECT_EQ(c.block_episodes, 3);
  EXPECT_EQ(c.block_factor, 1.3);
  EXPECT_EQ(c.actor_step_budget, 5000);
  EXPECT_EQ(c.updates_per_step, 1);
  EXPECT_EQ(c.updates_per_step_late, 2);
  EXPECT_EQ(c.late_trigger, "counted_steps");
  EXPECT_EQ(c.late_trigger_value, 100000);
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
  c.stop_rule = "never";
  EXPECT_THROW(c.validate(), std::invalid_argument);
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
  c.alpha_strategy = "auto";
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
      EXPECT_EQ(c.actor_activation, "tanh") << algo << " " << p;
      EXPECT_EQ(c.critic_activation, "leaky_relu") << algo << " " << p;
      EXPECT_EQ(c.actorActivation(), cemsac::nn::Activation::kTanh);
    }
    const auto td3 = TrainerConfig::defaults("cem_td3", p).td3Config();
    EXPECT_EQ(td3.actor_activation, cemsac::nn::Activation::kTanh);
    EXPECT_EQ(td3.critic_activation, cemsac::nn::Activation::kLeakyRelu);
    for (const char* algo : {"sac", "cem_sac"}) {
      const TrainerConfig c = TrainerConfig::defaults(algo, p);
      EXPECT_EQ(c.actor_activation, "relu") << algo << " " << p;
      EXPECT_EQ(c.critic_activation, "relu") << algo << " " << p;
    }
  }
  TrainerConfig c = TrainerConfig::defaults("cem_td3", "paper");
  c.critic_activation = "sigmoid";
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(
        m.find("parameter 'critic_activation' = 'sigmoid' is not allowed: it must be one of relu, tanh, leaky_relu"),
        std::string::npos)
        << m;
  }
  c = TrainerConfig::defaults("cem_td3", "paper");
  c.actor_activation = "relu";  // any activation is accepted for the deterministic actor
  EXPECT_NO_THROW(c.validate());
  for (const char* algo : {"sac", "cem_sac"}) {
    TrainerConfig s = TrainerConfig::defaults(algo, "paper");
    s.actor_activation = "tanh";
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
    s.critic_activation = "leaky_relu";
    EXPECT_THROW(s.validate(), std::invalid_argument) << algo;
  }
}

// reference_code: both published codes' sepCEM.tell, cov = 1/Ne * w @ (z * z) + damp with damp
// decayed first, for CEM, CEM-TD3 and CEM-SAC; paper: the paper's rule and eps_t.
TEST(TrainerConfig, CemVarianceRuleAndEpsOrderPerProfile) {
  for (const char* algo : {"cem", "cem_td3", "cem_sac"}) {
    const TrainerConfig paper = TrainerConfig::defaults(algo, "paper");
    EXPECT_EQ(paper.variance_rule, "paper") << algo;
    EXPECT_EQ(paper.eps_order, "add_then_decay") << algo;
    EXPECT_EQ(paper.cemConfig().variance_rule, cemsac::es::VarianceRule::kPaper) << algo;
    EXPECT_EQ(paper.cemConfig().eps_order, cemsac::es::EpsOrder::kAddThenDecay) << algo;
    const TrainerConfig code = TrainerConfig::defaults(algo, "reference_code");
    EXPECT_EQ(code.variance_rule, "cemrl_code") << algo;
    EXPECT_EQ(code.eps_order, "decay_then_add") << algo;
    EXPECT_EQ(code.cemConfig().variance_rule, cemsac::es::VarianceRule::kCemRlCode) << algo;
    EXPECT_EQ(code.cemConfig().eps_order, cemsac::es::EpsOrder::kDecayThenAdd) << algo;
  }
  TrainerConfig c = TrainerConfig::defaults("cem", "paper");
  c.eps_order = "decay_first";
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("'eps_order' = 'decay_first' is not allowed: it must be one of add_then_decay, "
                                   "decay_then_add"),
        std::string::npos)
        << e.what();
  }
}

TEST(TrainerConfig, GemmBackendAndPrecisionAreValidatedAndRecorded) {
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  EXPECT_EQ(c.gemm_backend, "auto");
  EXPECT_EQ(c.precision, "fp32");
  bool listed_backend = false, listed_precision = false;
  for (const auto& [k, v] : c.entries()) {
    listed_backend = listed_backend || (k == "gemm_backend" && v == "auto");
    listed_precision = listed_precision || (k == "precision" && v == "fp32");
  }
  EXPECT_TRUE(listed_backend && listed_precision);
  c.gemm_backend = "mkl";
  try {
    c.validate();
    ADD_FAILURE() << "gemm_backend = mkl accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gemm_backend"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("onednn"), std::string::npos) << e.what();
  }
  c.gemm_backend = "openblas";
  c.precision = "bf16";
  try {
    c.validate();
    ADD_FAILURE() << "openblas + bf16 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("precision"), std::string::npos) << e.what();
  }
  c.gemm_backend = "onednn";
  EXPECT_NO_THROW(c.validate());
  const auto g = c.gemmConfig();
  EXPECT_EQ(g.backend, cemsac::nn::GemmBackend::kOneDnn);
  EXPECT_EQ(g.precision, cemsac::nn::Precision::kBf16);
  // a checkpoint's entries give back the same choice
  const TrainerConfig back = TrainerConfig::fromEntries(c.entries());
  EXPECT_EQ(back.gemm_backend, "onednn");
  EXPECT_EQ(back.precision, "bf16");
}
