// rl/critic_ensemble.hpp: the critic loss and target of SAC (with log pi) and TD3 (without)
// against the formula evaluated here, its parameter gradient against finite differences, the
// update with 1, 2 and 3 threads (deterministic, and equal up to summation order), and
// checkpoints that are the twin critics' bytes.
#include "cemsac/rl/critic_ensemble.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

constexpr int kObs = 3, kAct = 2, kRows = 7;
constexpr double kGamma = 0.9, kTau = 0.1;

// A batch with random values (two terminated rows), target actions and log pi of its own.
template <class S>
struct Data {
  std::vector<S> obs, act, reward, next, terminated, next_act, logp;
  BatchView<S> view;
  explicit Data(uint64_t seed) {
    Rng rng(seed);
    auto fill = [&](std::vector<S>& v, size_t n, double lo, double hi) {
      v.resize(n);
      for (auto& x : v) x = static_cast<S>(rng.uniform(lo, hi));
    };
    fill(obs, kRows * kObs, -1, 1);
    fill(act, kRows * kAct, -1, 1);
    fill(reward, kRows, -1, 1);
    fill(next, kRows * kObs, -1, 1);
    fill(next_act, kRows * kAct, -1, 1);
    fill(logp, kRows, -2, 1);
    terminated.assign(kRows, S(0));
    terminated[2] = terminated[5] = S(1);
    view.size = kRows;
    view.obs_dim = kObs;
    view.act_dim = kAct;
    view.obs = obs.data();
    view.act = act.data();
    view.reward = reward.data();
    view.next_obs = next.data();
    view.terminated = terminated.data();
  }
};

template <class S>
struct Ensemble {
  CriticEnsembleT<S> c;
  explicit Ensemble(int threads) : c(kObs, kAct, {6, 5}, kRows, threads, nn::AdamConfig(), kGamma, kTau) {
    Rng rng(41);
    c.initialize(nn::Init::kTorchDefault, rng);
  }
  // the target actions: the data's a' into the action columns of the target input
  template <class D>
  auto targetActions(const D& d) {
    return [this, &d](int r0, int r1) {
      for (int r = r0; r < r1; ++r) {
        std::copy_n(d.next_act.begin() + r * kAct, kAct, c.targetInput() + r * (kObs + kAct) + kObs);
      }
    };
  }
};

// y and L_Q from the formula, in double, from the critics' own Q values.
template <class S>
void reference(CriticEnsembleT<S>& c, const Data<S>& d, bool with_logp, double alpha, std::vector<double>& y,
               double& loss) {
  const int W = kObs + kAct;
  std::vector<S> x(kRows * W), xn(kRows * W), q1(kRows), q2(kRows), q1t(kRows), q2t(kRows);
  for (int r = 0; r < kRows; ++r) {
    std::copy_n(d.obs.begin() + r * kObs, kObs, x.begin() + r * W);
    std::copy_n(d.act.begin() + r * kAct, kAct, x.begin() + r * W + kObs);
    std::copy_n(d.next.begin() + r * kObs, kObs, xn.begin() + r * W);
    std::copy_n(d.next_act.begin() + r * kAct, kAct, xn.begin() + r * W + kObs);
  }
  c.twin().forward(true, xn.data(), 0, kRows, q1t.data(), q2t.data());
  c.twin().forward(false, x.data(), 0, kRows, q1.data(), q2.data());
  y.resize(kRows);
  loss = 0;
  for (int r = 0; r < kRows; ++r) {
    const double entropy = with_logp ? alpha * d.logp[r] : 0.0;
    y[r] = d.reward[r] + kGamma * (1 - d.terminated[r]) * (std::min<double>(q1t[r], q2t[r]) - entropy);
    loss += ((q1[r] - y[r]) * (q1[r] - y[r]) + (q2[r] - y[r]) * (q2[r] - y[r])) / kRows;
  }
}

TEST(CriticEnsemble, SacTargetAndLossAreTheFormula) {
  Ensemble<double> e(1);
  const Data<double> d(3);
  auto ta = e.targetActions(d);
  e.c.lossRows(d.view, ta, d.logp.data(), 0.3, 0, kRows, 0);
  std::vector<double> y;
  double loss;
  reference(e.c, d, true, 0.3, y, loss);
  for (int r = 0; r < kRows; ++r) EXPECT_NEAR(e.c.y()[r], y[r], 1e-12) << r;
  EXPECT_NEAR(e.c.slotLoss(0), loss, 1e-12);
  // the terminated rows do not bootstrap
  EXPECT_EQ(e.c.y()[2], d.reward[2]);
  // the control: the entropy term is there (another alpha gives other targets)
  e.c.lossRows(d.view, ta, d.logp.data(), 0.0, 0, kRows, 0);
  EXPECT_NE(e.c.y()[0], y[0]);
}

