// Explicit, reproducible random number streams for the whole project.
//
// Every stochastic function in cemsac takes an Rng&. Streams are derived from one root seed and
// a stream name (and index), so that, for example, env slot 3's reset noise never shares a
// sequence with the CEM sampler or the replay-buffer sampler, and a run is reproduced bit for
// bit from its seed. The generator (xoshiro256++) and the distributions are written here
// rather than taken from <random>: std's distributions are implementation-defined, so their
// output may change with the standard library, which would silently change published runs.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace cemsac {

// splitmix64: the recommended seeder for xoshiro; also used to mix stream ids.
inline uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a over a stream name: a stable 64-bit id (std::hash is not stable across builds).
inline uint64_t streamNameHash(std::string_view name) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

// The seed of stream (name, index) under a root seed. Different names or indices give
// statistically independent streams; the same triple always gives the same seed.
inline uint64_t deriveSeed(uint64_t root, std::string_view name, uint64_t index = 0) {
  uint64_t x = root;
  uint64_t a = splitmix64(x);
  x ^= streamNameHash(name);
  uint64_t b = splitmix64(x);
  x ^= index * 0xd1342543de82ef95ULL + 0x2545f4914f6cdd1dULL;
  uint64_t c = splitmix64(x);
  return a ^ (b << 1) ^ (c << 2) ^ c;
}

// xoshiro256++ with uniform, normal and integer draws. State is 4 words, saved and restored
// exactly by state()/setState() (checkpoints resume the same sequence).
class Rng {
 public:
  using State = std::array<uint64_t, 4>;

  explicit Rng(uint64_t seed = 0) { reseed(seed); }
  // The stream (name, index) of a root seed; see deriveSeed().
  static Rng stream(uint64_t root, std::string_view name, uint64_t index = 0) {
    return Rng(deriveSeed(root, name, index));
  }

  void reseed(uint64_t seed) {
    uint64_t x = seed;
    for (auto& w : s_) w = splitmix64(x);
  }

  uint64_t nextU64() {
    const uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }
  // Uniform in [low, high), as numpy's uniform(low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Uniform integer in [0, n), n > 0, without modulo bias (Lemire's method).
  uint64_t uniformInt(uint64_t n) {
    __uint128_t m = static_cast<__uint128_t>(nextU64()) * n;
    uint64_t l = static_cast<uint64_t>(m);
    if (l < n) {
      const uint64_t t = (0 - n) % n;
      while (l < t) {
        m = static_cast<__uint128_t>(nextU64()) * n;
        l = static_cast<uint64_t>(m);
      }
    }
    return static_cast<uint64_t>(m >> 64);
  }
  // Standard normal by Box-Muller. No cached second value, so the state is the 4 words only.
  // Each draw takes exactly two nextU64() words, a then b: normal() == normalFromWords(a, b).
  double normal() {
    const uint64_t a = nextU64();
    const uint64_t b = nextU64();
    return normalFromWords(a, b);
  }
  // The normal that two words give, so that a caller can take the words in stream order (cheap)
  // and transform them elsewhere (log, sqrt and cos are most of a draw's cost), e.g. on the
  // threads that use the values.
  static double normalFromWords(uint64_t a, uint64_t b) {
    // 1 - u lies in (0, 1], so the log is finite.
    const double u1 = 1.0 - static_cast<double>(a >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

  const State& state() const { return s_; }
  void setState(const State& s) { s_ = s; }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State s_{};
};

}  // namespace cemsac
