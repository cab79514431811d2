// The algorithm registry (algo/algorithm.hpp): the shipped algorithms are its records, an
// unknown algo is an error naming the known ones, and an algorithm that exists only in this test
// is registered with one call and then trains, checkpoints and resumes like a shipped one
// (docs/extending.md, "An algorithm", walks through the same record).
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "cemsac/algo/algorithm.hpp"
#include "cemsac/algo/policies.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/fake_env.hpp"
#include "cemsac/util/binary_io.hpp"

namespace cemsac::algo {
namespace {

// A test-only algorithm: each runGeneration() is one counted, stored episode of uniform random actions,
// then a learning-curve point of the policy that always acts with the middle of the box. It
// learns nothing; it shows what an algorithm has to provide.
class MiddleActionTrainer : public Trainer {
 public:
  MiddleActionTrainer(const TrainerConfig& config, Env& env) : Trainer(config, env) {}

  GenerationStats runGeneration() override {
    GenerationStats stats = beginStats();
    EpisodeOptions o;
    o.kind = "train";
    const EpisodeResult r = runEpisode(randomPolicy(), o);
    reportFitness(0, "rl", r.ret, r.length);
    ++episodes_run_;
    const CurvePoint c = evaluate(evaluationPolicy("middle"));
    finishGeneration(stats, &c);
    return stats;
  }

  PolicyFn evaluationPolicy(const std::string& which) const override {
    if (which != "middle") unknownPolicy(which, config_.algo, "middle");
    const EnvSpec spec = spec_;
    return [spec](int, const double*, double* a, Rng&) {
      for (int i = 0; i < spec.act_dim; ++i) a[i] = 0.5 * (spec.action_low[i] + spec.action_high[i]);
    };
  }

  int64_t episodesRun() const { return episodes_run_; }

 protected:
  void saveState(std::ostream& os) const override {
    util::io::writeHeader(os, "MIDTRN", 1);
    util::io::writePod(os, episodes_run_);
  }
  void loadState(std::istream& is) override {
    util::io::readHeader(is, "MIDTRN", 1, "middle-action trainer checkpoint");
    episodes_run_ = util::io::readPod<int64_t>(is, "middle-action episodes");
  }

 private:
  int64_t episodes_run_ = 0;
};

// Its record: what it changes of TrainerConfig's initialisers, what it refuses, its factory.
Algorithm middleActionAlgorithm() {
  Algorithm a("test_middle_action", "middle action (test)");
  a.uses_population = false;
  a.default_policy = "middle";
  a.set_defaults = [](Profile, TrainerConfig& c) {
    c.eval_episodes = 2;
    c.replay_capacity = 1000;
  };
  a.check = [](const TrainerConfig& c) {
    if (c.warmup_steps != 0) throw std::invalid_argument("parameter 'warmup_steps' must be 0 for test_middle_action");
  };
  a.make = trainerOf<MiddleActionTrainer>;
  return a;
}

// Registered once for the whole test program (the registry has no removal: a run never needs one).
void registerOnce() {
  static const bool done = [] {
    registerAlgorithm(middleActionAlgorithm());
    return true;
  }();
  (void)done;
}

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(AlgorithmRegistry, ShipsTheFourAlgorithmsInTheirOrder) {
  const auto& names = algorithmNames();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4),
            (std::vector<std::string>{"cem_sac", "sac", "cem", "cem_td3"}));
  EXPECT_EQ(&TrainerConfig::algos(), &names);
  EXPECT_FALSE(findAlgorithm("cem").uses_replay);
  EXPECT_FALSE(findAlgorithm("sac").uses_population);
  EXPECT_EQ(findAlgorithm("sac").default_policy, "actor");
  EXPECT_EQ(findAlgorithm("cem_td3").default_policy, "mean");
}

