// Trainer logic on the fake env, in milliseconds: step accounting of every algorithm, the CEM-SAC
// stop rules and update schedule, selection of the top N/2 of the merged population, evaluation
// not counted, batched = one-by-one evaluation, recovery from a vanishing env, exact resume from
// a checkpoint, and interruption.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <map>
#include <sstream>
#include <type_traits>

#include "cemsac/algo/cem_sac_trainer.hpp"
#include "cemsac/algo/cem_td3_trainer.hpp"
#include "cemsac/algo/cem_trainer.hpp"
#include "cemsac/algo/sac_trainer.hpp"
#include "cemsac/env/fake_env.hpp"
#include "cemsac/util/binary_io.hpp"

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

// Records every event, and the order of episodes and fitness reports between them.
struct Log : TrainerObserver {
  std::vector<EpisodeEvent> episodes;
  std::vector<FitnessEvent> fitness;
  std::vector<CurvePoint> curve;
  std::vector<std::string> warnings;
  struct Entry {
    bool is_fitness;
    size_t index;  // into fitness or episodes
  };
  std::vector<Entry> timeline;
  void onEpisode(const EpisodeEvent& e) override {
    timeline.push_back({false, episodes.size()});
    episodes.push_back(e);
  }
  void onFitness(const FitnessEvent& e) override {
    timeline.push_back({true, fitness.size()});
    fitness.push_back(e);
  }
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

// A checkpoint's bytes with the wall times (the session's, and each curve point's) and the
// curve points' padding bytes zeroed: the fields that may differ between two identical runs.
// Walks the layout Trainer::save writes (a layout change makes it throw or unmask a time, and
// the comparison then fails: it never hides a difference of another field).
std::string maskWallTimes(const std::string& ckpt) {
  namespace util = cemsac::util;
  std::string out = ckpt;
  std::istringstream is(ckpt);
  const auto zero = [&out](std::streamoff pos, size_t n) { std::fill_n(out.begin() + pos, n, '\0'); };
  is.seekg(8 + 4);  // magic, version
  for (int i = 0; i < 2; ++i) util::io::readVector<char>(is, 1 << 20, "algo/env");
  util::io::readPod<int32_t>(is, "obs_dim");
  util::io::readPod<int32_t>(is, "act_dim");
  const uint64_t entries = util::io::readPod<uint64_t>(is, "entries");
  for (uint64_t i = 0; i < 2 * entries; ++i) util::io::readVector<char>(is, 1 << 20, "entry");
  for (int i = 0; i < 7; ++i) util::io::readPod<int64_t>(is, "counter");
  util::io::readPod<uint8_t>(is, "warmup flag");
  util::io::readPod<double>(is, "best fitness");
  zero(is.tellg(), sizeof(double));
  util::io::readPod<double>(is, "wall time");
  util::io::readPod<UpdateStats>(is, "update stats");
  const uint64_t points = util::io::readPod<uint64_t>(is, "curve length");
  // the bytes of a CurvePoint that belong to a field other than wall_time
  std::vector<bool> keep(sizeof(CurvePoint), false);
  const auto field = [&keep](size_t offset, size_t size) { std::fill_n(keep.begin() + offset, size, true); };
#define CEMSAC_FIELD(f) field(offsetof(CurvePoint, f), sizeof(CurvePoint::f))
  CEMSAC_FIELD(total_steps);
  CEMSAC_FIELD(generation);
  CEMSAC_FIELD(return_mean);
  CEMSAC_FIELD(return_std);
  CEMSAC_FIELD(return_min);
  CEMSAC_FIELD(return_max);
  CEMSAC_FIELD(num_episodes);
  CEMSAC_FIELD(best_fitness);
  CEMSAC_FIELD(cem_std_mean);
  CEMSAC_FIELD(updates);
#undef CEMSAC_FIELD
  const std::streamoff first = is.tellg();
  for (uint64_t p = 0; p < points; ++p) {
    for (size_t b = 0; b < sizeof(CurvePoint); ++b) {
      if (!keep[b]) zero(first + static_cast<std::streamoff>(p * sizeof(CurvePoint) + b), 1);
    }
  }
  return out;
}

template <class T>
bool sameBits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable<T>::value, "");
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Everything a run produced: its events, its curve and its final checkpoint.
struct RunRecord {
  Log log;
  std::vector<CurvePoint> curve;
  std::string checkpoint;
  void finish(Trainer& t) {
    curve = t.curve();
    std::stringstream ss;
    t.save(ss);
    checkpoint = maskWallTimes(ss.str());
  }
};

