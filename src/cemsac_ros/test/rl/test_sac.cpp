// rl/sac.hpp: configuration checks, the target on a hand-built batch (terminated vs truncated),
// the critic and actor loss gradients against finite differences in double, update() as its
// documented pieces in its documented RNG order, exact Polyak, determinism, the genome API,
// checkpoints, and a small learning problem.
#include "cemsac/rl/sac.hpp"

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
  for (int i = 0; i < n; ++i) {
    b.terminated[i] = i % 4 == 1 ? S(1) : S(0);
    b.truncated[i] = i % 4 == 2 ? S(1) : S(0);
  }
  return b;
}

SacConfig smallConfig(int batch) {
  SacConfig c;
  c.hidden = {8, 6};
  c.batch_size = batch;
  return c;
}

std::string validationError(const SacConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Sac, DefaultsArePaperAndValidateNamesTheField) {
  const SacConfig d;
  EXPECT_EQ(d.hidden, (std::vector<int>{256, 256}));
  EXPECT_EQ(d.batch_size, 256);
  EXPECT_EQ(d.alpha, 0.05);
  EXPECT_EQ(d.alpha_strategy, AlphaStrategy::kFixed);
  EXPECT_EQ(d.resolvedTargetEntropy(17), -17.0);
  EXPECT_NO_THROW(d.validate());
  SacConfig c;
  c.gamma = 1.5;
  EXPECT_NE(validationError(c).find("SacConfig.gamma = 1.5 is invalid; use a value in [0, 1]"), std::string::npos);
  c = SacConfig();
  c.threads = 0;
  EXPECT_NE(validationError(c).find("SacConfig.threads = 0 is invalid; use 1 to 8"), std::string::npos);
  c = SacConfig();
  c.hidden = {256, 0};
  EXPECT_NE(validationError(c).find("SacConfig.hidden[1] = 0"), std::string::npos);
  c = SacConfig();
  c.tau = 0;
  EXPECT_NE(validationError(c).find("SacConfig.tau = 0 is invalid"), std::string::npos);
}

// Actor with zero weights: mu = 0.2, log-std = -1 for every state. Target critics with zero
// weights: Q1' = 1.5, Q2' = 2. Box +-0.4, alpha 0.05, gamma 0.99.
TEST(Sac, TargetOnAHandBuiltBatchMasksTerminatedOnly) {
  SacConfig c = smallConfig(3);
  c.hidden = {3};
  Rng init(1);
  SacT<double> sac(2, ActionBox::symmetric(1, 0.4), c, init);
  double* ap = sac.mutableActorParameters();
  std::fill(ap, ap + sac.actorParamCount(), 0.0);
  const size_t ab = sac.actor().net().biasOffset(1);
  ap[ab + 0] = 0.2;
  ap[ab + 1] = -1.0;
  double* tp = sac.critics().mutableTargetParams();
  std::fill(tp, tp + sac.critics().totalParamCount(), 0.0);
  const size_t qb = sac.critics().net().biasOffset(1);
  tp[qb] = 1.5;
  tp[sac.critics().paramCount() + qb] = 2.0;
  BatchT<double> b = randomBatch<double>(3, 2, 1, 0.4, 5);
  b.reward = {1.0, -0.5, 2.0};
  b.terminated = {0, 1, 0};
  b.truncated = {0, 0, 1};
  const std::vector<double> eps = {0.3, -0.4, 1.2};
  std::vector<double> y(3);
  sac.criticTargets(b.view(), eps.data(), y.data());
  auto logp = [](double e) {
    const double t = std::tanh(0.2 + std::exp(-1.0) * e);
    return -0.5 * e * e + 1.0 - 0.5 * std::log(2 * M_PI) - std::log(0.4 * (1 - t * t) + 1e-6);
  };
  EXPECT_NEAR(y[0], 1.0 + 0.99 * (1.5 - 0.05 * logp(0.3)), 1e-12);
  EXPECT_DOUBLE_EQ(y[1], -0.5);                                     // terminated: no bootstrap
  EXPECT_NEAR(y[2], 2.0 + 0.99 * (1.5 - 0.05 * logp(1.2)), 1e-12);  // truncated: bootstrapped
}