TEST(AlgorithmRegistry, AnUnknownAlgorithmIsAnErrorNamingTheKnownOnes) {
  const std::string by_name = thrown([] { TrainerConfig::defaults("cem_sacc", "paper"); });
  EXPECT_NE(by_name.find("unknown algo 'cem_sacc': valid algos are cem_sac, sac, cem, cem_td3"), std::string::npos)
      << by_name;
  // a configuration built by hand with a name the registry does not hold: validate() and
  // makeTrainer() refuse it (before, makeTrainer made any unknown algorithm a CEM-TD3 run)
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  c.algo = "ppo";
  const std::string by_validate = thrown([&] { c.validate(); });
  EXPECT_NE(by_validate.find("parameter 'algo' = 'ppo' is not allowed: it must be one of cem_sac, sac, cem, cem_td3"),
            std::string::npos)
      << by_validate;
  FakeEnv env;
  const std::string by_make = thrown([&] { makeTrainer(c, env); });
  EXPECT_NE(by_make.find("'ppo'"), std::string::npos) << by_make;
  EXPECT_NE(thrown([] { findAlgorithm(""); }).find("valid algos are cem_sac"), std::string::npos);
}

TEST(AlgorithmRegistry, RefusesADuplicateOrABadName) {
  Algorithm a = middleActionAlgorithm();
  a.name = "sac";
  EXPECT_NE(thrown([&] { registerAlgorithm(a); }).find("registered already"), std::string::npos);
  a.name = "Bad-Name";
  EXPECT_NE(thrown([&] { registerAlgorithm(a); }).find("not allowed"), std::string::npos);
  a.name = "no_factory";
  a.make = nullptr;
  EXPECT_NE(thrown([&] { registerAlgorithm(a); }).find("needs set_defaults and make"), std::string::npos);
}

TEST(AlgorithmRegistry, ATestOnlyAlgorithmTrainsChecksAndResumesLikeAShippedOne) {
  registerOnce();
  const auto& names = TrainerConfig::algos();
  EXPECT_NE(std::find(names.begin(), names.end(), "test_middle_action"), names.end());

  // its defaults: TrainerConfig's initialisers with its own changes
  TrainerConfig c = TrainerConfig::defaults("test_middle_action", "reference_code");
  EXPECT_EQ(c.algo, "test_middle_action");
  EXPECT_EQ(c.eval_episodes, 2);
  EXPECT_EQ(c.budget, TrainerConfig{}.budget);
  // its own check runs in validate()
  TrainerConfig warm = c;
  warm.warmup_steps = 10;
  EXPECT_NE(thrown([&] { warm.validate(); }).find("warmup_steps"), std::string::npos);
  // the configuration round trip a checkpoint and the run bag rely on
  EXPECT_EQ(TrainerConfig::fromEntries(c.entries()).entries(), c.entries());
  EXPECT_NE(c.documentedYaml().find("test_middle_action"), std::string::npos);

  c.budget = 100;
  c.seed = 4;
  FakeEnvConfig f;
  f.episode_length = 20;
  FakeEnv env(f);
  auto t = makeTrainer(c, env);
  ASSERT_NE(dynamic_cast<MiddleActionTrainer*>(t.get()), nullptr);
  ASSERT_NE(t->replay(), nullptr);  // uses_replay: the base trainer built its buffer
  t->runGeneration();
  t->runGeneration();
  std::stringstream ckpt;
  t->save(ckpt);
  while (!t->done()) t->runGeneration();
  // random episodes end early when they stray (FakeEnv terminates): the last one crosses the budget
  EXPECT_GE(t->totalSteps(), 100);
  EXPECT_EQ(t->replay()->size(), t->totalSteps());  // every counted step stored
  EXPECT_EQ(static_cast<int64_t>(t->curve().size()), t->generation());

  // resumed from the checkpoint after two steps, it ends where the first run ended
  FakeEnv env2(f);
  auto resumed = makeTrainer(c, env2);
  resumed->load(ckpt);
  EXPECT_EQ(static_cast<MiddleActionTrainer&>(*resumed).episodesRun(), 2);
  while (!resumed->done()) resumed->runGeneration();
  EXPECT_EQ(resumed->stateChecksum(), t->stateChecksum());
  EXPECT_EQ(resumed->curve().back().return_mean, t->curve().back().return_mean);
}

}  // namespace
}  // namespace cemsac::algo
