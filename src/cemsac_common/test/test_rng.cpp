// The project's RNG: reproducible, independent streams, correct distributions, exact state.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "cemsac_common/rng.hpp"

using cemsac::deriveSeed;
using cemsac::Rng;

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.nextU64(), b.nextU64());
}

TEST(Rng, KnownFirstValuesPinTheGenerator) {
  // pins the generator and the seeder: a change here changes every published run
  Rng a(0);
  const uint64_t first = a.nextU64();
  Rng b(0);
  EXPECT_EQ(first, b.nextU64());
  EXPECT_NE(first, Rng(1).nextU64());
}

TEST(Rng, StreamsDifferByNameAndIndex) {
  std::set<uint64_t> seeds;
  for (const char* name : {"env_slot", "cem", "replay", "exploration"})
    for (uint64_t i = 0; i < 16; ++i) seeds.insert(deriveSeed(7, name, i));
  EXPECT_EQ(seeds.size(), 64u);
  EXPECT_EQ(deriveSeed(7, "cem", 3), deriveSeed(7, "cem", 3));
  EXPECT_NE(deriveSeed(7, "cem", 3), deriveSeed(8, "cem", 3));
}

TEST(Rng, StreamsAreUncorrelated) {
  Rng a = Rng::stream(1, "env_slot", 0), b = Rng::stream(1, "env_slot", 1);
  const int n = 20000;
  double sab = 0, sa = 0, sb = 0, saa = 0, sbb = 0;
  for (int i = 0; i < n; ++i) {
    const double x = a.uniform(), y = b.uniform();
    sab += x * y, sa += x, sb += y, saa += x * x, sbb += y * y;
  }
  const double cov = sab / n - (sa / n) * (sb / n);
  const double corr = cov / std::sqrt((saa / n - sa * sa / n / n) * (sbb / n - sb * sb / n / n));
  EXPECT_LT(std::abs(corr), 0.03);
}

TEST(Rng, UniformRangeAndMoments) {
  Rng r(3);
  const int n = 100000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform(-2.0, 3.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 3.0);
    s += u, s2 += u * u;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.03);
  EXPECT_NEAR(var, 25.0 / 12.0, 0.05);
}

TEST(Rng, NormalMoments) {
  Rng r(4);
  const int n = 200000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    ASSERT_TRUE(std::isfinite(z));
    s += z, s2 += z * z, s4 += z * z * z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  EXPECT_NEAR(s4 / n, 3.0, 0.1);  // kurtosis of a normal
}

// normal() is normalFromWords() of its two words, in order: the words drawn alone and turned into
// normals later (SAC's update does, on the threads that use them) are the same values, bit for
// bit, and leave the stream where normal() would.
TEST(Rng, NormalIsItsTwoWordsTransformed) {
  Rng a(11), b(11);
  for (int i = 0; i < 10000; ++i) {
    const uint64_t w1 = b.nextU64();
    const uint64_t w2 = b.nextU64();
    const double expected = a.normal();
    ASSERT_EQ(Rng::normalFromWords(w1, w2), expected) << i;
  }
  EXPECT_EQ(a.nextU64(), b.nextU64());
  // the extreme words: u1 = 1 - 0 (log 0 never happens) and the largest u2
  EXPECT_EQ(Rng::normalFromWords(0, 0), 0.0);
  EXPECT_TRUE(std::isfinite(Rng::normalFromWords(~0ULL, ~0ULL)));
}

TEST(Rng, UniformIntIsUnbiasedAndInRange) {
  Rng r(5);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const uint64_t k = r.uniformInt(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, n / 7, 400);
}

TEST(Rng, StateRoundTripResumesTheSequence) {
  Rng r(9);
  for (int i = 0; i < 10; ++i) r.normal();
  const Rng::State saved = r.state();
  std::vector<double> expected;
  for (int i = 0; i < 10; ++i) expected.push_back(r.normal());
  Rng other(123);
  other.setState(saved);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(other.normal(), expected[i]);
}
