#pragma once
// A minibatch of uniform observations and actions, normal rewards and every 7th transition
// terminal: the fixed input of the GEMM backend tests' bitwise SAC comparisons
// (test_gemm_backend.cpp, test_gemm_registry.cpp). Changing it changes what those tests compare,
// not whether they pass.
#include <cstdint>

#include <cemsac_common/rng.hpp>

#include "cemsac/rl/batch.hpp"

namespace cemsac::nn::test {

inline rl::Batch randomBatch(int n, int obs, int act, uint64_t seed) {
  rl::Batch b(n, obs, act);
  b.size = n;
  Rng rng(seed);
  for (auto& v : b.obs) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : b.next_obs) v = static_cast<float>(rng.uniform(-1, 1));
  for (auto& v : b.act) v = static_cast<float>(rng.uniform(-0.9, 0.9));
  for (auto& v : b.reward) v = static_cast<float>(rng.normal());
  for (int i = 0; i < n; ++i) b.terminated[i] = i % 7 == 0 ? 1.0f : 0.0f;
  return b;
}

}  // namespace cemsac::nn::test
