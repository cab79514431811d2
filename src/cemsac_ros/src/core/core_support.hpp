// Small helpers shared by the core's sources (private: not installed, not part of the API).
#pragma once

#include <cstddef>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cemsac/rl/batch.hpp"

namespace cemsac::detail {

// A number as validate() messages print it ("0.005", "1e-06").
inline std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Copies rows [r0, r1) of `cols` values from src (leading dimension ld_src) to dst (ld_dst).
template <class S>
void copyRows(const S* src, int ld_src, S* dst, int ld_dst, int cols, int r0, int r1) {
  for (int r = r0; r < r1; ++r) {
    std::memcpy(dst + static_cast<size_t>(r) * ld_dst, src + static_cast<size_t>(r) * ld_src, sizeof(S) * cols);
  }
}

// Checks a batch against an agent's sizes; `who` names the agent ("Sac") and `limit_field` the
// config field that bounds the batch size ("SacConfig.batch_size"). Called on every update:
// the names are C strings so that nothing is allocated unless the check fails.
template <class S>
void checkBatch(const rl::BatchView<S>& b, int max_rows, int obs_dim, int act_dim, const char* who,
                const char* limit_field) {
  if (b.size < 1 || b.size > max_rows) {
    throw std::invalid_argument(std::string(who) + ": batch size " + std::to_string(b.size) + " is outside [1, " +
                                std::to_string(max_rows) + "] (" + limit_field + ")");
  }
  if (b.obs_dim != obs_dim || b.act_dim != act_dim) {
    throw std::invalid_argument(std::string(who) + ": batch has obs_dim " + std::to_string(b.obs_dim) + ", act_dim " +
                                std::to_string(b.act_dim) + "; this agent has " + std::to_string(obs_dim) + ", " +
                                std::to_string(act_dim));
  }
  if (!b.obs || !b.act || !b.reward || !b.next_obs || !b.terminated) {
    throw std::invalid_argument(std::string(who) + ": batch has a null array (obs, act, reward, next_obs and terminated are required)");
  }
}

}  // namespace cemsac::detail
