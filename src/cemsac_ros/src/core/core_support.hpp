// Small helpers shared by the core's sources (private: not installed, not part of the API).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cemsac/rl/batch.hpp"
#include "cemsac/rl/critic.hpp"
#include "cemsac/util/binary_io.hpp"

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
    throw std::invalid_argument(std::string(who) +
                                ": batch has a null array (obs, act, reward, next_obs and terminated are required)");
  }
}

// --- what SAC and TD3 share besides the critic ensemble (rl/critic_ensemble.hpp)

// The checks SacConfig and Td3Config have in common, in this order: hidden sizes, the learning
// rates, gamma, tau, batch_size. fail(field, value, allowed) throws; the allowed text recommends
// `source`'s values ("paper" for SAC, "default" for TD3) and its batch size.
template <class Config, class Fail>
void checkOffPolicyConfig(const Config& c, const Fail& fail, const std::string& source, const char* batch_size) {
  if (c.hidden.empty()) fail("hidden", "[]", "give at least one hidden layer size (default [256, 256])");
  for (size_t i = 0; i < c.hidden.size(); ++i) {
    if (c.hidden[i] <= 0) fail("hidden[" + std::to_string(i) + "]", std::to_string(c.hidden[i]), "use a size > 0");
  }
  if (!(c.actor_lr > 0) || !std::isfinite(c.actor_lr)) {
    fail("actor_lr", numberText(c.actor_lr), "use a finite value > 0 (" + source + " 1e-3)");
  }
  if (!(c.critic_lr > 0) || !std::isfinite(c.critic_lr)) {
    fail("critic_lr", numberText(c.critic_lr), "use a finite value > 0 (" + source + " 1e-3)");
  }
  if (!(c.gamma >= 0 && c.gamma <= 1))
    fail("gamma", numberText(c.gamma), "use a value in [0, 1] (" + source + " 0.99)");
  if (!(c.tau > 0 && c.tau <= 1)) fail("tau", numberText(c.tau), "use a value in (0, 1] (" + source + " 0.005)");
  if (c.batch_size < 1) {
    fail("batch_size", std::to_string(c.batch_size), "use a value >= 1 (" + source + " " + batch_size + ")");
  }
}

// The thread count of the critic ensemble (and the actor's split): 1 .. kMaxSlots; `advice`
// is appended to the allowed range ("" for none).
template <class Fail>
void checkOffPolicyThreads(int threads, const Fail& fail, const std::string& advice) {
  constexpr int kMax = rl::TwinCriticT<float>::kMaxSlots;
  if (threads < 1 || threads > kMax)
    fail("threads", std::to_string(threads), "use 1 to " + std::to_string(kMax) + advice);
}

// The start of an agent's checkpoint: magic (version 1), scalar size, dimensions, hidden sizes.
template <class S>
void writeAgentHeader(std::ostream& os, const char* magic, int obs_dim, int act_dim, const std::vector<int>& hidden) {
  util::io::writeHeader(os, magic, 1);
  util::io::writePod<uint32_t>(os, sizeof(S));
  util::io::writePod<int32_t>(os, obs_dim);
  util::io::writePod<int32_t>(os, act_dim);
  util::io::writeVector(os, hidden);
}

// Reads and checks writeAgentHeader's fields; `who` names the agent in errors ("Sac") and
// `hidden_field` the configuration field the hidden sizes must match ("SacConfig.hidden").
template <class S>
void readAgentHeader(std::istream& is, const char* magic, const std::string& who, int obs_dim, int act_dim,
                     const std::vector<int>& hidden, const char* hidden_field) {
  util::io::readHeader(is, magic, 1, who);
  util::io::readExpect<uint32_t>(is, sizeof(S), who + ": scalar size in bytes");
  util::io::readExpect<int32_t>(is, obs_dim, who + ": obs_dim");
  util::io::readExpect<int32_t>(is, act_dim, who + ": act_dim");
  const auto stored = util::io::readVector<int>(is, 64, who + ": hidden sizes");
  if (stored != hidden) throw std::runtime_error(who + ": checkpoint hidden sizes differ from " + hidden_field);
}

}  // namespace cemsac::detail
