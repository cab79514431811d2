// What the configuration's network and CEM options become inside the trainers: CEM-RL's hidden
// activations (tanh actor, leaky ReLU critics) for CEM and CEM-TD3, ReLU for SAC and CEM-SAC,
// and the published code's CEM variance rule and eps order under profile reference_code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cemsac/algo/cem_sac_trainer.hpp"
#include "cemsac/algo/cem_td3_trainer.hpp"
#include "cemsac/algo/cem_trainer.hpp"
#include "cemsac/algo/sac_trainer.hpp"
#include "cemsac/env/fake_env.hpp"

using namespace cemsac;
using namespace cemsac::algo;

namespace {

TrainerConfig small(const std::string& algo, const std::string& profile) {
  TrainerConfig c = TrainerConfig::defaults(algo, profile);
  c.hidden = {16, 16};
  c.batch_size = 16;
  c.learning_starts = 16;
  c.replay_capacity = 1000;
  c.seed = 2;
  return c;
}

}  // namespace

TEST(TrainerNetworks, CemTd3HasCemRlActivationsInBothProfiles) {
  for (const char* profile : {"paper", "reference_code"}) {
    FakeEnv env;
    CemTd3Trainer t(small("cem_td3", profile), env);
    EXPECT_EQ(t.td3().actor().net().activation(), nn::Activation::kTanh) << profile;
    EXPECT_EQ(t.td3().critics().net().activation(), nn::Activation::kLeakyRelu) << profile;
  }
  // the option reaches the networks (not a constant of the trainer)
  TrainerConfig c = small("cem_td3", "paper");
  c.actor_activation = nn::Activation::kRelu;
  c.critic_activation = nn::Activation::kTanh;
  FakeEnv env;
  CemTd3Trainer t(c, env);
  EXPECT_EQ(t.td3().actor().net().activation(), nn::Activation::kRelu);
  EXPECT_EQ(t.td3().critics().net().activation(), nn::Activation::kTanh);
}

// The CEM trainer's mean policy acts as a tanh network of the mean genome, not as a ReLU one.
TEST(TrainerNetworks, CemMeanPolicyIsATanhNetwork) {
  FakeEnv env;
  const TrainerConfig c = small("cem", "paper");
  CemTrainer t(c, env);
  const std::vector<float> mean = t.cem().meanGenome();
  const EnvSpec& spec = env.spec();
  const rl::ActionBox box{spec.action_low, spec.action_high};
  rl::DeterministicActor tanh_actor(spec.obs_dim, box, c.hidden, nn::Activation::kTanh);
  rl::DeterministicActor relu_actor(spec.obs_dim, box, c.hidden, nn::Activation::kRelu);
  rl::DeterministicPolicy with_tanh(tanh_actor, mean.data()), with_relu(relu_actor, mean.data());
  const Trainer::PolicyFn policy = t.evaluationPolicy("mean");
  Rng rng(1);
  double max_relu_diff = 0;
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> obs(spec.obs_dim);
    for (double& o : obs) o = rng.uniform(-2, 2);
    std::vector<double> a(spec.act_dim), at(spec.act_dim), ar(spec.act_dim);
    policy(0, obs.data(), a.data(), rng);
    with_tanh.act(obs.data(), at.data());
    with_relu.act(obs.data(), ar.data());
    for (int j = 0; j < spec.act_dim; ++j) {
      EXPECT_EQ(a[j], at[j]);
      max_relu_diff = std::max(max_relu_diff, std::fabs(a[j] - ar[j]));
    }
  }
  EXPECT_GT(max_relu_diff, 1e-4);  // control: the activation changes the actions
}