// "" when the two runs are equal bit for bit (wall times aside), else the first difference.
std::string firstDifference(const RunRecord& a, const RunRecord& b) {
  const auto& ea = a.log.episodes;
  const auto& eb = b.log.episodes;
  if (ea.size() != eb.size()) return "episode count " + std::to_string(ea.size()) + " vs " + std::to_string(eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    if (ea[i].slot != eb[i].slot || ea[i].episode != eb[i].episode || !sameBits(ea[i].ret, eb[i].ret) ||
        ea[i].length != eb[i].length || ea[i].terminated != eb[i].terminated || ea[i].truncated != eb[i].truncated ||
        ea[i].reason != eb[i].reason || ea[i].kind != eb[i].kind || ea[i].dropped != eb[i].dropped) {
      return "episode event " + std::to_string(i);
    }
  }
  const auto& fa = a.log.fitness;
  const auto& fb = b.log.fitness;
  if (fa.size() != fb.size()) return "fitness count " + std::to_string(fa.size()) + " vs " + std::to_string(fb.size());
  for (size_t i = 0; i < fa.size(); ++i) {
    if (fa[i].generation != fb[i].generation || fa[i].index != fb[i].index || fa[i].origin != fb[i].origin ||
        !sameBits(fa[i].fitness, fb[i].fitness) || fa[i].episode_length != fb[i].episode_length ||
        fa[i].total_steps != fb[i].total_steps) {
      return "fitness event " + std::to_string(i);
    }
  }
  for (const auto* pair : {&a.curve, &a.log.curve}) {
    const auto& ca = *pair;
    const auto& cb = pair == &a.curve ? b.curve : b.log.curve;
    if (ca.size() != cb.size()) return "curve length " + std::to_string(ca.size()) + " vs " + std::to_string(cb.size());
    for (size_t i = 0; i < ca.size(); ++i) {
      CurvePoint x = ca[i], y = cb[i];
      x.wall_time = y.wall_time = 0;
      if (x.total_steps != y.total_steps || x.generation != y.generation || !sameBits(x.return_mean, y.return_mean) ||
          !sameBits(x.return_std, y.return_std) || !sameBits(x.return_min, y.return_min) ||
          !sameBits(x.return_max, y.return_max) || x.num_episodes != y.num_episodes ||
          !sameBits(x.best_fitness, y.best_fitness) || !sameBits(x.cem_std_mean, y.cem_std_mean) ||
          !sameBits(x.updates, y.updates)) {
        return "curve point " + std::to_string(i);
      }
    }
  }
  if (a.checkpoint.size() != b.checkpoint.size()) {
    return "checkpoint size " + std::to_string(a.checkpoint.size()) + " vs " + std::to_string(b.checkpoint.size());
  }
  const auto mismatch = std::mismatch(a.checkpoint.begin(), a.checkpoint.end(), b.checkpoint.begin());
  if (mismatch.first != a.checkpoint.end()) {
    return "checkpoint byte " + std::to_string(mismatch.first - a.checkpoint.begin()) + " of " +
           std::to_string(a.checkpoint.size());
  }
  return "";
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
  const GenerationStats s = t.runGeneration();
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
  t.runGeneration();
  // The trainer reports each clone's fitness when its training stops, so the episodes between
  // two reports are that clone's (rl_train, rl_score) pairs: the stop rule is read off where
  // the trainer itself drew the line. Paper rule: stop at the first score above f_CEM, or after
  // max_training_episodes (the 5000-step actor budget is out of reach of 20-step episodes).
  const auto& tl = log.timeline;
  size_t k = 0;
  std::vector<double> f_cem;
  for (; k < tl.size() && !tl[k].is_fitness; ++k) {
    ASSERT_EQ(log.episodes[tl[k].index].kind, "cem");
    f_cem.push_back(log.episodes[tl[k].index].ret);
  }
  ASSERT_EQ(f_cem.size(), 5u);
  for (int i = 0; i < 5; ++i, ++k) {
    ASSERT_TRUE(k < tl.size() && tl[k].is_fitness);
    EXPECT_EQ(log.fitness[tl[k].index].origin, "cem");
    EXPECT_EQ(log.fitness[tl[k].index].fitness, f_cem[i]);
  }
  int stopped_by_score = 0, trained_more_than_once = 0;
  for (int clone = 0; clone < 5; ++clone) {
    std::vector<double> scores;
    for (; k < tl.size() && !tl[k].is_fitness; k += 2) {
      ASSERT_LT(k + 1, tl.size());
      ASSERT_FALSE(tl[k + 1].is_fitness) << "clone " << clone << ": a training episode without its score";
      ASSERT_EQ(log.episodes[tl[k].index].kind, "rl_train") << "clone " << clone;
      ASSERT_EQ(log.episodes[tl[k + 1].index].kind, "rl_score") << "clone " << clone;
      scores.push_back(log.episodes[tl[k + 1].index].ret);
    }
    ASSERT_LT(k, tl.size()) << "clone " << clone << " has no fitness report";
    const FitnessEvent& f = log.fitness[tl[k++].index];
    EXPECT_EQ(f.origin, "rl");
    EXPECT_EQ(f.index, 5 + clone);
    ASSERT_GE(scores.size(), 1u) << "clone " << clone;
    EXPECT_LE(static_cast<int64_t>(scores.size()), c.max_training_episodes) << "clone " << clone;
    // it went on only while its score did not beat f_CEM ...
    for (size_t p = 0; p + 1 < scores.size(); ++p) {
      EXPECT_LE(scores[p], f_cem[clone]) << "clone " << clone << " trained on after beating f_CEM at pair " << p;
    }
    // ... and it stopped for one of the two reasons, reporting its last score
    const bool beat = scores.back() > f_cem[clone];
    const bool at_limit = static_cast<int64_t>(scores.size()) == c.max_training_episodes;
    EXPECT_TRUE(beat || at_limit) << "clone " << clone << " stopped after " << scores.size() << " pairs";
    EXPECT_EQ(f.fitness, scores.back());
    stopped_by_score += beat;
    trained_more_than_once += scores.size() > 1;
  }
  EXPECT_EQ(k, tl.size() - 3) << "only the 3 evaluation episodes follow";
  // the seed exercises the rule: some clone beat f_CEM, some clone needed more than one pair
  EXPECT_GT(stopped_by_score, 0);
  EXPECT_GT(trained_more_than_once, 0);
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
  t.runGeneration();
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
  t.runGeneration();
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

// The two budget rules on a budget that ends inside the first generation: cut_generation
// (Algorithm 4, `paper`) stops the generation at the first clone or training episode that starts
// with the budget used, so fewer than N/2 clones report; finish_generation (the published code's
// check at the top of its loop, `reference_code`) trains, scores and merges every clone, updates
// the CEM and evaluates the mean, overshooting the budget, and starts no further generation.
TEST(CemSacTrainer, BudgetRulesOnABudgetThatEndsInsideAGeneration) {
  EXPECT_EQ(TrainerConfig::defaults("cem_sac", "paper").budget_rule, BudgetRule::kCutGeneration);
  EXPECT_EQ(TrainerConfig::defaults("cem_sac", "reference_code").budget_rule, BudgetRule::kFinishGeneration);
  for (const char* algo : {"cem", "cem_td3"}) {
    for (const char* profile : {"paper", "reference_code"}) {
      TrainerConfig c = TrainerConfig::defaults(algo, profile);
      EXPECT_EQ(c.budget_rule, BudgetRule::kFinishGeneration) << algo << " " << profile;
      c.budget_rule = BudgetRule::kCutGeneration;
      EXPECT_THROW(c.validate(), std::invalid_argument) << algo;  // they cannot cut a generation
    }
  }
  for (BudgetRule rule : {BudgetRule::kCutGeneration, BudgetRule::kFinishGeneration}) {
    FakeEnv env(fake());
    TrainerConfig c = small("cem_sac");
    c.budget = 150;  // 5 CEM episodes of at most 20 steps, then into the first clone's training
    c.budget_rule = rule;
    CemSacTrainer t(c, env);
    Log log;
    t.setObserver(&log);
    ASSERT_FALSE(t.done());
    const GenerationStats s = t.runGeneration();
    EXPECT_TRUE(t.done()) << toString(rule);
    EXPECT_EQ(t.generation(), 1);
    EXPECT_TRUE(s.evaluated);  // both rules end the generation with the CEM update and evaluation
    size_t clones = 0;
    for (const FitnessEvent& f : log.fitness) clones += f.origin == "rl";
    EXPECT_EQ(log.episodes.back().kind, "eval");  // the mean's evaluation comes last
    if (rule == BudgetRule::kCutGeneration) {
      EXPECT_LT(clones, 5u);
      // nothing started after the budget was used: it ends within the last episode
      int64_t counted = 0;
      for (const EpisodeEvent& e : log.episodes) {
        if (e.kind == "eval") continue;
        EXPECT_LT(counted, c.budget) << "an episode started with the budget used";
        counted += e.length;
      }
    } else {
      EXPECT_EQ(clones, 5u);
      EXPECT_GT(t.totalSteps(), c.budget);
      ASSERT_EQ(t.lastFitness().size(), 10u);  // N/2 samples and N/2 trained clones merged
    }
  }
}

// reference_code's 1 -> 2 updates per step happens at the first generation start with at least
// 0.1 x budget steps counted (esrl_trainer_v3.py: `env_step >= 0.1 * max_step` at the top of a
// generation), not at the step where the count passes it: a generation that crosses the mark
// keeps 1 update per step to its end.
TEST(CemSacTrainer, CodeScheduleSwitchesAtTheFirstGenerationStartPastTenPercentOfTheBudget) {
  TrainerConfig c = small("cem_sac", "reference_code");
  c.warmup_steps = 40;
  c.actor_step_budget = 100;
  c.budget = 1000000;
  int64_t first = 0;
  {
    FakeEnv env(fake());
    CemSacTrainer probe(c, env);
    probe.runGeneration();
    first = probe.totalSteps();  // the first generation's counted steps (independent of the budget)
  }
  // 0.1 x budget falls 50 steps before the first generation ends: past the last clone's last
  // scoring episode (20 steps) into its training episodes
  ASSERT_GT(first, 100);
  c.budget = 10 * (first - 50);
  FakeEnv env(fake());
  CemSacTrainer t(c, env);
  Log log;
  t.setObserver(&log);
  EXPECT_EQ(t.updatesPerStep(), 1);
  t.runGeneration();
  ASSERT_EQ(t.totalSteps(), first);
  EXPECT_EQ(t.updatesPerStep(), 1);  // past the mark, but no generation has started since
  const size_t episodes_of_first = log.episodes.size();
  const int64_t updates_of_first = t.updates();
  t.runGeneration();
  EXPECT_EQ(t.updatesPerStep(), 2);
  // replay the accounting: each stored step adds a transition, then rl_train steps update
  int64_t size = 0, expected = 0;
  for (size_t i = 0; i < log.episodes.size(); ++i) {
    const EpisodeEvent& e = log.episodes[i];
    if (e.kind == "eval") continue;
    for (int k = 0; k < e.length; ++k) {
      ++size;
      if (e.kind == "rl_train" && size >= c.learning_starts) expected += i < episodes_of_first ? 1 : 2;
    }
  }
  EXPECT_EQ(t.updates(), expected);
  // the paper's counted-steps trigger, for contrast, fires mid-generation
  TrainerConfig mid = c;
  mid.late_trigger = LateTrigger::kCountedSteps;
  mid.late_trigger_value = static_cast<double>(c.budget) / 10;
  FakeEnv env2(fake());
  CemSacTrainer m(mid, env2);
  m.runGeneration();
  EXPECT_EQ(m.updatesPerStep(), 2);
  EXPECT_GT(m.updates(), updates_of_first);  // its last training steps of the first generation updated twice
}

TEST(SacTrainer, WarmupUncountedEvaluationEveryEvalEvery) {
  FakeEnv env(fake());
  SacTrainer t(small("sac"), env);
  Log log;
  t.setObserver(&log);
  GenerationStats s = t.runGeneration();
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
  while (!t.done()) s = t.runGeneration();
  EXPECT_GE(t.totalSteps(), 600);
  EXPECT_EQ(log.curve.size(), t.curve().size());
  for (size_t i = 1; i < log.curve.size(); ++i) EXPECT_GT(log.curve[i].total_steps, log.curve[i - 1].total_steps);
}

TEST(CemTrainer, EvaluatesTheWholePopulationAndStoresNothing) {
  FakeEnv env(fake());
  CemTrainer t(small("cem"), env);
  Log log;
  t.setObserver(&log);
  const GenerationStats s = t.runGeneration();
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
    const GenerationStats s = t.runGeneration();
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
      while (!t->done()) t->runGeneration();
    }) << algo;
  }
}