TEST(Sac, CriticLossGradientMatchesFiniteDifferences) {
  Rng init(3);
  SacT<double> sac(3, ActionBox::symmetric(2, 0.4), smallConfig(6), init);
  const BatchT<double> b = randomBatch<double>(6, 3, 2, 0.4, 8);
  Rng noise(9);
  std::vector<double> eps(12);
  for (auto& e : eps) e = noise.normal();
  std::vector<double> g(sac.critics().totalParamCount());
  sac.criticLoss(b.view(), eps.data(), g.data());
  test::expectGradientOk(test::checkGradient(sac.critics().mutableParams(), g.data(), g.size(),
                                             [&] { return sac.criticLoss(b.view(), eps.data(), nullptr); }),
                         "SAC critic loss");
}

void checkActorLossGradient(AlphaStrategy strategy, double alpha) {
  SacConfig c = smallConfig(6);
  c.alpha_strategy = strategy;
  c.alpha = alpha;
  Rng init(4);
  SacT<double> sac(3, ActionBox{{-1.0, 0.0}, {1.0, 2.0}}, c, init);
  const BatchT<double> b = randomBatch<double>(6, 3, 2, 1.0, 10);
  Rng noise(11);
  std::vector<double> eps(12);
  for (auto& e : eps) e = noise.normal();
  std::vector<double> g(sac.actorParamCount());
  sac.actorLoss(b.view(), eps.data(), g.data());
  test::expectGradientOk(test::checkGradient(sac.mutableActorParameters(), g.data(), g.size(),
                                             [&] { return sac.actorLoss(b.view(), eps.data(), nullptr); }),
                         "SAC actor loss");
}

TEST(Sac, ActorLossGradientMatchesFiniteDifferences) {
  checkActorLossGradient(AlphaStrategy::kFixed, 0.05);
  checkActorLossGradient(AlphaStrategy::kAuto, 0.7);
}

// update() = critic step, actor step with the stepped critics, alpha step, Polyak; noise eps'
// then eps from its rng. Rebuilt here from the pieces and Adam, and compared exactly.
TEST(Sac, UpdateIsItsDocumentedPiecesInTheDocumentedRngOrder) {
  SacConfig c = smallConfig(5);
  c.alpha_strategy = AlphaStrategy::kAuto;
  Rng i1(21), i2(21);
  SacT<double> a(3, ActionBox::symmetric(2, 0.4), c, i1), b(3, ActionBox::symmetric(2, 0.4), c, i2);
  const BatchT<double> batch = randomBatch<double>(5, 3, 2, 0.4, 12);
  Rng ra(99), rb(99);
  std::vector<double> eps_next(10), eps(10);
  for (auto& e : eps_next) e = rb.normal();
  for (auto& e : eps) e = rb.normal();
  // critic step by hand on b
  const size_t nq = b.critics().totalParamCount();
  std::vector<double> gq(nq), q(b.critics().params(), b.critics().params() + nq),
      qt(b.critics().targetParams(), b.critics().targetParams() + nq);
  const double critic_loss = b.criticLoss(batch.view(), eps_next.data(), gq.data());
  nn::AdamT<double> qadam(nq, nn::AdamConfig());
  qadam.step(q.data(), gq.data());
  polyakUpdate(qt.data(), q.data(), 0, nq, c.tau);
  std::copy(q.begin(), q.end(), b.critics().mutableParams());
  // actor step by hand with the stepped critics
  const size_t na = b.actorParamCount();
  std::vector<double> ga(na), pa(b.actorParameters(), b.actorParameters() + na);
  double mean_logp = 0;
  const double actor_loss = b.actorLoss(batch.view(), eps.data(), ga.data(), &mean_logp);
  nn::AdamT<double> aadam(na, nn::AdamConfig());
  aadam.step(pa.data(), ga.data());
  Temperature temp(AlphaStrategy::kAuto, c.alpha, -2.0, c.alpha_lr);
  const double alpha_loss = temp.update(mean_logp);

  const SacUpdateStats st = a.update(batch.view(), ra);
  EXPECT_TRUE(std::equal(q.begin(), q.end(), a.critics().params()));
  EXPECT_TRUE(std::equal(qt.begin(), qt.end(), a.critics().targetParams()));
  EXPECT_TRUE(std::equal(pa.begin(), pa.end(), a.actorParameters()));
  EXPECT_DOUBLE_EQ(st.critic_loss, critic_loss);
  EXPECT_DOUBLE_EQ(st.actor_loss, actor_loss);
  EXPECT_DOUBLE_EQ(st.entropy, -mean_logp);
  EXPECT_DOUBLE_EQ(st.alpha_loss, alpha_loss);
  EXPECT_DOUBLE_EQ(st.alpha, temp.alpha());
  EXPECT_DOUBLE_EQ(a.alpha(), temp.alpha());
  EXPECT_EQ(ra.state(), rb.state());  // exactly 2 * batch * act_dim normals consumed
}

