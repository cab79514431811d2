// rl/deterministic_actor.hpp: scaling to any box, backward against finite differences, policy.
#include "cemsac/rl/deterministic_actor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

TEST(DeterministicActor, ScalesToTheBox) {
  // box [-1, 3] x [-0.4, 0.4]; zero weights, output biases (0.5, -2)
  DeterministicActorT<double> actor(2, ActionBox{{-1.0, -0.4}, {3.0, 0.4}}, {4});
  std::vector<double> p(actor.paramCount(), 0.0);
  p[actor.net().biasOffset(1) + 0] = 0.5;
  p[actor.net().biasOffset(1) + 1] = -2.0;
  DeterministicActorWorkspace<double> ws(actor, 1);
  const std::vector<double> obs = {1.0, 2.0};
  std::vector<double> a(2);
  actor.forward(p.data(), obs.data(), 2, 0, 1, ws, a.data(), 2);
  EXPECT_NEAR(a[0], 1.0 + 2.0 * std::tanh(0.5), 1e-15);
  EXPECT_NEAR(a[1], 0.4 * std::tanh(-2.0), 1e-15);
}

TEST(DeterministicActor, BackwardMatchesFiniteDifferences) {
  DeterministicActorT<double> actor(4, ActionBox::symmetric(3, 0.4), {7, 6});
  Rng rng(23);
  std::vector<double> p(actor.paramCount());
  actor.initialize(p.data(), nn::Init::kTorchDefault, rng);
  const int rows = 5;
  std::vector<double> obs(rows * 4), c(rows * 3), act(rows * 3);
  for (auto& v : obs) v = rng.uniform(-1, 1);
  for (auto& v : c) v = rng.uniform(-1, 1);
  DeterministicActorWorkspace<double> ws(actor, rows);
  auto loss = [&]() {
    actor.forward(p.data(), obs.data(), 4, 0, rows, ws, act.data(), 3);
    double l = 0;
    for (int i = 0; i < rows * 3; ++i) l += c[i] * act[i];
    return l;
  };
  loss();
  std::vector<double> g(p.size());
  actor.backward(p.data(), obs.data(), 4, 0, rows, ws, c.data(), 3, g.data());
  test::expectGradientOk(test::checkGradient(p.data(), g.data(), p.size(), loss), "deterministic actor");
}

TEST(DeterministicActor, PolicyMatchesBatchForward) {
  DeterministicActor actor(3, ActionBox::symmetric(2, 0.4), {8});
  Rng rng(4);
  std::vector<float> p(actor.paramCount());
  actor.initialize(p.data(), nn::Init::kTorchDefault, rng);
  DeterministicPolicy policy(actor, p.data());
  const std::vector<double> obs = {0.3, -0.1, 2.0};
  std::vector<double> a(2);
  policy.act(obs.data(), a.data());
  std::vector<float> of(obs.begin(), obs.end()), af(2);
  DeterministicActorWorkspace<float> ws(actor, 1);
  actor.forward(p.data(), of.data(), 3, 0, 1, ws, af.data(), 2);
  for (int j = 0; j < 2; ++j) {
    EXPECT_FLOAT_EQ(static_cast<float>(a[j]), af[j]);
    EXPECT_LE(std::fabs(a[j]), 0.4);
  }
}

}  // namespace
}  // namespace cemsac::rl
