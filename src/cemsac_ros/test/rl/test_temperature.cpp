// rl/temperature.hpp: fixed vs automatic alpha, the alpha loss gradient against finite
// differences, the direction and size of one step.
#include "cemsac/rl/temperature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "../gradient_check.hpp"

namespace cemsac::rl {
namespace {

TEST(Temperature, FixedNeverMoves) {
  Temperature t(AlphaStrategy::kFixed, 0.05, -3.0, 3e-4);
  EXPECT_EQ(t.update(-10.0), 0.0);
  EXPECT_EQ(t.alpha(), 0.05);
}

TEST(Temperature, AlphaLossGradientMatchesFiniteDifferences) {
  const double mean_logp = 1.7, target = -3.0;
  double la = std::log(0.2);
  const double analytic = Temperature::lossGradient(mean_logp, target);
  test::expectGradientOk(
      test::checkGradient(&la, &analytic, 1, [&] { return Temperature::loss(la, mean_logp, target); }), "alpha loss");
}

TEST(Temperature, AutoStepMovesAlphaTowardsTheTargetEntropy) {
  // entropy -mean_logp = 1 is above the target -3: alpha must fall; Adam's first step has size lr
  Temperature t(AlphaStrategy::kAuto, 0.2, -3.0, 3e-4);
  const double j = t.update(-1.0);
  EXPECT_NEAR(j, -std::log(0.2) * (-1.0 - 3.0), 1e-15);
  EXPECT_NEAR(t.logAlpha(), std::log(0.2) - 3e-4, 1e-10);
  EXPECT_NEAR(t.alpha(), std::exp(t.logAlpha()), 1e-15);
  // entropy below the target: alpha rises
  Temperature u(AlphaStrategy::kAuto, 0.2, -3.0, 3e-4);
  u.update(5.0);
  EXPECT_GT(u.alpha(), 0.2);
}

TEST(Temperature, CheckpointAndParsing) {
  Temperature a(AlphaStrategy::kAuto, 0.2, -6.0, 3e-4);
  a.update(2.0);
  std::stringstream s;
  a.save(s);
  Temperature b(AlphaStrategy::kAuto, 1.0, 0.0, 3e-4);
  b.load(s);
  EXPECT_EQ(a.alpha(), b.alpha());
  EXPECT_EQ(b.targetEntropy(), -6.0);
  EXPECT_EQ(a.update(1.0), b.update(1.0));
  std::stringstream s2;
  a.save(s2);
  Temperature fixed(AlphaStrategy::kFixed, 0.2, -6.0, 3e-4);
  EXPECT_THROW(fixed.load(s2), std::runtime_error);
  EXPECT_THROW(Temperature(AlphaStrategy::kFixed, 0.0, 0.0, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace cemsac::rl
