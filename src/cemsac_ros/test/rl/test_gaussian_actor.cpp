// rl/gaussian_actor.hpp: the squashed Gaussian on hand-built heads, the log-prob and its squash
// correction, the clamp, and the backward pass against finite differences in double.
#include "cemsac/rl/gaussian_actor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

// box [-1, 3] x [-0.4, 0.4]: centre (1, 0), half-width (2, 0.4)
ActionBox testBox() { return ActionBox{{-1.0, -0.4}, {3.0, 0.4}}; }

// All weights zero, so the heads equal the output biases: mu = (0.3, -0.2), raw log-std
// (-0.5, 2.5) (the second is clamped to 2). eps = (0.7, -1.1).
TEST(GaussianActor, SampleAndLogProbOnHandBuiltHeads) {
  GaussianActorT<double> actor(2, testBox(), {3});
  std::vector<double> p(actor.paramCount(), 0.0);
  const size_t b = actor.net().biasOffset(1);
  p[b + 0] = 0.3;   // mu_0
  p[b + 1] = -0.2;  // mu_1
  p[b + 2] = -0.5;  // log-std_0
  p[b + 3] = 2.5;   // log-std_1, clamped to 2
  GaussianActorWorkspace<double> ws(actor, 1);
  const std::vector<double> obs = {0.4, -0.9}, eps = {0.7, -1.1};
  std::vector<double> a(2);
  double logp = 0;
  actor.sample(p.data(), obs.data(), 2, 0, 1, eps.data(), ws, a.data(), 2, &logp);
  const double u0 = 0.3 + std::exp(-0.5) * 0.7, u1 = -0.2 + std::exp(2.0) * -1.1;
  const double t0 = std::tanh(u0), t1 = std::tanh(u1);
  EXPECT_NEAR(a[0], 1.0 + 2.0 * t0, 1e-15);
  EXPECT_NEAR(a[1], 0.4 * t1, 1e-15);
  const double half_log_2pi = 0.5 * std::log(2 * M_PI);
  const double expected = (-0.5 * 0.49 + 0.5 - half_log_2pi) + (-0.5 * 1.21 - 2.0 - half_log_2pi) -
                          std::log(2.0 * (1 - t0 * t0) + 1e-6) - std::log(0.4 * (1 - t1 * t1) + 1e-6);
  EXPECT_NEAR(logp, expected, 1e-12);
  // deterministic action: centre + h tanh(mu)
  actor.meanAction(p.data(), obs.data(), 2, 0, 1, ws, a.data(), 2);
  EXPECT_NEAR(a[0], 1.0 + 2.0 * std::tanh(0.3), 1e-15);
  EXPECT_NEAR(a[1], 0.4 * std::tanh(-0.2), 1e-15);
}

// Away from saturation the log-prob is the change of variables log N(u) - log |da/du| (the 1e-6
// is negligible there), which checks the scale in the correction.
TEST(GaussianActor, LogProbIsTheChangeOfVariables) {
  GaussianActorT<double> actor(1, ActionBox::symmetric(1, 0.4), {2});
  std::vector<double> p(actor.paramCount(), 0.0);
  const size_t b = actor.net().biasOffset(1);
  p[b + 0] = 0.1;
  p[b + 1] = -1.0;
  GaussianActorWorkspace<double> ws(actor, 1);
  const double obs = 0, eps = 0.8;
  double a = 0, logp = 0;
  actor.sample(p.data(), &obs, 1, 0, 1, &eps, ws, &a, 1, &logp);
  const double sd = std::exp(-1.0), u = 0.1 + sd * eps;
  const double log_normal = -0.5 * eps * eps - std::log(sd) - 0.5 * std::log(2 * M_PI);
  const double log_jac = std::log(0.4 * (1 - std::tanh(u) * std::tanh(u)));
  EXPECT_NEAR(logp, log_normal - log_jac, 1e-5);
}

