// rl/td3.hpp: target policy smoothing on a hand-built batch (noise scaled by the half-width,
// clipped, action clamped to the box; terminated vs truncated), critic and actor loss
// gradients against finite differences in double, the separate updates, the genome API.
#include "cemsac/rl/td3.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

template <class S>
BatchT<S> randomBatch(int n, int obs, int act, double bound, uint64_t seed) {
  BatchT<S> b(n, obs, act);
  b.size = n;
  Rng rng(seed);
  for (auto& v : b.obs) v = static_cast<S>(rng.uniform(-1, 1));
  for (auto& v : b.next_obs) v = static_cast<S>(rng.uniform(-1, 1));
  for (auto& v : b.act) v = static_cast<S>(rng.uniform(-bound, bound));
  for (auto& v : b.reward) v = static_cast<S>(rng.normal());
  for (int i = 0; i < n; ++i) b.terminated[i] = i % 3 == 1 ? S(1) : S(0);
  return b;
}

Td3Config smallConfig(int batch) {
  Td3Config c;
  c.hidden = {8, 6};
  c.batch_size = batch;
  return c;
}

TEST(Td3, DefaultsAndValidation) {
  const Td3Config d;
  EXPECT_EQ(d.batch_size, 100);
  EXPECT_EQ(d.policy_noise, 0.2);
  EXPECT_EQ(d.noise_clip, 0.5);
  Td3Config c;
  c.noise_clip = -0.1;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Td3Config.noise_clip = -0.1 is invalid"), std::string::npos);
  }
}

// Target actor with zero weights and output bias 1: pi'(s') = 0.4 tanh(1) = 0.30464 on the
// +-0.4 box. Both target critics are built so that Q'(s', a') = relu(a' + 1) - 1 = a', which
// exposes a' in y. Smoothing noise 0.2 * 0.4 * n is clipped to +-0.5 * 0.4 = +-0.2, and the
// smoothed action is clamped to the box.
TEST(Td3, TargetPolicySmoothingOnAHandBuiltBatch) {
  Td3Config c = smallConfig(4);
  c.hidden = {1};
  Rng init(1);
  Td3T<double> td3(1, ActionBox::symmetric(1, 0.4), c, init);
  std::vector<double> genome(td3.actorParamCount(), 0.0);
  genome[td3.actor().net().biasOffset(1)] = 1.0;
  td3.setActorParameters(genome.data());  // actor and target actor
  // each target critic: h = relu(0 * s + 1 * a + 1), Q = 1 * h - 1 = a (a > -1)
  double* tp = td3.critics().mutableTargetParams();
  const auto& net = td3.critics().net();
  for (int k = 0; k < 2; ++k) {
    double* q = tp + k * td3.critics().paramCount();
    std::fill(q, q + td3.critics().paramCount(), 0.0);
    q[net.weightOffset(0) + 1] = 1.0;  // the action column
    q[net.biasOffset(0)] = 1.0;
    q[net.weightOffset(1)] = 1.0;
    q[net.biasOffset(1)] = -1.0;
  }
  BatchT<double> b = randomBatch<double>(4, 1, 1, 0.4, 2);
  b.reward = {1.0, 1.0, 1.0, 1.0};
  b.terminated = {0, 0, 1, 0};
  b.truncated = {0, 0, 0, 1};
  // standard normals: small, clipped above, clipped below, small
  const std::vector<double> n = {0.5, 10.0, 0.3, -10.0};
  std::vector<double> y(4);
  td3.criticTargets(b.view(), n.data(), y.data());
  const double pi = 0.4 * std::tanh(1.0);
  EXPECT_NEAR(y[0], 1.0 + 0.99 * (pi + 0.2 * 0.4 * 0.5), 1e-12);
  EXPECT_NEAR(y[1], 1.0 + 0.99 * 0.4, 1e-12);         // pi + 0.2 clip = 0.50464, clamped to the box 0.4
  EXPECT_DOUBLE_EQ(y[2], 1.0);                        // terminated
  EXPECT_NEAR(y[3], 1.0 + 0.99 * (pi - 0.2), 1e-12);  // clipped noise, truncated still bootstraps
}

TEST(Td3, CriticLossGradientMatchesFiniteDifferences) {
  Rng init(3);
  Td3T<double> td3(3, ActionBox::symmetric(2, 0.4), smallConfig(6), init);
  const BatchT<double> b = randomBatch<double>(6, 3, 2, 0.4, 4);
  Rng rng(5);
  std::vector<double> n(12);
  for (auto& v : n) v = rng.normal();
  std::vector<double> g(td3.critics().totalParamCount());
  td3.criticLoss(b.view(), n.data(), g.data());
  test::expectGradientOk(test::checkGradient(td3.critics().mutableParams(), g.data(), g.size(),
                                             [&] { return td3.criticLoss(b.view(), n.data(), nullptr); }),
                         "TD3 critic loss");
}

