// es/sep_cem.hpp: the weights of the spec, the update against a hand-computed 3-sample example
// (both variance rules, both eps orders), the eps schedule, antithetic mirroring for even counts
// and plain draws for odd ones, elitism, the 100-dimensional
// sphere, configuration checks, checkpoints.
#include "cemsac/es/sep_cem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace cemsac::es {
namespace {

TEST(SepCem, WeightsOfTheSpec) {
  const std::vector<double> w = SepCem::weights(5);
  const double expected[5] = {0.4295, 0.2634, 0.1662, 0.0972, 0.0437};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(w[i], expected[i], 5e-5);
  double s = 0;
  for (double x : w) s += x;
  EXPECT_NEAR(s, 1.0, 1e-15);
}

// mean (0.5, 0.5); genomes a = (1, 2), b = (3, -1), c = (0, 0) with fitness 1, 3, 2; Ne = 2.
// Sorted: b, c. w = log 3 / (log 3 + log 1.5) = 0.73042271030919, 1 - w = 0.26957728969081.
// mu = w b + (1 - w) c = (2.19126813092756, -0.73042271030919)
// S = w (b - mu_old)^2 + (1 - w) (c - mu_old)^2 = (6.25 w + 0.25 (1 - w), 2.25 w + 0.25 (1 - w))
//   = (4.63253626185511, 1.71084542061837)
// var = c S + eps_used, c = 1 (paper) or 1/Ne = 1/2 (CEM-RL code); eps_used = 1e-3 when eps is
// added then decayed (paper), 0.95 * 1e-3 + 0.05 * 1e-5 = 0.0009505 when decayed first (the
// CEM-RL code). Either way eps() is 0.0009505 afterwards.
//   paper, add then decay:       (4.63353626185511, 1.71184542061837)
//   paper, decay then add:       (4.63348676185511, 1.71179592061837)
//   CEM-RL code, add then decay: (2.31726813092756, 0.85642271030919)
//   CEM-RL code, decay then add: (2.31721863092756, 0.85637321030919)  (the published code)
void handExample(VarianceRule rule, EpsOrder order, double v0, double v1) {
  CemConfig c;
  c.population = 3;
  c.parents = 2;
  c.variance_rule = rule;
  c.eps_order = order;
  SepCem cem(c, std::vector<float>{0.5f, 0.5f});
  const std::vector<std::vector<float>> g = {{1, 2}, {3, -1}, {0, 0}};
  cem.tell(g, {1.0, 3.0, 2.0});
  EXPECT_NEAR(cem.mean()[0], 2.19126813092756, 1e-13);
  EXPECT_NEAR(cem.mean()[1], -0.73042271030919, 1e-13);
  EXPECT_NEAR(cem.variance()[0], v0, 1e-13);
  EXPECT_NEAR(cem.variance()[1], v1, 1e-13);
  EXPECT_NEAR(cem.eps(), 0.0009505, 1e-16);
  EXPECT_EQ(cem.generation(), 1);
  ASSERT_TRUE(cem.hasElite());
  EXPECT_EQ(cem.elite(), g[1]);
  EXPECT_EQ(cem.eliteFitness(), 3.0);
}

TEST(SepCem, HandComputedThreeSampleUpdatePaperRule) {
  handExample(VarianceRule::kPaper, EpsOrder::kAddThenDecay, 4.63353626185511, 1.71184542061837);
}
TEST(SepCem, HandComputedThreeSampleUpdatePaperRuleDecayFirst) {
  handExample(VarianceRule::kPaper, EpsOrder::kDecayThenAdd, 4.63348676185511, 1.71179592061837);
}
TEST(SepCem, HandComputedThreeSampleUpdateCemRlCodeRule) {
  handExample(VarianceRule::kCemRlCode, EpsOrder::kAddThenDecay, 2.31726813092756, 0.85642271030919);
}
TEST(SepCem, HandComputedThreeSampleUpdateOfThePublishedCode) {
  handExample(VarianceRule::kCemRlCode, EpsOrder::kDecayThenAdd, 2.31721863092756, 0.85637321030919);
}

// Genomes all at the mean leave only the extra variance: var after generation g is the eps that
// update used, eps_{g-1} when added before decaying (the paper's eps_t from eps_0 = 1e-3) and
// eps_g when decayed first (the CEM-RL code), over several generations.
TEST(SepCem, ExtraVarianceUsedByEachUpdateInBothOrders) {
  for (EpsOrder order : {EpsOrder::kAddThenDecay, EpsOrder::kDecayThenAdd}) {
    CemConfig c;
    c.population = 2;
    c.eps_order = order;
    SepCem cem(c, std::vector<float>(3, 0.25f));
    const std::vector<std::vector<float>> at_mean(2, std::vector<float>(3, 0.25f));
    double eps = 1e-3;
    for (int g = 1; g <= 5; ++g) {
      const double before = eps;
      eps = 0.95 * eps + 0.05 * 1e-5;
      cem.tell(at_mean, {1.0, 2.0});
      const double used = order == EpsOrder::kAddThenDecay ? before : eps;
      for (int i = 0; i < 3; ++i) ASSERT_NEAR(cem.variance()[i], used, 1e-18) << toString(order) << " generation " << g;
      ASSERT_NEAR(cem.eps(), eps, 1e-18) << toString(order);
    }
  }
  EXPECT_STREQ(toString(EpsOrder::kAddThenDecay), "add_then_decay");
}

TEST(SepCem, EpsDecaysTowardsTheFinalValue) {
  CemConfig c;
  c.population = 2;
  SepCem cem(c, std::vector<float>(3, 0.0f));
  double eps = 1e-3;
  Rng rng(1);
  for (int g = 0; g < 200; ++g) {
    const auto pop = cem.ask(rng);
    cem.tell(pop, {1.0, 2.0});
    eps = 0.95 * eps + 0.05 * 1e-5;
    ASSERT_NEAR(cem.eps(), eps, 1e-18);
  }
  EXPECT_NEAR(cem.eps(), 1e-5 + 9.9e-4 * std::pow(0.95, 200), 1e-15);
}

TEST(SepCem, AntitheticPairsMirrorExactly) {
  CemConfig c;
  c.elitism = false;
  // mean 0: the mirror is the exact negation
  SepCem zero(c, std::vector<float>(50, 0.0f));
  Rng rng(3);
  const auto g = zero.ask(rng, 10);
  for (int k = 0; k < 5; ++k) {
    for (size_t i = 0; i < 50; ++i) ASSERT_EQ(g[k + 5][i], -g[k][i]);
  }
  EXPECT_NE(g[0], g[1]);
  // any mean: z+ - mu = mu - z- up to one float rounding each
  std::vector<float> m(50);
  for (size_t i = 0; i < 50; ++i) m[i] = 0.1f * static_cast<float>(i) - 2.0f;
  SepCem cem(c, m);
  Rng rng2(3);
  const auto h = cem.ask(rng2, 10);
  for (int k = 0; k < 5; ++k) {
    for (size_t i = 0; i < 50; ++i) {
      ASSERT_NEAR(double(h[k][i]) - cem.mean()[i], cem.mean()[i] - double(h[k + 5][i]), 4e-7);
      ASSERT_NEAR(double(h[k][i]) - m[i], double(g[k][i]), 4e-7);  // same draws
    }
  }
}

// The spec: antithetic sampling when the number of samples is even. CEM-SAC asks for N/2 = 5:
// five plain draws in genome order, none mirroring another.
TEST(SepCem, OddCountIsAllPlainDrawsAndElitismReplacesTheLast) {
  CemConfig c;  // antithetic and elitism on (the defaults)
  const size_t d = 20;
  SepCem cem(c, std::vector<float>(d, 0.0f));
  Rng rng(4);
  const auto g = cem.ask(rng, 5);
  // the same stream, read as plain draws: z_k = 0 + sqrt(1e-3) e_k, genome after genome
  Rng expected_rng(4);
  for (int k = 0; k < 5; ++k) {
    for (size_t i = 0; i < d; ++i) {
      ASSERT_EQ(g[k][i], static_cast<float>(std::sqrt(1e-3) * expected_rng.normal()))
          << "genome " << k << " value " << i;
    }
  }
  for (int j = 0; j < 5; ++j) {
    for (int k = 0; k < 5; ++k) {
      if (j == k) continue;
      size_t mirrored = 0;
      for (size_t i = 0; i < d; ++i) mirrored += g[j][i] == -g[k][i];
      EXPECT_EQ(mirrored, 0u) << "genome " << j << " mirrors genome " << k;
    }
  }
  // control: an even count from the same stream is mirrored (genome k + 3 = -genome k)
  Rng even_rng(4);
  const auto h = cem.ask(even_rng, 6);
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < d; ++i) ASSERT_EQ(h[k + 3][i], -h[k][i]);
  }
  EXPECT_EQ(h[0], g[0]);  // the first draws agree; only the layout differs
  cem.tell(g, {1, 5, 2, 3, 4});
  ASSERT_EQ(cem.elite(), g[1]);
  Rng r1(6), r2(6);
  const auto e = cem.ask(r1, 5);
  EXPECT_EQ(e[4], g[1]);  // the previous best, in the last slot
  CemConfig noelite = c;
  noelite.elitism = false;
  SepCem plain(noelite, std::vector<float>(d, 0.0f));
  plain.tell(g, {1, 5, 2, 3, 4});
  const auto f = plain.ask(r2, 5);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(e[k], f[k]);  // elitism consumes the same draws
  EXPECT_NE(f[4], g[1]);
}

