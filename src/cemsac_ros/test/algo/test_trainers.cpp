// Trainer logic on the fake env, in milliseconds: step accounting of every algorithm, the CEM-SAC
// stop rules and update schedule, selection of the top N/2 of the merged population, evaluation
// not counted, batched = one-by-one evaluation, recovery from a vanishing env, exact resume from
// a checkpoint, and interruption.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "cemsac/algo/cem_sac.hpp"
#include "cemsac/algo/cem_td3.hpp"
#include "cemsac/algo/cem_trainer.hpp"
#include "cemsac/algo/fake_env.hpp"
#include "cemsac/algo/sac_trainer.hpp"

using namespace cemsac::algo;

namespace {

// Small networks and buffers so that every test runs in well under a second.
TrainerConfig small(const std::string& algo, const std::string& profile = "paper") {
  TrainerConfig c = TrainerConfig::defaults(algo, profile);
  c.hidden = {16, 16};
  c.batch_size = 16;
  c.learning_starts = 16;
  c.replay_capacity = 100000;
  c.eval_episodes = 3;
  c.budget = 600;
  c.seed = 3;
  if (algo == "sac") {
    c.warmup_steps = 50;
    c.eval_every = 100;
  }
  if (algo == "cem_td3") c.td3_start_steps = 100;
  return c;
}

FakeEnvConfig fake(int slots = 1, double bound = 1.0) {
  FakeEnvConfig f;
  f.num_slots = slots;
  f.bound = bound;
  return f;
}

// Records every event in order.
struct Log : TrainerObserver {
  std::vector<EpisodeEvent> episodes;
  std::vector<FitnessEvent> fitness;
  std::vector<CurvePoint> curve;
  std::vector<std::string> warnings;
  void onEpisode(const EpisodeEvent& e) override { episodes.push_back(e); }
  void onFitness(const FitnessEvent& e) override { fitness.push_back(e); }
  void onCurve(const CurvePoint& c) override { curve.push_back(c); }
  void onWarning(const std::string& w) override { warnings.push_back(w); }
  int64_t lengthOf(std::initializer_list<const char*> kinds) const {
    int64_t n = 0;
    for (const auto& e : episodes)
      for (const char* k : kinds)
        if (e.kind == k) n += e.length;
    return n;
  }
};

template <class T>
bool bitEqual(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

std::vector<float> sacActor(const CemSacTrainer& t) {
  return {t.sac().actorParameters(), t.sac().actorParameters() + t.sac().actorParamCount()};
}

}  // namespace

// --- accounting ------------------------------------------------------------------------------------

TEST(CemSacTrainer, CountsCemTrainingAndScoringEpisodesButNotEvaluation) {
  FakeEnv env(fake());
  CemSacTrainer t(small("cem_sac"), env);
  Log log;
  t.setObserver(&log);
  const StepStats s = t.step();
  EXPECT_EQ(s.steps, log.lengthOf({"cem", "rl_train", "rl_score"}));
  EXPECT_EQ(t.totalSteps(), s.steps);
  EXPECT_EQ(s.uncounted_steps, log.lengthOf({"eval"}));
  EXPECT_GT(log.lengthOf({"eval"}), 0);
  // everything counted is stored, nothing else
  EXPECT_EQ(t.replay()->size(), t.totalSteps());
  ASSERT_EQ(log.curve.size(), 1u);
  EXPECT_EQ(log.curve[0].total_steps, t.totalSteps());
  EXPECT_EQ(log.curve[0].num_episodes, 3);
  // 5 CEM fitnesses, then one per trained clone
  ASSERT_GE(log.fitness.size(), 6u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(log.fitness[i].origin, "cem");
  for (size_t i = 5; i < log.fitness.size(); ++i) EXPECT_EQ(log.fitness[i].origin, "rl");
  EXPECT_TRUE(s.evaluated);
  EXPECT_EQ(s.generation, 1);
}

TEST(CemSacTrainer, BeatCemStopRuleAndTheMergedSelection) {
  FakeEnv env(fake());
  TrainerConfig c = small("cem_sac");
  c.budget = 3000;
  CemSacTrainer t(c, env);
  Log log;
  t.setObserver(&log);
  t.step();
  // walk the episodes: after the 5 CEM episodes, each clone runs (rl_train, rl_score) pairs
  const auto& ep = log.episodes;
  size_t k = 0;
  std::vector<double> f_cem;
  for (; k < ep.size() && ep[k].kind == "cem"; ++k) f_cem.push_back(ep[k].ret);
  ASSERT_EQ(f_cem.size(), 5u);
  for (int clone = 0; clone < 5; ++clone) {
    int pairs = 0;
    double score = 0;
    for (;;) {
      ASSERT_LT(k + 1, ep.size());
      ASSERT_EQ(ep[k].kind, "rl_train") << "clone " << clone << " pair " << pairs;
      ASSERT_EQ(ep[k + 1].kind, "rl_score");
      score = ep[k + 1].ret;
      k += 2;
      ++pairs;
      const bool beat = score > f_cem[clone];
      if (beat || pairs == 5) break;  // 20-step episodes never reach the 5000-step actor budget
      ASSERT_FALSE(beat);
    }
    EXPECT_TRUE(score > f_cem[clone] || pairs == 5) << "clone " << clone;
    EXPECT_EQ(log.fitness[5 + clone].fitness, score);
  }
  // the CEM update used the top 5 of the 10 merged individuals, with the log weights
  const auto& pop = t.lastPopulation();
  const auto& fit = t.lastFitness();
  ASSERT_EQ(pop.size(), 10u);
  std::vector<int> order(10);
  for (int i = 0; i < 10; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fit[a] > fit[b]; });
  const auto w = cemsac::es::SepCem::weights(5);
  for (size_t d = 0; d < t.cem().dim(); d += 97) {
    double mu = 0;
    for (int i = 0; i < 5; ++i) mu += w[i] * pop[order[i]][d];
    EXPECT_NEAR(t.cem().mean()[d], mu, 1e-6) << d;
  }
}

TEST(CemSacTrainer, BlocksRuleOfTheReferenceCode) {
  FakeEnv env(fake());
  TrainerConfig c = small("cem_sac", "reference_code");
  c.warmup_steps = 40;
  c.actor_step_budget = 100;
  c.budget = 5000;
  CemSacTrainer t(c, env);
  Log log;
  t.setObserver(&log);
  t.step();
  const auto& ep = log.episodes;
  size_t k = 0;
  while (ep[k].kind == "warmup") ++k;
  // whole random episodes until at least 40 transitions are stored
  const int64_t warm = log.lengthOf({"warmup"});
  EXPECT_GE(warm, 40);
  EXPECT_LT(warm - ep[k - 1].length, 40);
  EXPECT_EQ(t.totalSteps(), log.lengthOf({"cem", "rl_train", "rl_score"}));  // warm-up not counted
  std::vector<double> f_cem;
  for (; ep[k].kind == "cem"; ++k) f_cem.push_back(ep[k].ret);
  ASSERT_EQ(f_cem.size(), 5u);
  for (int clone = 0; clone < 5; ++clone) {
    int trained = 0;
    for (;;) {
      for (int b = 0; b < 3; ++b, ++k) {
        ASSERT_EQ(ep[k].kind, "rl_train") << "clone " << clone;
        trained += ep[k].length;
      }
      ASSERT_EQ(ep[k].kind, "rl_score");
      const double score = ep[k++].ret;
      if (score >= 1.3 * f_cem[clone] || trained >= 100) break;
    }
  }
}

TEST(CemSacTrainer, UpdateScheduleTwoThenThreeAtTenPercentOfTheBuffer) {
  FakeEnv env(fake());
  TrainerConfig c = small("cem_sac");
  c.replay_capacity = 1000;  // the switch at 100 stored transitions
  CemSacTrainer t(c, env);
  Log log;
  t.setObserver(&log);
  EXPECT_EQ(t.updatesPerStep(), 2);
  t.step();
  EXPECT_EQ(t.updatesPerStep(), 3);
  // replay the accounting: each training step stores one transition, then updates
  int64_t size = 0, expected = 0;
  for (const auto& e : log.episodes) {
    if (e.kind == "eval") continue;
    for (int i = 0; i < e.length; ++i) {
      ++size;
      if (e.kind == "rl_train" && size >= c.learning_starts) expected += size >= 100 ? 3 : 2;
    }
  }
  EXPECT_EQ(t.updates(), expected);
}

TEST(SacTrainer, WarmupUncountedEvaluationEveryEvalEvery) {
  FakeEnv env(fake());
  SacTrainer t(small("sac"), env);
  Log log;
  t.setObserver(&log);
  StepStats s = t.step();
  // whole random episodes until at least 50 transitions are stored
  const int64_t warm = log.lengthOf({"warmup"});
  size_t last_warm = 0;
  while (log.episodes[last_warm + 1].kind == "warmup") ++last_warm;
  EXPECT_GE(warm, 50);
  EXPECT_LT(warm - log.episodes[last_warm].length, 50);
  EXPECT_EQ(t.totalSteps(), log.lengthOf({"train"}));
  EXPECT_GE(t.totalSteps(), 100);
  EXPECT_LT(t.totalSteps(), 120);  // stops at the first episode end past the eval point
  EXPECT_EQ(t.replay()->size(), warm + t.totalSteps());
  EXPECT_EQ(t.updates(), t.totalSteps());  // one update per step, the buffer is past learning_starts
  ASSERT_TRUE(s.evaluated);
  size_t train_episodes = 0;
  for (const auto& e : log.episodes) train_episodes += e.kind == "train";
  EXPECT_EQ(log.fitness.size(), train_episodes);
  while (!t.done()) s = t.step();
  EXPECT_GE(t.totalSteps(), 600);
  EXPECT_EQ(log.curve.size(), t.curve().size());
  for (size_t i = 1; i < log.curve.size(); ++i) EXPECT_GT(log.curve[i].total_steps, log.curve[i - 1].total_steps);
}

TEST(CemTrainer, EvaluatesTheWholePopulationAndStoresNothing) {
  FakeEnv env(fake());
  CemTrainer t(small("cem"), env);
  Log log;
  t.setObserver(&log);
  const StepStats s = t.step();
  EXPECT_EQ(log.fitness.size(), 10u);
  EXPECT_EQ(s.steps, log.lengthOf({"cem"}));
  EXPECT_EQ(t.replay(), nullptr);
  EXPECT_EQ(s.updates, 0);
}

TEST(CemTd3Trainer, CriticAndActorUpdateCountsFollowActorSteps) {
  FakeEnv env(fake());
  TrainerConfig c = small("cem_td3");
  c.budget = 2000;
  CemTd3Trainer t(c, env);
  Log log;
  t.setObserver(&log);
  int64_t prev_steps = 0;
  for (int g = 0; g < 4; ++g) {
    const int64_t before = t.totalSteps();
    const StepStats s = t.step();
    const bool learned = before >= c.td3_start_steps && prev_steps > 0;
    // N/2 individuals x ((2 * actor_steps) / N critic updates + actor_steps actor updates)
    const int64_t expected = learned ? 5 * (2 * prev_steps / 10 + prev_steps) : 0;
    EXPECT_EQ(s.updates, expected) << "generation " << g;
    prev_steps = s.steps;
    EXPECT_EQ(t.replay()->size(), t.totalSteps());
  }
  // once learning, the first five are reported as trained
  EXPECT_EQ(log.fitness[log.fitness.size() - 10].origin, "rl");
  EXPECT_EQ(log.fitness.back().origin, "cem");
}

TEST(Trainers, EveryAlgorithmActsInsideANarrowBox) {
  // the fake env throws on an action outside [-0.4, 0.4]: the Humanoid box
  for (const char* algo : {"cem_sac", "sac", "cem", "cem_td3"}) {
    FakeEnv env(fake(1, 0.4));
    TrainerConfig c = small(algo);
    c.budget = 300;
    auto t = makeTrainer(c, env);
    EXPECT_NO_THROW({
      while (!t->done()) t->step();
    }) << algo;
  }
}

// --- determinism, batching, recovery, resume -------------------------------------------------------

TEST(Trainers, BatchedEvaluationEqualsOneByOne) {
  for (const char* algo : {"cem_sac", "cem", "cem_td3"}) {
    FakeEnv one(fake(1)), five(fake(5));
    auto a = makeTrainer(small(algo), one), b = makeTrainer(small(algo), five);
    for (int g = 0; g < 3 && !a->done(); ++g) {
      const StepStats sa = a->step(), sb = b->step();
      EXPECT_EQ(sa.total_steps, sb.total_steps) << algo;
      EXPECT_EQ(sa.curve.return_mean, sb.curve.return_mean) << algo;
    }
    const auto* ca = dynamic_cast<CemSacTrainer*>(a.get());
    if (ca) {
      EXPECT_TRUE(bitEqual(ca->cem().mean(), dynamic_cast<CemSacTrainer*>(b.get())->cem().mean()));
    }
  }
}

TEST(Trainers, SameSeedSameRunDifferentSeedDifferentRun) {
  FakeEnv e1, e2, e3;
  TrainerConfig c = small("cem_sac");
  CemSacTrainer a(c, e1), b(c, e2);
  c.seed = 4;
  CemSacTrainer d(c, e3);
  for (int g = 0; g < 2; ++g) {
    a.step();
    b.step();
    d.step();
  }
  EXPECT_TRUE(bitEqual(sacActor(a), sacActor(b)));
  EXPECT_TRUE(bitEqual(a.cem().mean(), b.cem().mean()));
  EXPECT_FALSE(bitEqual(a.cem().mean(), d.cem().mean()));
}

TEST(Trainers, AVanishedEnvIsWaitedForAndTheEpisodeRepeated) {
  // the env dies during the first CEM evaluation: nothing has learned yet, so the run must be
  // exactly the one without the outage
  FakeEnv clean(fake(1)), flaky(fake(1));
  flaky.failAtStepCall(37, 2);
  CemSacTrainer a(small("cem_sac"), clean), b(small("cem_sac"), flaky);
  Log log;
  b.setObserver(&log);
  const StepStats sa = a.step(), sb = b.step();
  EXPECT_EQ(sa.total_steps, sb.total_steps);
  EXPECT_TRUE(bitEqual(a.cem().mean(), b.cem().mean()));
  EXPECT_EQ(b.replay()->size(), b.totalSteps());
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("repeating the interrupted episode"), std::string::npos);

