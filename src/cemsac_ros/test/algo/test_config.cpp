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