TEST(Sac, PolyakIsExact) {
  Rng init(5);
  SacConfig c = smallConfig(16);
  Sac sac(4, ActionBox::symmetric(2, 1.0), c, init);
  const Batch b = randomBatch<float>(16, 4, 2, 1.0, 3);
  Rng rng(1);
  sac.update(b.view(), rng);  // online and target now differ
  const size_t n = sac.critics().totalParamCount();
  std::vector<float> before(sac.critics().targetParams(), sac.critics().targetParams() + n);
  sac.update(b.view(), rng);
  const float keep = static_cast<float>(1.0 - c.tau), mix = static_cast<float>(c.tau);
  size_t moved = 0;
  for (size_t i = 0; i < n; ++i) {
    const float expected = before[i] * keep + mix * sac.critics().params()[i];
    ASSERT_EQ(sac.critics().targetParams()[i], expected) << i;
    moved += sac.critics().targetParams()[i] != before[i];
  }
  EXPECT_GT(moved, n / 2);
}

// Parameters of the actor, both critics and both targets after n updates.
std::vector<float> trainedState(int threads, int updates) {
  SacConfig c;
  c.hidden = {64, 64};
  c.batch_size = 32;
  c.threads = threads;
  c.alpha_strategy = AlphaStrategy::kAuto;
  Rng init = Rng::stream(1234, "init");
  Sac sac(11, ActionBox::symmetric(3, 1.0), c, init);
  Rng noise = Rng::stream(1234, "sac_noise");
  for (int u = 0; u < updates; ++u) {
    const Batch b = randomBatch<float>(32, 11, 3, 1.0, 100 + u);
    sac.update(b.view(), noise);
  }
  std::vector<float> s(sac.actorParameters(), sac.actorParameters() + sac.actorParamCount());
  s.insert(s.end(), sac.critics().params(), sac.critics().params() + sac.critics().totalParamCount());
  s.insert(s.end(), sac.critics().targetParams(), sac.critics().targetParams() + sac.critics().totalParamCount());
  s.push_back(static_cast<float>(sac.alpha()));
  return s;
}

TEST(Sac, SameSeedGivesBitIdenticalParameters) {
  const std::vector<float> a = trainedState(1, 20), b = trainedState(1, 20);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  // two threads: deterministic too, and equal to one thread up to float summation order
  const std::vector<float> t2a = trainedState(2, 20), t2b = trainedState(2, 20);
  EXPECT_EQ(std::memcmp(t2a.data(), t2b.data(), a.size() * sizeof(float)), 0);
  double max_diff = 0;
  for (size_t i = 0; i < a.size(); ++i) max_diff = std::max(max_diff, std::fabs(double(a[i]) - t2a[i]));
  EXPECT_LT(max_diff, 1e-3);
  const std::vector<float> other = trainedState(1, 21);
  EXPECT_NE(std::memcmp(a.data(), other.data(), a.size() * sizeof(float)), 0);
}

// A batch smaller than the team leaves a thread without rows: its gradient share must be zero,
// not stale, so 1 and 2 threads agree.
TEST(Sac, TwoThreadsAgreeWithOneOnATinyBatch) {
  std::vector<std::vector<float>> states;
  for (int threads : {1, 2}) {
    SacConfig c = smallConfig(8);
    c.threads = threads;
    Rng init(12), noise(13);
    Sac sac(4, ActionBox::symmetric(2, 1.0), c, init);
    const Batch big = randomBatch<float>(8, 4, 2, 1.0, 14), one = randomBatch<float>(1, 4, 2, 1.0, 15);
    sac.update(big.view(), noise);
    sac.update(one.view(), noise);
    sac.update(big.view(), noise);
    std::vector<float> s(sac.actorParameters(), sac.actorParameters() + sac.actorParamCount());
    s.insert(s.end(), sac.critics().params(), sac.critics().params() + sac.critics().totalParamCount());
    states.push_back(s);
  }
  for (size_t i = 0; i < states[0].size(); ++i) ASSERT_NEAR(states[0][i], states[1][i], 1e-5) << i;
}