  // during SAC training: the partial transitions are dropped, the accounting stays exact
  FakeEnv flaky2(fake(5));
  flaky2.failAtStepCall(300, 0);
  CemSacTrainer c(small("cem_sac"), flaky2);
  Log log2;
  c.setObserver(&log2);
  c.step();
  EXPECT_EQ(c.totalSteps(), log2.lengthOf({"cem", "rl_train", "rl_score"}));
  EXPECT_EQ(c.replay()->size(), c.totalSteps());
}

TEST(Trainers, AnEnvThatNeverComesBackEndsTheRunWithAClearError) {
  FakeEnv env(fake());
  env.failAtStepCall(10, -1);
  CemSacTrainer t(small("cem_sac"), env);
  try {
    t.step();
    FAIL();
  } catch (const TrainerError& e) {
    EXPECT_NE(std::string(e.what()).find("did not come back"), std::string::npos) << e.what();
  }
}

TEST(Trainers, ResumeFromACheckpointContinuesExactly) {
  for (const char* algo : {"cem_sac", "sac", "cem", "cem_td3"}) {
    const TrainerConfig c = small(algo);
    FakeEnv e1, e2, e3;
    auto straight = makeTrainer(c, e1);
    for (int i = 0; i < 4; ++i) straight->step();

    auto first = makeTrainer(c, e2);
    first->step();
    first->step();
    std::stringstream ckpt;
    first->save(ckpt);
    auto resumed = makeTrainer(c, e3);
    resumed->load(ckpt);
    EXPECT_EQ(resumed->totalSteps(), first->totalSteps()) << algo;
    resumed->step();
    resumed->step();

    EXPECT_EQ(resumed->totalSteps(), straight->totalSteps()) << algo;
    EXPECT_EQ(resumed->updates(), straight->updates()) << algo;
    ASSERT_EQ(resumed->curve().size(), straight->curve().size()) << algo;
    for (size_t i = 0; i < straight->curve().size(); ++i) {
      EXPECT_EQ(resumed->curve()[i].return_mean, straight->curve()[i].return_mean) << algo << " point " << i;
      EXPECT_EQ(resumed->curve()[i].total_steps, straight->curve()[i].total_steps) << algo << " point " << i;
    }
    std::stringstream a, b;
    straight->save(a);
    resumed->save(b);
    // identical state, except the wall time
    EXPECT_EQ(a.str().size(), b.str().size()) << algo;
  }
}

TEST(Trainers, ACheckpointOfAnotherConfigurationIsRefused) {
  FakeEnv e1, e2;
  TrainerConfig c = small("cem_sac");
  CemSacTrainer a(c, e1);
  a.step();
  std::stringstream ckpt;
  a.save(ckpt);
  c.alpha = 0.2;
  c.budget = 5000;  // allowed to change
  CemSacTrainer b(c, e2);
  try {
    b.load(ckpt);
    FAIL();
  } catch (const TrainerError& e) {
    EXPECT_NE(std::string(e.what()).find("'alpha'"), std::string::npos) << e.what();
  }
  std::stringstream again;
  a.save(again);
  FakeEnv e3;
  auto other = makeTrainer(small("sac"), e3);
  EXPECT_THROW(other->load(again), TrainerError);
}

TEST(Trainers, StopFlagInterruptsAtTheNextEpisode) {
  FakeEnv env;
  CemSacTrainer t(small("cem_sac"), env);
  std::atomic<bool> stop{true};
  t.setStopFlag(&stop);
  EXPECT_THROW(t.step(), Interrupted);
}