// L = sum c_rj a_rj + k sum_r log pi_r, against finite differences over every parameter.
void checkActorGradient(double dlogp, double logstd_bias) {
  GaussianActorT<double> actor(3, testBox(), {6, 5});
  Rng rng(17);
  std::vector<double> p(actor.paramCount());
  actor.initialize(p.data(), nn::Init::kTorchDefault, rng);
  const size_t b = actor.net().biasOffset(actor.net().numLayers() - 1);
  p[b + 2] += logstd_bias;
  p[b + 3] += logstd_bias;
  const int rows = 4;
  std::vector<double> obs(rows * 3), eps(rows * 2), c(rows * 2), act(rows * 2), logp(rows);
  for (auto& v : obs) v = rng.uniform(-1, 1);
  for (auto& v : eps) v = rng.normal();
  for (auto& v : c) v = rng.uniform(-1, 1);
  GaussianActorWorkspace<double> ws(actor, rows);
  auto loss = [&]() {
    actor.sample(p.data(), obs.data(), 3, 0, rows, eps.data(), ws, act.data(), 2, logp.data());
    double l = 0;
    for (int i = 0; i < rows * 2; ++i) l += c[i] * act[i];
    for (int r = 0; r < rows; ++r) l += dlogp * logp[r];
    return l;
  };
  loss();
  std::vector<double> g(p.size());
  actor.backward(p.data(), obs.data(), 3, 0, rows, ws, c.data(), 2, dlogp, g.data());
  // clamped at -20, every log-prob holds +20 per dimension, |L| ~ 100, and central differences
  // carry ~1e-8 of rounding noise: the absolute floor is raised to match
  const double floor = logstd_bias < -10 ? 1e-7 : 1e-9;
  test::expectGradientOk(test::checkGradient(p.data(), g.data(), p.size(), loss, 1e-6, 1e-6, floor), "actor");
  if (logstd_bias < -10) {
    // clamped log-std: the log-std head gets no gradient
    EXPECT_EQ(g[b + 2], 0.0);
    EXPECT_EQ(g[b + 3], 0.0);
  }
}

TEST(GaussianActor, TanhGaussianLogProbGradient) { checkActorGradient(1.0, 0.0); }
TEST(GaussianActor, ActionAndLogProbGradientTogether) { checkActorGradient(0.37, 0.0); }
// Clamped at -20 (std 2e-9). The upper clamp is not used here: with std = e^2 most u saturate
// tanh to +-1 in double, and the loss becomes step-like at the 1e-10 level, which finite
// differences cannot resolve (the analytic value agrees at h = 1e-4).
TEST(GaussianActor, ClampedLogStdPassesNoGradient) { checkActorGradient(0.5, -25.0); }

TEST(GaussianActor, PolicyActsLikeTheBatchPathAndStaysInTheBox) {
  GaussianActor actor(5, ActionBox::symmetric(3, 0.4), {16, 16});
  Rng init(2);
  std::vector<float> p(actor.paramCount());
  actor.initialize(p.data(), nn::Init::kTorchDefault, init);
  GaussianPolicy policy(actor, p.data());
  const std::vector<double> obs = {0.1, -0.2, 0.3, 0.9, -1.5};
  std::vector<double> a(3);
  Rng r1(77), r2(77);
  const double logp = policy.act(obs.data(), a.data(), r1);
  std::vector<float> obs_f(obs.begin(), obs.end()), eps(3), act(3);
  for (auto& e : eps) e = static_cast<float>(r2.normal());
  GaussianActorWorkspace<float> ws(actor, 1);
  float logp_b = 0;
  actor.sample(p.data(), obs_f.data(), 5, 0, 1, eps.data(), ws, act.data(), 3, &logp_b);
  for (int j = 0; j < 3; ++j) {
    EXPECT_FLOAT_EQ(static_cast<float>(a[j]), act[j]);
    EXPECT_LE(std::fabs(a[j]), 0.4);
  }
  EXPECT_FLOAT_EQ(static_cast<float>(logp), logp_b);
  // deterministic action, and the same genome through the pointer overload
  std::vector<double> d1(3), d2(3);
  policy.actDeterministic(obs.data(), d1.data());
  GaussianPolicy other(actor);
  other.actDeterministic(p.data(), obs.data(), d2.data());
  EXPECT_EQ(d1, d2);
}

}  // namespace
}  // namespace cemsac::rl
