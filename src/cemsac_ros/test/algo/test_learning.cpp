// It really learns: SAC and CEM-SAC reach a mean evaluation return >= 900 on
// InvertedPendulum-v2 (in-process MuJoCo, fixed seed, a budget that fits CI). The paper's
// configurations unchanged except the budget (SAC 15k, CEM-SAC 40k; with seed 1 they reach
// 1000 at about 9k and 25k steps) and, for SAC, a 1k-step random warm-up instead of 10k (10k
// random steps would be most of the budget) with a curve point every 1k steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "../bf16_support.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"

using namespace cemsac::algo;

namespace {

double bestReturn(TrainerConfig c) {
  MujocoEnv env("InvertedPendulum-v2", 5);
  auto t = makeTrainer(c, env);
  double best = -1;
  while (!t->done() && best < 1000) {
    const GenerationStats s = t->runGeneration();
    if (s.evaluated) {
      best = std::max(best, s.curve.return_mean);
      std::printf("%s\n", s.summary.c_str());
    }
  }
  return best;
}

}  // namespace

// The step counts above were measured on OpenBLAS fp32, pinned here (gemm_backend: auto picks
// oneDNN, whose fp32 sums in another order); the bf16 variants below check that bf16 matmuls
// (oneDNN, fp32 master weights) learn too, with the same budgets, where the CPU can run them.
TrainerConfig sacConfig(const char* precision) {
  TrainerConfig c = TrainerConfig::defaults("sac", "paper");
  c.seed = 1;
  c.budget = 15000;
  c.warmup_steps = 1000;
  c.eval_every = 1000;
  c.precision = cemsac::nn::precisionFromString(precision);
  c.gemm_backend = c.precision == cemsac::nn::Precision::kBf16 ? cemsac::nn::gemm_backend::kOneDnn
                                                               : cemsac::nn::gemm_backend::kOpenBlas;
  return c;
}

TrainerConfig cemSacConfig(const char* precision) {
  TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  c.seed = 1;
  // reaches 1000 at about 25k steps since odd CEM sample counts are plain draws (the spec);
  // the budget leaves room, and the run stops as soon as it is solved
  c.budget = 40000;
  c.precision = cemsac::nn::precisionFromString(precision);
  c.gemm_backend = c.precision == cemsac::nn::Precision::kBf16 ? cemsac::nn::gemm_backend::kOneDnn
                                                               : cemsac::nn::gemm_backend::kOpenBlas;
  return c;
}

TEST(Learning, SacSolvesInvertedPendulum) { EXPECT_GE(bestReturn(sacConfig("fp32")), 900.0); }

TEST(Learning, CemSacSolvesInvertedPendulum) { EXPECT_GE(bestReturn(cemSacConfig("fp32")), 900.0); }

TEST(Learning, SacSolvesInvertedPendulumInBf16) {
  CEMSAC_SKIP_WITHOUT_BF16();
  EXPECT_GE(bestReturn(sacConfig("bf16")), 900.0);
}

TEST(Learning, CemSacSolvesInvertedPendulumInBf16) {
  CEMSAC_SKIP_WITHOUT_BF16();
  EXPECT_GE(bestReturn(cemSacConfig("bf16")), 900.0);
}
