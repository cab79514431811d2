// The SAC baseline's evaluation schedule: a learning-curve point at each multiple k * eval_every
// of the counted steps, taken at the first training-episode end at or after it (the episode in
// progress finishes first), so that the overshoot of one point never shifts the next one.
#include <gtest/gtest.h>

#include <vector>

#include "cemsac/algo/sac_trainer.hpp"
#include "cemsac/env/fake_env.hpp"

using namespace cemsac::algo;

namespace {

// The counted steps at the end of every counted episode, in order.
struct EpisodeEnds : TrainerObserver {
  bool count_warmup = false;
  int64_t counted = 0;
  std::vector<int64_t> ends;
  void onEpisode(const EpisodeEvent& e) override {
    if (e.kind == "train" || (count_warmup && e.kind == "warmup")) {
      counted += e.length;
      ends.push_back(counted);
    }
  }
};

// Runs SAC on the fake env to the budget; returns the curve's total_steps and the episode ends.
std::vector<int64_t> evaluationPoints(bool warmup_counted, EpisodeEnds& log) {
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  c.hidden = {8};
  c.batch_size = 8;
  c.learning_starts = 8;
  c.replay_capacity = 10000;
  c.eval_episodes = 1;
  c.seed = 5;
  c.warmup_steps = 40;
  c.warmup_counted = warmup_counted;
  c.eval_every = 100;
  c.budget = 1000;
  // 30-step episodes (with early terminations): ends rarely land on a multiple of 100, so each
  // point overshoots its multiple and a schedule that adds eval_every to the overshoot drifts
  FakeEnvConfig f;
  f.episode_length = 30;
  FakeEnv env(f);
  SacTrainer t(c, env);
  log.count_warmup = warmup_counted;
  t.setObserver(&log);
  while (!t.done()) t.runGeneration();
  std::vector<int64_t> points;
  for (const CurvePoint& p : t.curve()) points.push_back(p.total_steps);
  EXPECT_EQ(log.counted, t.totalSteps());  // the log saw every counted step
  return points;
}

void expectAnchored(bool warmup_counted) {
  EpisodeEnds log;
  const std::vector<int64_t> points = evaluationPoints(warmup_counted, log);
  // the first episode end at or after each multiple of 100 up to the budget, once each
  std::vector<int64_t> expected;
  for (int64_t k = 1; k * 100 <= 1000; ++k) {
    for (int64_t end : log.ends) {
      if (end >= k * 100) {
        if (expected.empty() || expected.back() != end) expected.push_back(end);
        break;
      }
    }
  }
  ASSERT_EQ(expected.size(), 10u) << "an episode crossed two multiples; the fixture needs shorter episodes";
  EXPECT_EQ(points, expected);
  int overshoots = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    EXPECT_GE(points[k], int64_t(k + 1) * 100) << "point " << k;
    EXPECT_LT(points[k], int64_t(k + 1) * 100 + 30) << "point " << k;
    overshoots += points[k] != int64_t(k + 1) * 100;
  }
  // the fixture really overshoots (else drift could not show)
  EXPECT_GE(overshoots, 3);
}

}  // namespace

TEST(SacSchedule, OnePointPerMultipleOfEvalEveryWithoutDrift) { expectAnchored(false); }

// Counted warm-up: the warm-up's whole episodes end past 40, the first point still comes at the
// first end at or after 100.
TEST(SacSchedule, CountedWarmupKeepsTheMultiples) { expectAnchored(true); }
