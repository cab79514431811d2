// It really learns: SAC and CEM-SAC reach a mean evaluation return >= 900 on
// InvertedPendulum-v2 (in-process MuJoCo, fixed seed, a budget that fits CI). The paper's
// configurations unchanged except the budget (SAC 15k, CEM-SAC 40k; with seed 1 they reach
// 1000 at about 9k and 25k steps) and, for SAC, a 1k-step random warm-up instead of 10k (10k
// random steps would be most of the budget) with a curve point every 1k steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "cemsac/algo/mujoco_env.hpp"
#include "cemsac/algo/trainer.hpp"

using namespace cemsac::algo;

namespace {

double bestReturn(TrainerConfig c) {
  MujocoEnv env("InvertedPendulum-v2", 5);
  auto t = makeTrainer(c, env);
  double best = -1;
  while (!t->done() && best < 1000) {
    const StepStats s = t->step();
    if (s.evaluated) {
      best = std::max(best, s.curve.return_mean);
      std::printf("%s\n", s.summary.c_str());
    }
  }
  return best;
}

}  // namespace

TEST(Learning, SacSolvesInvertedPendulum) {
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  c.seed = 1;
  c.budget = 15000;
  c.warmup_steps = 1000;
  c.eval_every = 1000;
  EXPECT_GE(bestReturn(c), 900.0);
}

TEST(Learning, CemSacSolvesInvertedPendulum) {
  TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  c.seed = 1;
  // reaches 1000 at about 25k steps since odd CEM sample counts are plain draws (the spec);
  // the budget leaves room, and the run stops as soon as it is solved
  c.budget = 40000;
  EXPECT_GE(bestReturn(c), 900.0);
}