// Merged CEM-SAC tell: 10 genomes, parents 5, whatever the ask size was.
TEST(SepCem, TellAcceptsMoreGenomesThanParents) {
  CemConfig c;
  c.parents = 5;
  SepCem cem(c, std::vector<float>(4, 0.0f));
  std::vector<std::vector<float>> g;
  std::vector<double> f;
  for (int k = 0; k < 10; ++k) {
    g.push_back(std::vector<float>(4, float(k)));
    f.push_back(k);  // the best are 9, 8, 7, 6, 5
  }
  cem.tell(g, f);
  const auto w = SepCem::weights(5);
  const double mu = 9 * w[0] + 8 * w[1] + 7 * w[2] + 6 * w[3] + 5 * w[4];
  EXPECT_NEAR(cem.mean()[2], mu, 1e-12);
  EXPECT_THROW(cem.tell(std::vector<std::vector<float>>(4, std::vector<float>(4)), {1, 2, 3, 4}),
               std::invalid_argument);
  EXPECT_THROW(cem.tell(g, {1.0}), std::invalid_argument);
}

TEST(SepCem, NaNFitnessSortsLast) {
  CemConfig c;
  c.population = 2;
  c.parents = 1;
  SepCem cem(c, std::vector<float>(1, 0.0f));
  cem.tell(std::vector<std::vector<float>>{{1.0f}, {2.0f}}, {std::nan(""), -5.0});
  EXPECT_EQ(cem.mean()[0], 2.0);
}