TEST(Td3, ActorLossGradientMatchesFiniteDifferences) {
  Rng init(6);
  Td3T<double> td3(3, ActionBox{{-1.0, 0.0}, {1.0, 2.0}}, smallConfig(6), init);
  const BatchT<double> b = randomBatch<double>(6, 3, 2, 1.0, 7);
  std::vector<double> g(td3.actorParamCount());
  td3.actorLoss(b.view(), g.data());
  std::vector<double> p(td3.actorParameters(), td3.actorParameters() + td3.actorParamCount());
  auto loss = [&] {
    td3.setActorParameters(p.data());
    return td3.actorLoss(b.view(), nullptr);
  };
  test::expectGradientOk(test::checkGradient(p.data(), g.data(), p.size(), loss), "TD3 actor loss");
}

TEST(Td3, SeparateUpdatesTouchOnlyTheirNetworks) {
  Rng init(8);
  Td3Config c = smallConfig(10);
  Td3 td3(4, ActionBox::symmetric(2, 0.4), c, init);
  const Batch b = randomBatch<float>(10, 4, 2, 0.4, 9);
  Rng rng(1);
  const size_t na = td3.actorParamCount(), nq = td3.critics().totalParamCount();
  std::vector<float> actor(td3.actorParameters(), td3.actorParameters() + na);
  std::vector<float> target(td3.targetActorParameters(), td3.targetActorParameters() + na);
  td3.updateCritic(b.view(), rng);
  EXPECT_TRUE(std::equal(actor.begin(), actor.end(), td3.actorParameters()));
  EXPECT_TRUE(std::equal(target.begin(), target.end(), td3.targetActorParameters()));
  std::vector<float> q(td3.critics().params(), td3.critics().params() + nq);
  std::vector<float> qt(td3.critics().targetParams(), td3.critics().targetParams() + nq);
  td3.updateActor(b.view());
  EXPECT_TRUE(std::equal(q.begin(), q.end(), td3.critics().params()));
  EXPECT_TRUE(std::equal(qt.begin(), qt.end(), td3.critics().targetParams()));
  // the target actor moved by exact Polyak towards the stepped actor
  const float keep = static_cast<float>(1.0 - c.tau), mix = static_cast<float>(c.tau);
  for (size_t i = 0; i < na; ++i) {
    ASSERT_EQ(td3.targetActorParameters()[i], target[i] * keep + mix * td3.actorParameters()[i]);
  }
  EXPECT_FALSE(std::equal(actor.begin(), actor.end(), td3.actorParameters()));
}

TEST(Td3, GenomeLoadsActorAndTargetAndDeterminism) {
  auto run = [](int threads) {
    Td3Config c = smallConfig(20);
    c.threads = threads;
    Rng init(2);
    Td3 td3(5, ActionBox::symmetric(3, 0.4), c, init);
    std::vector<float> genome(td3.actorParamCount(), 0.01f);
    td3.setActorParameters(genome.data());
    EXPECT_TRUE(std::equal(genome.begin(), genome.end(), td3.targetActorParameters()));
    td3.resetActorOptimizer();
    EXPECT_EQ(td3.actorOptimizer().stepCount(), 0);
    Rng rng(3);
    for (int u = 0; u < 10; ++u) {
      const Batch b = randomBatch<float>(20, 5, 3, 0.4, u);
      td3.updateCritic(b.view(), rng);
      td3.updateCritic(b.view(), rng);
      td3.updateActor(b.view());
    }
    std::vector<float> s(td3.actorParameters(), td3.actorParameters() + td3.actorParamCount());
    s.insert(s.end(), td3.critics().params(), td3.critics().params() + td3.critics().totalParamCount());
    return s;
  };
  const auto a = run(1), b = run(1), c = run(2), d = run(2);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(c.data(), d.data(), c.size() * sizeof(float)), 0);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], c[i], 1e-3);
}

TEST(Td3, CheckpointRoundTrip) {
  Rng i1(1), i2(2);
  Td3 a(4, ActionBox::symmetric(2, 0.4), smallConfig(8), i1), b(4, ActionBox::symmetric(2, 0.4), smallConfig(8), i2);
  const Batch batch = randomBatch<float>(8, 4, 2, 0.4, 1);
  Rng rng(1);
  a.updateCritic(batch.view(), rng);
  a.updateActor(batch.view());
  std::stringstream s;
  a.save(s);
  b.load(s);
  Rng ra(5), rb(5);
  EXPECT_EQ(a.updateCritic(batch.view(), ra).critic_loss, b.updateCritic(batch.view(), rb).critic_loss);
  EXPECT_EQ(a.updateActor(batch.view()).actor_loss, b.updateActor(batch.view()).actor_loss);
  EXPECT_TRUE(std::equal(a.targetActorParameters(), a.targetActorParameters() + a.actorParamCount(),
                         b.targetActorParameters()));
}

}  // namespace
}  // namespace cemsac::rl