TEST(CriticEnsemble, Td3TargetHasNoEntropyTerm) {
  Ensemble<double> e(1);
  const Data<double> d(4);
  auto ta = e.targetActions(d);
  e.c.lossRows(d.view, ta, nullptr, 0.7, 0, kRows, 0);  // alpha is unused without log pi
  std::vector<double> y;
  double loss;
  reference(e.c, d, false, 0.0, y, loss);
  for (int r = 0; r < kRows; ++r) EXPECT_NEAR(e.c.y()[r], y[r], 1e-12) << r;
  EXPECT_NEAR(e.c.slotLoss(0), loss, 1e-12);
}

TEST(CriticEnsemble, LossGradientMatchesFiniteDifferences) {
  for (const bool with_logp : {true, false}) {
    Ensemble<double> e(1);
    const Data<double> d(5);
    auto ta = e.targetActions(d);
    const double* logp = with_logp ? d.logp.data() : nullptr;
    e.c.lossRows(d.view, ta, logp, 0.2, 0, kRows, 0);
    const TwinCriticT<double>& twin = e.c.twin();
    std::vector<double> g(twin.slotGrad(0), twin.slotGrad(0) + twin.paramCount() * 2);
    // y is a fixed target (no gradient through Q'): only the online parameters matter
    test::expectGradientOk(test::checkGradient(e.c.twin().mutableParams(), g.data(), g.size(),
                                               [&] {
                                                 std::vector<double> y;
                                                 double loss;
                                                 reference(e.c, d, with_logp, 0.2, y, loss);
                                                 return loss;
                                               }),
                           with_logp ? "SAC critic loss" : "TD3 critic loss");
  }
}

TEST(CriticEnsemble, AnEmptyRowRangeGivesAZeroGradient) {
  Ensemble<double> e(2);
  const Data<double> d(6);
  auto ta = e.targetActions(d);
  e.c.lossRows(d.view, ta, d.logp.data(), 0.2, 0, kRows, 1);
  const TwinCriticT<double>& twin = e.c.twin();
  ASSERT_NE(*std::max_element(twin.slotGrad(1), twin.slotGrad(1) + twin.totalParamCount()), 0.0);
  e.c.lossRows(d.view, ta, d.logp.data(), 0.2, 3, 3, 1);
  for (size_t i = 0; i < twin.totalParamCount(); ++i) ASSERT_EQ(twin.slotGrad(1)[i], 0.0) << i;
  EXPECT_EQ(e.c.slotLoss(1), 0.0);
}

std::vector<float> updated(int threads, bool with_logp, double* loss = nullptr) {
  Ensemble<float> e(threads);
  const Data<float> d(7);
  auto ta = e.targetActions(d);
  e.c.update(d.view, ta, with_logp ? d.logp.data() : nullptr, 0.2f);
  if (loss) *loss = e.c.loss();
  const TwinCriticT<float>& twin = e.c.twin();
  std::vector<float> p(twin.params(), twin.params() + twin.totalParamCount());
  p.insert(p.end(), twin.targetParams(), twin.targetParams() + twin.totalParamCount());
  return p;
}

TEST(CriticEnsemble, UpdateIsDeterministicPerThreadCountAndAgreesAcrossCounts) {
  for (const bool with_logp : {true, false}) {
    double l1, l2, l3;
    const std::vector<float> one = updated(1, with_logp, &l1), two = updated(2, with_logp, &l2),
                             three = updated(3, with_logp, &l3);
    EXPECT_EQ(one, updated(1, with_logp));
    EXPECT_EQ(two, updated(2, with_logp));
    EXPECT_EQ(three, updated(3, with_logp));
    // the same step up to float summation order
    for (size_t i = 0; i < one.size(); ++i) {
      ASSERT_NEAR(two[i], one[i], 1e-5) << i;
      ASSERT_NEAR(three[i], one[i], 1e-5) << i;
    }
    EXPECT_NEAR(l2, l1, 1e-5 * std::max(1.0, l1));
    EXPECT_NEAR(l3, l1, 1e-5 * std::max(1.0, l1));
    // the step moved the critics and the targets
    Ensemble<float> fresh(1);
    const TwinCriticT<float>& twin = fresh.c.twin();
    std::vector<float> before(twin.params(), twin.params() + twin.totalParamCount());
    before.insert(before.end(), twin.targetParams(), twin.targetParams() + twin.totalParamCount());
    EXPECT_NE(one, before);
  }
}

TEST(CriticEnsemble, CheckpointIsTheTwinCriticsBytes) {
  Ensemble<float> e(2);
  const Data<float> d(8);
  auto ta = e.targetActions(d);
  e.c.update(d.view, ta, d.logp.data(), 0.2f);
  std::ostringstream mine, twins;
  e.c.save(mine);
  e.c.twin().save(twins);
  EXPECT_EQ(mine.str(), twins.str());
  Ensemble<float> back(1);
  std::istringstream is(mine.str());
  back.c.load(is);
  std::ostringstream again;
  back.c.save(again);
  EXPECT_EQ(again.str(), mine.str());
}

}  // namespace
}  // namespace cemsac::rl