// f(x) = |x|^2 in 100 dimensions, from x = 1 (f = 100), population 10 as in the paper: the mean
// reaches f < 1e-6 within 1000 generations (about 830 here). The extra variance is annealed to
// 0 (eps 1e-2, decay 0.98): without it the variance collapses long before the optimum (pure
// CEM stalls near f = 73 from the same start; that collapse is why CEM-RL adds eps), and with
// the paper's floor eps_final = 1e-5 the samples cannot get below f ~ 100 * 1e-5.
TEST(SepCem, MinimisesThe100DimensionalSphere) {
  CemConfig c;
  c.population = 10;
  c.variance_init = 0.01;
  c.eps_init = 0.01;
  c.eps_final = 0;
  c.eps_decay = 0.98;
  c.elitism = true;
  SepCem cem(c, std::vector<float>(100, 1.0f));
  Rng rng = Rng::stream(7, "cem");
  auto sphere = [](const std::vector<double>& x) {
    double s = 0;
    for (double v : x) s += v * v;
    return s;
  };
  int gen = 0;
  for (; gen < 1000 && sphere(cem.mean()) >= 1e-6; ++gen) {
    const auto pop = cem.ask(rng);
    std::vector<double> fit;
    for (const auto& z : pop) {
      double s = 0;
      for (float v : z) s += double(v) * v;
      fit.push_back(-s);
    }
    cem.tell(pop, fit);
  }
  EXPECT_LT(sphere(cem.mean()), 1e-6) << "after " << gen << " generations";
  EXPECT_LT(gen, 1000);
  RecordProperty("generations", gen);
}

TEST(SepCem, ValidateNamesTheField) {
  CemConfig c;
  c.variance_init = 0;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CemConfig.variance_init = 0 is invalid"), std::string::npos) << e.what();
  }
  c = CemConfig();
  c.population = 1;  // population / 2 = 0 parents
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.parents = 1;
  EXPECT_NO_THROW(c.validate());
  c = CemConfig();
  c.eps_decay = 1.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_EQ(CemConfig().resolvedParents(), 5);
}

TEST(SepCem, CheckpointRoundTrip) {
  CemConfig c;
  SepCem a(c, std::vector<float>(6, 0.5f)), b(c, std::vector<float>(6, 0.0f));
  Rng rng(1);
  const auto g = a.ask(rng);
  a.tell(g, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  std::stringstream s;
  a.save(s);
  b.load(s);
  EXPECT_EQ(a.mean(), b.mean());
  EXPECT_EQ(a.variance(), b.variance());
  EXPECT_EQ(a.eps(), b.eps());
  EXPECT_EQ(a.generation(), b.generation());
  EXPECT_EQ(a.elite(), b.elite());
  Rng r1(2), r2(2);
  EXPECT_EQ(a.ask(r1), b.ask(r2));
  SepCem wrong(c, std::vector<float>(7, 0.0f));
  std::stringstream s2;
  a.save(s2);
  EXPECT_THROW(wrong.load(s2), std::runtime_error);
}

}  // namespace
}  // namespace cemsac::es
