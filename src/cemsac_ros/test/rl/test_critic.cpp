// rl/critic.hpp: twin forward, parameter and action gradients against finite differences,
// the optimiser step with Polyak, checkpoints.
#include "cemsac/rl/critic.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

struct Fixture {
  static constexpr int kObs = 3, kAct = 2, kRows = 5;
  TwinCriticT<double> q{kObs, kAct, {6, 5}, kRows, 2, nn::AdamConfig()};
  std::vector<double> x, c1, c2, q1, q2;
  Fixture() : x(kRows * (kObs + kAct)), c1(kRows), c2(kRows), q1(kRows), q2(kRows) {
    Rng rng(31);
    q.initialize(nn::Init::kTorchDefault, rng);
    for (auto& v : x) v = rng.uniform(-1, 1);
    for (auto& v : c1) v = rng.uniform(-1, 1);
    for (auto& v : c2) v = rng.uniform(-1, 1);
  }
  // L = sum_r c1_r Q1_r + c2_r Q2_r
  double loss() {
    q.forward(false, x.data(), 0, kRows, q1.data(), q2.data());
    double l = 0;
    for (int r = 0; r < kRows; ++r) l += c1[r] * q1[r] + c2[r] * q2[r];
    return l;
  }
};

TEST(TwinCritic, ForwardIsTwoIndependentNetworks) {
  Fixture f;
  f.q.forward(false, f.x.data(), 0, Fixture::kRows, f.q1.data(), f.q2.data());
  nn::MlpWorkspace<double> ws(f.q.net(), Fixture::kRows);
  f.q.net().forward(f.q.params() + f.q.paramCount(), f.x.data(), 5, 0, Fixture::kRows, ws);
  for (int r = 0; r < Fixture::kRows; ++r) EXPECT_EQ(f.q2[r], ws.output()[r]);
  EXPECT_NE(f.q1[0], f.q2[0]);  // separately initialised
  // targets start as copies
  std::vector<double> t1(Fixture::kRows), t2(Fixture::kRows);
  f.q.forward(true, f.x.data(), 0, Fixture::kRows, t1.data(), t2.data());
  EXPECT_EQ(t1, f.q1);
  EXPECT_EQ(t2, f.q2);
}

TEST(TwinCritic, ParameterGradientMatchesFiniteDifferences) {
  Fixture f;
  f.loss();
  f.q.backwardParams(f.x.data(), 0, Fixture::kRows, f.c1.data(), f.c2.data(), 1);
  std::vector<double> g(f.q.slotGrad(1), f.q.slotGrad(1) + f.q.totalParamCount());
  test::expectGradientOk(test::checkGradient(f.q.mutableParams(), g.data(), g.size(), [&] { return f.loss(); }),
                         "twin critic parameters");
}

TEST(TwinCritic, ActionGradientMatchesFiniteDifferences) {
  Fixture f;
  f.loss();
  std::vector<double> da(Fixture::kRows * Fixture::kAct);
  f.q.backwardActions(f.x.data(), 0, Fixture::kRows, f.c1.data(), f.c2.data(), da.data());
  // numeric derivative with respect to the action columns of the input
  const int w = Fixture::kObs + Fixture::kAct;
  std::vector<double> num(da.size());
  for (int r = 0; r < Fixture::kRows; ++r) {
    for (int j = 0; j < Fixture::kAct; ++j) {
      double& xv = f.x[r * w + Fixture::kObs + j];
      const double x0 = xv, h = 1e-6;
      xv = x0 + h;
      const double lp = f.loss();
      xv = x0 - h;
      const double lm = f.loss();
      xv = x0;
      num[r * Fixture::kAct + j] = (lp - lm) / (2 * h);
    }
  }
  size_t identical = 0;
  for (size_t i = 0; i < da.size(); ++i) {
    EXPECT_NEAR(da[i], num[i], 1e-6 * std::max(1.0, std::fabs(num[i])));
    identical += da[i] == num[i];
  }
  EXPECT_LT(identical, da.size());
  // Q1 only (TD3's actor loss)
  std::vector<double> da1(da.size()), zero(Fixture::kRows, 0.0);
  f.q.forward(false, f.x.data(), 0, Fixture::kRows, f.q1.data(), f.q2.data());
  f.q.backwardActions(f.x.data(), 0, Fixture::kRows, f.c1.data(), nullptr, da1.data());
  std::vector<double> da1b(da.size());
  f.q.backwardActions(f.x.data(), 0, Fixture::kRows, f.c1.data(), zero.data(), da1b.data());
  for (size_t i = 0; i < da.size(); ++i) EXPECT_NEAR(da1[i], da1b[i], 1e-15);
}

TEST(TwinCritic, StepIsAdamOverBothSlotsThenExactPolyak) {
  TwinCritic q(2, 1, {4}, 3, 2, nn::AdamConfig());
  Rng rng(5);
  q.initialize(nn::Init::kTorchDefault, rng);
  const size_t n = q.totalParamCount();
  // perturb the online parameters so that online and target differ
  for (size_t i = 0; i < n; ++i) q.mutableParams()[i] += 0.01f * static_cast<float>(i % 7);
  for (size_t i = 0; i < n; ++i) {
    q.slotGrad(0)[i] = 0.1f * static_cast<float>(i % 5) - 0.2f;
    q.slotGrad(1)[i] = 0.05f;
  }
  std::vector<float> p(q.params(), q.params() + n), t(q.targetParams(), q.targetParams() + n), g(n);
  for (size_t i = 0; i < n; ++i) g[i] = q.slotGrad(0)[i] + q.slotGrad(1)[i];
  nn::Adam ref(n, nn::AdamConfig());
  ref.step(p.data(), g.data());
  const double tau = 0.005;
  q.beginStep();
  q.stepRange(0, n / 2, 2, tau);
  q.stepRange(n / 2, n, 2, tau);
  const float keep = static_cast<float>(1.0 - tau), mix = static_cast<float>(tau);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(q.params()[i], p[i]);
    const float expected = t[i] * keep + mix * p[i];
    EXPECT_EQ(q.targetParams()[i], expected) << i;  // exact
  }
}

TEST(TwinCritic, CheckpointRoundTrip) {
  TwinCritic a(3, 2, {8}, 4, 1, nn::AdamConfig()), b(3, 2, {8}, 4, 1, nn::AdamConfig());
  Rng r1(1), r2(2);
  a.initialize(nn::Init::kTorchDefault, r1);
  b.initialize(nn::Init::kTorchDefault, r2);
  std::stringstream s;
  a.save(s);
  b.load(s);
  EXPECT_TRUE(std::equal(a.params(), a.params() + a.totalParamCount(), b.params()));
  EXPECT_TRUE(std::equal(a.targetParams(), a.targetParams() + a.totalParamCount(), b.targetParams()));
  TwinCritic c(3, 2, {9}, 4, 1, nn::AdamConfig());
  std::stringstream s2;
  a.save(s2);
  EXPECT_THROW(c.load(s2), std::runtime_error);
}

}  // namespace
}  // namespace cemsac::rl
