// nn/adam.hpp: two steps against hand-computed values, the split/threaded form, reset,
// validation messages, checkpoints; the AVX-512 and generic builds of the pass bit for bit, and
// the fused Polyak average against the formula.
#include "cemsac/nn/adam.hpp"

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/nn/gemm/bf16.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

namespace cemsac::nn {
namespace {

// p0 = 1, lr 1e-3, betas 0.9/0.999, eps 1e-8, gradients 0.5 then -1:
// step 1: m = 0.05, v = 0.00025, step size = 1e-3 / 0.1 = 0.01,
//         denom = sqrt(0.00025) / sqrt(0.001) + 1e-8 = 0.50000001,
//         p = 1 - 0.01 * 0.05 / 0.50000001 = 0.99900000002
// step 2: m = 0.9 * 0.05 - 0.1 = -0.055, v = 0.999 * 0.00025 + 0.001 = 0.00124975,
//         step size = 1e-3 / 0.19, denom = sqrt(0.00124975 / 0.001999) + 1e-8 = 0.79068806087525,
//         p = 0.99900000002 + (1e-3 / 0.19) * 0.055 / 0.79068806087525 = 0.99936610354241
TEST(Adam, TwoStepsHandComputedDouble) {
  AdamT<double> adam(1, AdamConfig());
  double p = 1.0;
  double g = 0.5;
  adam.step(&p, &g);
  EXPECT_NEAR(adam.firstMoment()[0], 0.05, 1e-16);
  EXPECT_NEAR(adam.secondMoment()[0], 0.00025, 1e-18);
  EXPECT_NEAR(p, 0.99900000002, 1e-15);
  g = -1.0;
  adam.step(&p, &g);
  EXPECT_NEAR(adam.firstMoment()[0], -0.055, 1e-16);
  EXPECT_NEAR(adam.secondMoment()[0], 0.00124975, 1e-17);
  EXPECT_NEAR(p, 0.99936610354241, 1e-13);
  EXPECT_EQ(adam.stepCount(), 2);
}

TEST(Adam, TwoStepsHandComputedFloat) {
  Adam adam(1, AdamConfig());
  float p = 1.0f, g = 0.5f;
  adam.step(&p, &g);
  EXPECT_NEAR(p, 0.99900000002, 2e-7);
  g = -1.0f;
  adam.step(&p, &g);
  EXPECT_NEAR(p, 0.99936610354241, 2e-7);
}

TEST(Adam, SplitFormSumsGradientBuffersAndEqualsOneStep) {
  const size_t n = 37;
  std::vector<float> p1(n), p2(n), g(n), ga(n), gb(n);
  for (size_t i = 0; i < n; ++i) {
    p1[i] = p2[i] = 0.1f * i;
    ga[i] = 0.5f - 0.03f * i;
    gb[i] = -0.25f + 0.01f * i;
    g[i] = ga[i] + gb[i];
  }
  Adam whole(n, AdamConfig()), split(n, AdamConfig());
  for (int step = 0; step < 3; ++step) {
    whole.step(p1.data(), g.data());
    split.beginStep();
    const float* gs[2] = {ga.data(), gb.data()};
    split.applyRange(p2.data(), gs, 2, 0, 20);
    split.applyRange(p2.data(), gs, 2, 20, n);
  }
  EXPECT_EQ(p1, p2);  // bit-identical: same elementwise arithmetic
}

// A range longer than the update's blocks, split off the block grid, with three gradient buffers
// (the slot-order sum): bit-identical to one step on the summed gradient, and within float
// rounding of the formula evaluated in double.
TEST(Adam, ThreeGradientBuffersOverManyBlocks) {
  const size_t n = 1300;
  std::vector<float> p1(n), p2(n), g(n), ga(n), gb(n), gc(n);
  std::vector<double> pd(n), md(n, 0.0), vd(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    p1[i] = p2[i] = 0.001f * i - 0.5f;
    pd[i] = p1[i];
  }
  Adam whole(n, AdamConfig()), split(n, AdamConfig());
  for (int step = 1; step <= 3; ++step) {
    for (size_t i = 0; i < n; ++i) {
      ga[i] = std::sin(0.01f * i + step);
      gb[i] = 0.25f * std::cos(0.03f * i);
      gc[i] = -0.125f * step;
      g[i] = (ga[i] + gb[i]) + gc[i];
    }
    whole.step(p1.data(), g.data());
    split.beginStep();
    const float* gs[3] = {ga.data(), gb.data(), gc.data()};
    split.applyRange(p2.data(), gs, 3, 0, 700);
    split.applyRange(p2.data(), gs, 3, 700, n);
    const double bc1 = 1 - std::pow(0.9, step), bc2 = 1 - std::pow(0.999, step);
    for (size_t i = 0; i < n; ++i) {
      const double gi = g[i];
      md[i] = 0.9 * md[i] + 0.1 * gi;
      vd[i] = 0.999 * vd[i] + 0.001 * gi * gi;
      pd[i] -= 1e-3 / bc1 * md[i] / (std::sqrt(vd[i] / bc2) + 1e-8);
    }
  }
  EXPECT_EQ(p1, p2);
  for (size_t i = 0; i < n; ++i) ASSERT_NEAR(p2[i], pd[i], 2e-6) << i;
}

// Same bits as a float array (== would call two NaNs different and -0 equal to 0).
bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Values over many magnitudes: tiny and huge gradients, zeros, denormals, alternating signs, so
// that sqrt, the division and the eps floor all see their edge cases.
float spread(size_t i, int step) {
  const float mags[] = {0.0f, 1e-30f, 1e-8f, 3e-4f, 0.5f, 7.0f, 1e6f, 1e-40f};
  const float sign = ((i * 7 + static_cast<size_t>(step)) % 3 == 0) ? -1.0f : 1.0f;
  return sign * mags[(i + static_cast<size_t>(step)) % 8] * (1.0f + 0.001f * static_cast<float>(i % 17));
}

// The AVX-512 build (where this CPU has AVX-512F; else both calls run the generic build and the
// test still checks the fused paths against each other) and the generic build of the pass: the
// same bits for 1, 2 and 3 gradient buffers, plain, with the fused Polyak average and with it and
// the bf16 roundings, over a length that leaves a tail after the 16-lane loop and a range that
// starts off the lane grid. The roundings are nn::roundToBf16 of the stepped values.
TEST(Adam, VectorisedAndGenericBuildsGiveTheSameBits) {
  const size_t n = 1000 + 13;
  for (int num_grads : {1, 2, 3}) {
    for (int mode : {0, 1, 2}) {  // plain, Polyak, Polyak and the roundings
      std::vector<float> pa(n), pb(n), ta(n), tb(n);
      std::vector<uint16_t> rpa(n, 0), rpb(n, 1), rta(n, 2), rtb(n, 3);
      std::vector<std::vector<float>> g(num_grads, std::vector<float>(n));
      for (size_t i = 0; i < n; ++i) pa[i] = pb[i] = ta[i] = tb[i] = spread(i, 11) + 0.25f;
      Adam va(n, AdamConfig()), ge(n, AdamConfig());
      for (int step = 1; step <= 4; ++step) {
        for (int k = 0; k < num_grads; ++k) {
          for (size_t i = 0; i < n; ++i) g[k][i] = spread(i + 31 * k, step);
        }
        const float* gs[3] = {g[0].data(), g[num_grads > 1 ? 1 : 0].data(), g[num_grads > 2 ? 2 : 0].data()};
        va.beginStep();
        ge.beginStep();
        AdamAlso<float> xa, xb;
        if (mode >= 1) {
          xa.target = ta.data();
          xb.target = tb.data();
          xa.tau = xb.tau = 0.005;
        }
        if (mode == 2) {
          xa.params_bf16 = rpa.data();
          xa.target_bf16 = rta.data();
          xb.params_bf16 = rpb.data();
          xb.target_bf16 = rtb.data();
        }
        for (const auto& [b, e] : {std::pair<size_t, size_t>{0, 5}, {5, 600}, {600, n}}) {
          va.applyRangeWith(pa.data(), gs, num_grads, b, e, xa, true);
          ge.applyRangeWith(pb.data(), gs, num_grads, b, e, xb, false);
        }
      }
      const std::vector<float> ma(va.firstMoment(), va.firstMoment() + n), mb(ge.firstMoment(), ge.firstMoment() + n);
      const std::vector<float> sa(va.secondMoment(), va.secondMoment() + n),
          sb(ge.secondMoment(), ge.secondMoment() + n);
      EXPECT_TRUE(sameBits(pa, pb)) << num_grads << " buffers, mode " << mode;
      EXPECT_TRUE(sameBits(ma, mb)) << num_grads << " buffers, mode " << mode;
      EXPECT_TRUE(sameBits(sa, sb)) << num_grads << " buffers, mode " << mode;
      EXPECT_TRUE(sameBits(ta, tb)) << num_grads << " buffers, mode " << mode;
      if (mode == 2) {
        std::vector<uint16_t> want_p(n), want_t(n);
        roundToBf16(pa.data(), want_p.data(), n);
        roundToBf16(ta.data(), want_t.data(), n);
        EXPECT_EQ(rpa, want_p) << num_grads << " buffers";
        EXPECT_EQ(rpb, want_p) << num_grads << " buffers";
        EXPECT_EQ(rta, want_t) << num_grads << " buffers";
        EXPECT_EQ(rtb, want_t) << num_grads << " buffers";
      }
      for (size_t i = 0; i < n; ++i) ASSERT_TRUE(std::isfinite(pa[i])) << i;
    }
  }
}

// applyRangeWith a target = applyRange, then target = target (1 - tau) + tau p in float, bit for
// bit. A rounding of the parameters without the target's, with a target, is refused.
TEST(Adam, FusedPolyakIsTheStepThenTheAverage) {
  const size_t n = 777;
  const double tau = 0.005;
  std::vector<float> p1(n), p2(n), t1(n), t2(n), ga(n), gb(n);
  for (size_t i = 0; i < n; ++i) {
    p1[i] = p2[i] = 0.01f * static_cast<float>(i % 50) - 0.2f;
    t1[i] = t2[i] = p1[i] + 0.03f;
  }
  Adam fused(n, AdamConfig()), plain(n, AdamConfig());
  const float keep = static_cast<float>(1.0 - tau), mix = static_cast<float>(tau);
  AdamAlso<float> also;
  also.target = t1.data();
  also.tau = tau;
  for (int step = 1; step <= 3; ++step) {
    for (size_t i = 0; i < n; ++i) {
      ga[i] = std::sin(0.02f * static_cast<float>(i) * step);
      gb[i] = 0.1f * std::cos(0.05f * static_cast<float>(i));
    }
    const float* gs[2] = {ga.data(), gb.data()};
    fused.beginStep();
    fused.applyRangeWith(p1.data(), gs, 2, 0, n, also);
    plain.beginStep();
    plain.applyRange(p2.data(), gs, 2, 0, n);
    for (size_t i = 0; i < n; ++i) t2[i] = t2[i] * keep + mix * p2[i];
  }
  EXPECT_TRUE(sameBits(p1, p2));
  EXPECT_TRUE(sameBits(t1, t2));
  EXPECT_FALSE(sameBits(t1, p1));  // the target lags: the average really ran
  std::vector<uint16_t> r(n);
  also.params_bf16 = r.data();
  const float* gs[2] = {ga.data(), gb.data()};
  fused.beginStep();
  EXPECT_THROW(fused.applyRangeWith(p1.data(), gs, 2, 0, n, also), std::logic_error);
}

TEST(Adam, ResetStartsAFreshOptimiser) {
  Adam a(3, AdamConfig()), fresh(3, AdamConfig());
  std::vector<float> p{1, 2, 3}, q{1, 2, 3}, g{0.1f, -0.2f, 0.3f};
  a.step(p.data(), g.data());
  a.step(p.data(), g.data());
  a.reset();
  EXPECT_EQ(a.stepCount(), 0);
  p = q;
  a.step(p.data(), g.data());
  fresh.step(q.data(), g.data());
  EXPECT_EQ(p, q);
}

TEST(Adam, ValidateNamesTheField) {
  AdamConfig c;
  c.beta2 = 1.0;
  try {
    c.validate("SacConfig.critic_adam");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SacConfig.critic_adam.beta2 = 1 is invalid; use a value in [0, 1)"),
              std::string::npos)
        << e.what();
  }
  c = AdamConfig();
  c.lr = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(Adam, CheckpointRoundTripAndSizeCheck) {
  Adam a(4, AdamConfig());
  std::vector<float> p{1, 2, 3, 4}, g{0.1f, 0.2f, -0.3f, 0.4f};
  a.step(p.data(), g.data());
  std::stringstream s;
  a.save(s);
  Adam b(4, AdamConfig());
  b.load(s);
  EXPECT_EQ(b.stepCount(), 1);
  std::vector<float> pa = p, pb = p;
  a.step(pa.data(), g.data());
  b.step(pb.data(), g.data());
  EXPECT_EQ(pa, pb);
  std::stringstream s2;
  a.save(s2);
  Adam c(5, AdamConfig());
  EXPECT_THROW(c.load(s2), std::runtime_error);
}

}  // namespace
}  // namespace cemsac::nn