TEST(TrainerNetworks, SacAndCemSacStayRelu) {
  for (const char* profile : {"paper", "reference_code"}) {
    FakeEnv e1, e2;
    SacTrainer sac(small("sac", profile), e1);
    EXPECT_EQ(sac.sac().actor().net().activation(), nn::Activation::kRelu) << profile;
    EXPECT_EQ(sac.sac().critics().net().activation(), nn::Activation::kRelu) << profile;
    CemSacTrainer cs(small("cem_sac", profile), e2);
    EXPECT_EQ(cs.sac().critics().net().activation(), nn::Activation::kRelu) << profile;
  }
}

// reference_code: the published codes' sepCEM.tell (1/Ne on the first term, eps decayed before
// it is added) for all three CEM-based algorithms; paper: the paper's rule and eps_t.
TEST(TrainerNetworks, CemVarianceRuleAndEpsOrderPerProfile) {
  for (const char* algo : {"cem", "cem_td3", "cem_sac"}) {
    for (const char* profile : {"paper", "reference_code"}) {
      const bool code = std::string(profile) == "reference_code";
      FakeEnv env;
      const TrainerConfig c = small(algo, profile);
      std::unique_ptr<Trainer> t = makeTrainer(c, env);
      const es::CemConfig* cem = nullptr;
      if (auto* p = dynamic_cast<CemTrainer*>(t.get())) cem = &p->cem().config();
      if (auto* p = dynamic_cast<CemTd3Trainer*>(t.get())) cem = &p->cem().config();
      if (auto* p = dynamic_cast<CemSacTrainer*>(t.get())) cem = &p->cem().config();
      ASSERT_NE(cem, nullptr) << algo;
      EXPECT_EQ(cem->variance_rule, code ? es::VarianceRule::kCemRlCode : es::VarianceRule::kPaper)
          << algo << " " << profile;
      EXPECT_EQ(cem->eps_order, code ? es::EpsOrder::kDecayThenAdd : es::EpsOrder::kAddThenDecay)
          << algo << " " << profile;
    }
  }
}

// actor_stochastic (and CEM-SAC's mean_stochastic) sample a ~ pi(.|obs) from the episode's noise
// stream: reproducible from the stream, inside the box, and not the deterministic action.
TEST(TrainerNetworks, StochasticPoliciesSampleTheGaussianActor) {
  for (const char* algo : {"sac", "cem_sac"}) {
    FakeEnv env;
    std::unique_ptr<Trainer> t = makeTrainer(small(algo, "reference_code"), env);
    const EnvSpec& spec = env.spec();
    std::vector<std::string> pairs = {"actor"};
    if (std::string(algo) == "cem_sac") pairs.push_back("mean");
    for (const std::string& which : pairs) {
      const Trainer::PolicyFn det = t->evaluationPolicy(which);
      const Trainer::PolicyFn sto = t->evaluationPolicy(which + "_stochastic");
      std::vector<double> obs(spec.obs_dim, 0.3), a_det(spec.act_dim), a1(spec.act_dim), a2(spec.act_dim),
          a3(spec.act_dim);
      Rng unused(0), r1(5), r2(5), r3(6);
      det(0, obs.data(), a_det.data(), unused);
      sto(0, obs.data(), a1.data(), r1);
      sto(0, obs.data(), a2.data(), r2);
      sto(0, obs.data(), a3.data(), r3);
      EXPECT_EQ(a1, a2) << algo << " " << which;  // the stream decides
      EXPECT_NE(a1, a3) << algo << " " << which;
      EXPECT_NE(a1, a_det) << algo << " " << which;
      for (int j = 0; j < spec.act_dim; ++j) {
        EXPECT_GE(a1[j], spec.action_low[j]);
        EXPECT_LE(a1[j], spec.action_high[j]);
      }
    }
  }
  // the deterministic algorithms have no sampled policy, and say which they have
  FakeEnv env;
  std::unique_ptr<Trainer> cem = makeTrainer(small("cem", "reference_code"), env);
  try {
    cem->evaluationPolicy("actor_stochastic");
    ADD_FAILURE() << "cem has no stochastic policy";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown policy 'actor_stochastic' for cem"), std::string::npos) << e.what();
  }
}