// --- determinism, batching, recovery, resume -------------------------------------------------------

TEST(Trainers, BatchedEvaluationEqualsOneByOne) {
  for (const char* algo : {"cem_sac", "cem", "cem_td3"}) {
    FakeEnv one(fake(1)), five(fake(5));
    auto a = makeTrainer(small(algo), one), b = makeTrainer(small(algo), five);
    for (int g = 0; g < 3 && !a->done(); ++g) {
      const GenerationStats sa = a->runGeneration(), sb = b->runGeneration();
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
    a.runGeneration();
    b.runGeneration();
    d.runGeneration();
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
  const GenerationStats sa = a.runGeneration(), sb = b.runGeneration();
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
  c.runGeneration();
  EXPECT_EQ(c.totalSteps(), log2.lengthOf({"cem", "rl_train", "rl_score"}));
  EXPECT_EQ(c.replay()->size(), c.totalSteps());
}

// --- diverged steps ---------------------------------------------------------------------------------

namespace {

// Whether the buffer holds a transition from obs with action (as stored: float32).
bool holds(const cemsac::rl::ReplayBuffer& rb, const std::vector<double>& obs, const std::vector<double>& act,
           bool as_next = false) {
  for (int64_t i = 0; i < rb.size(); ++i) {
    const float* o = as_next ? rb.nextObs(i) : rb.obs(i);
    bool same = true;
    for (size_t j = 0; j < obs.size() && same; ++j) same = o[j] == static_cast<float>(obs[j]);
    for (size_t j = 0; j < act.size() && same && !as_next; ++j) same = rb.act(i)[j] == static_cast<float>(act[j]);
    if (same) return true;
  }
  return false;
}

void expectDroppedOnce(const Trainer& t, const FakeEnv& env, const Log& log, const GenerationStats& s,
                       int64_t stored_steps) {
  ASSERT_FALSE(env.divergedAction().empty()) << "the fake env did not diverge";
  EXPECT_EQ(t.droppedTransitions(), 1);
  EXPECT_EQ(s.dropped_transitions, 1);
  EXPECT_EQ(t.replay()->size(), stored_steps - 1) << "every stored step but the diverged one";
  EXPECT_FALSE(holds(*t.replay(), env.divergedObservation(), env.divergedAction()))
      << "the diverged transition is in the buffer";
  // the control of the search: the step before it, which ended in the observation the diverged
  // step started from, is there
  EXPECT_TRUE(holds(*t.replay(), env.divergedObservation(), {}, true));
  int diverged_episodes = 0;
  for (const auto& e : log.episodes) {
    const bool diverged = e.reason.rfind("diverged: ", 0) == 0;
    diverged_episodes += diverged;
    EXPECT_EQ(e.dropped, diverged ? 1 : 0) << e.kind << " episode " << e.episode;
    if (diverged) {
      EXPECT_TRUE(e.truncated && !e.terminated);
    }
  }
  EXPECT_EQ(diverged_episodes, 1);
}

}  // namespace

TEST(Trainers, ADivergedStepIsCountedButNotStored) {
  // one episode at a time (SAC's warm-up and training episodes)
  FakeEnv env(fake());
  env.divergeAtStepCall(7);
  SacTrainer t(small("sac"), env);
  Log log;
  t.setObserver(&log);
  const GenerationStats s = t.runGeneration();
  EXPECT_EQ(t.totalSteps(), log.lengthOf({"train"}));  // the diverged step was spent: it counts
  expectDroppedOnce(t, env, log, s, log.lengthOf({"warmup", "train"}));
}

TEST(Trainers, ADivergedStepOfAConcurrentPopulationIsNotStored) {
  // the population over 5 slots (transitions stored per episode once the group is done)
  FakeEnv env(fake(5));
  env.divergeAtStepCall(23);
  CemSacTrainer t(small("cem_sac"), env);
  Log log;
  t.setObserver(&log);
  const GenerationStats s = t.runGeneration();
  EXPECT_EQ(t.totalSteps(), log.lengthOf({"cem", "rl_train", "rl_score"}));
  expectDroppedOnce(t, env, log, s, t.totalSteps());
  ASSERT_EQ(log.episodes[0].kind, "cem");

  // and the count survives a checkpoint
  std::stringstream ckpt;
  t.save(ckpt);
  FakeEnv other(fake(5));
  CemSacTrainer resumed(small("cem_sac"), other);
  resumed.load(ckpt);
  EXPECT_EQ(resumed.droppedTransitions(), 1);
}

TEST(Trainers, ADivergedEvaluationStepDropsNothing) {
  // evaluation episodes are never stored: nothing to drop
  FakeEnv env(fake());
  CemTrainer t(small("cem"), env);
  Log log;
  t.setObserver(&log);
  t.runGeneration();
  const int64_t calls = env.stepCalls();
  FakeEnv env2(fake());
  env2.divergeAtStepCall(calls - 1);  // inside the last evaluation episode
  CemTrainer t2(small("cem"), env2);
  Log log2;
  t2.setObserver(&log2);
  const GenerationStats s = t2.runGeneration();
  ASSERT_FALSE(env2.divergedAction().empty());
  EXPECT_EQ(log2.episodes.back().kind, "eval");
  EXPECT_EQ(log2.episodes.back().reason.rfind("diverged: ", 0), 0u);
  EXPECT_EQ(t2.droppedTransitions(), 0);
  EXPECT_EQ(s.dropped_transitions, 0);
}

TEST(Trainers, AnOutageJustInsideEnvTimeoutIsWaitedOut) {
  TrainerConfig c = small("cem_sac");
  c.env_timeout = 10;
  FakeEnv clean(fake()), flaky(fake());
  flaky.failAtStepCall(10, 9.5);
  CemSacTrainer a(c, clean), b(c, flaky);
  const GenerationStats sa = a.runGeneration(), sb = b.runGeneration();
  EXPECT_EQ(sa.total_steps, sb.total_steps);
  EXPECT_TRUE(bitEqual(a.cem().mean(), b.cem().mean()));
}

TEST(Trainers, AnEnvThatDoesNotComeBackInTimeEndsTheRunWithAClearError) {
  // an outage longer than env_timeout, and one that never ends
  for (const double outage : {10.5, -1.0}) {
    TrainerConfig c = small("cem_sac");
    c.env_timeout = 10;
    FakeEnv env(fake());
    env.failAtStepCall(10, outage);
    CemSacTrainer t(c, env);
    try {
      t.runGeneration();
      ADD_FAILURE() << "outage " << outage << " s: the run went on";
    } catch (const TrainerError& e) {
      EXPECT_NE(std::string(e.what()).find("did not come back within 10 s"), std::string::npos) << e.what();
    }
  }
}

TEST(Trainers, ResumeFromACheckpointContinuesExactly) {
  // a run interrupted after k generations and resumed in a fresh trainer (fresh env) equals the
  // uninterrupted run bit for bit: every event, the curve and the final checkpoint's bytes
  // (wall times aside)
  constexpr int kGenerations = 4;
  for (const char* algo : {"cem_sac", "sac", "cem", "cem_td3"}) {
    TrainerConfig c = small(algo);
    c.budget = 100000;  // no budget stop within the generations compared
    FakeEnv e0;
    RunRecord straight;
    auto s = makeTrainer(c, e0);
    s->setObserver(&straight.log);
    for (int i = 0; i < kGenerations; ++i) s->runGeneration();
    straight.finish(*s);

    // k generations, a checkpoint, and the rest in a fresh trainer over a fresh env; without
    // the load (the negative control) the fresh trainer starts the run over
    const auto interrupted = [&c](int k, bool load) {
      FakeEnv e1, e2;
      RunRecord r;
      auto first = makeTrainer(c, e1);
      first->setObserver(&r.log);
      for (int i = 0; i < k; ++i) first->runGeneration();
      std::stringstream ckpt;
      first->save(ckpt);
      first.reset();
      auto second = makeTrainer(c, e2);
      second->setObserver(&r.log);
      if (load) second->load(ckpt);
      for (int i = k; i < kGenerations; ++i) second->runGeneration();
      r.finish(*second);
      return r;
    };
    for (int k = 1; k < kGenerations; ++k) {
      EXPECT_EQ(firstDifference(straight, interrupted(k, true)), "")
          << algo << ", resumed after " << k << " generation(s)";
    }
    EXPECT_NE(firstDifference(straight, interrupted(2, false)), "") << algo;
  }
}

TEST(Trainers, ACheckpointOfAnotherConfigurationIsRefused) {
  FakeEnv e1, e2;
  TrainerConfig c = small("cem_sac");
  CemSacTrainer a(c, e1);
  a.runGeneration();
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
  EXPECT_THROW(t.runGeneration(), Interrupted);
}