TEST(Sac, GenomeApiAndFreshActorOptimiser) {
  Rng init(6);
  Sac sac(4, ActionBox::symmetric(2, 1.0), smallConfig(8), init);
  const Batch b = randomBatch<float>(8, 4, 2, 1.0, 4);
  Rng rng(2);
  sac.update(b.view(), rng);
  EXPECT_EQ(sac.actorOptimizer().stepCount(), 1);
  std::vector<float> genome(sac.actorParamCount());
  for (size_t i = 0; i < genome.size(); ++i) genome[i] = 0.001f * static_cast<float>(i);
  sac.setActorParameters(genome.data());
  EXPECT_TRUE(std::equal(genome.begin(), genome.end(), sac.actorParameters()));
  sac.resetActorOptimizer();
  EXPECT_EQ(sac.actorOptimizer().stepCount(), 0);
  EXPECT_EQ(sac.critics().optimizer().stepCount(), 1);  // the shared critics keep theirs
}

TEST(Sac, CheckpointReproducesTheNextUpdate) {
  SacConfig c = smallConfig(8);
  c.alpha_strategy = AlphaStrategy::kAuto;
  Rng i1(7), i2(8);
  Sac a(4, ActionBox::symmetric(2, 1.0), c, i1), b(4, ActionBox::symmetric(2, 1.0), c, i2);
  const Batch batch = randomBatch<float>(8, 4, 2, 1.0, 6);
  Rng rng(3);
  for (int u = 0; u < 3; ++u) a.update(batch.view(), rng);
  std::stringstream s;
  a.save(s);
  b.load(s);
  Rng ra(4), rb(4);
  const SacUpdateStats sa = a.update(batch.view(), ra), sb = b.update(batch.view(), rb);
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_TRUE(std::equal(a.actorParameters(), a.actorParameters() + a.actorParamCount(), b.actorParameters()));
  EXPECT_TRUE(std::equal(a.critics().targetParams(), a.critics().targetParams() + a.critics().totalParamCount(),
                         b.critics().targetParams()));
  EXPECT_EQ(a.alpha(), b.alpha());
  // a different architecture is refused
  SacConfig other = c;
  other.hidden = {8, 7};
  Rng i3(9);
  Sac d(4, ActionBox::symmetric(2, 1.0), other, i3);
  std::stringstream s2;
  a.save(s2);
  EXPECT_THROW(d.load(s2), std::runtime_error);
}

TEST(Sac, RejectsMismatchedBatches) {
  Rng init(1);
  Sac sac(4, ActionBox::symmetric(2, 1.0), smallConfig(8), init);
  Rng rng(1);
  const Batch big = randomBatch<float>(9, 4, 2, 1.0, 1);
  EXPECT_THROW(sac.update(big.view(), rng), std::invalid_argument);
  const Batch wrong = randomBatch<float>(8, 5, 2, 1.0, 1);
  EXPECT_THROW(sac.update(wrong.view(), rng), std::invalid_argument);
}

// One-step episodes (terminated), reward -(a - 0.25)^2 / 0.16 on the +-0.4 box: SAC's
// deterministic action must move to about 0.25. Exercises every part of update() together.
TEST(Sac, LearnsAOneStepProblem) {
  SacConfig c;
  c.hidden = {32, 32};
  c.batch_size = 64;
  c.alpha = 0.01;
  Rng init(10);
  Sac sac(1, ActionBox::symmetric(1, 0.4), c, init);
  Batch b(64, 1, 1);
  b.size = 64;
  Rng data(11), noise(12);
  for (int u = 0; u < 1500; ++u) {
    for (int i = 0; i < 64; ++i) {
      const float a = static_cast<float>(data.uniform(-0.4, 0.4));
      b.obs[i] = b.next_obs[i] = 0.5f;
      b.act[i] = a;
      b.reward[i] = -(a - 0.25f) * (a - 0.25f) / 0.16f;
      b.terminated[i] = 1;
      b.truncated[i] = 0;
    }
    sac.update(b.view(), noise);
  }
  GaussianPolicy policy(sac.actor(), sac.actorParameters());
  const double obs = 0.5;
  double action = 0;
  policy.actDeterministic(&obs, &action);
  EXPECT_NEAR(action, 0.25, 0.05);
}

}  // namespace
}  // namespace cemsac::rl
