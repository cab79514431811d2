// A minibatch of transitions, row-major (one transition per row), as the updates consume it.
//
// terminated and truncated are 0/1 values kept apart: the SAC and TD3 targets mask the
// bootstrap by `terminated` only; a time-limit truncation is bootstrapped through.
// BatchView is the non-owning form the updates take (any scalar, so that gradient checks run in
// double); BatchT owns storage sized once (ReplayBuffer::sample fills it without allocating).
// Both give Eigen views of their rows (util/eigen_maps.hpp): obsRows().row(k) is transition k's
// observation, rewards()(k) its reward, without a copy.
#pragma once

#include <cstdint>
#include <vector>

#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::rl {

template <class S>
struct BatchView {
  int size = 0;  // rows
  int obs_dim = 0;
  int act_dim = 0;
  const S* obs = nullptr;         // size x obs_dim
  const S* act = nullptr;         // size x act_dim, env units (inside the action box)
  const S* reward = nullptr;      // size
  const S* next_obs = nullptr;    // size x obs_dim
  const S* terminated = nullptr;  // size, 1 = true termination (no bootstrap)
  const S* truncated = nullptr;   // size, 1 = time-limit cut (bootstrapped; informative only)

  // Eigen views of the `size` rows (terminations(), truncations(): the 0/1 flags).
  util::maps::ConstRows<S> obsRows() const { return util::maps::rows(obs, size, obs_dim, obs_dim); }
  util::maps::ConstRows<S> actRows() const { return util::maps::rows(act, size, act_dim, act_dim); }
  util::maps::ConstRows<S> nextObsRows() const { return util::maps::rows(next_obs, size, obs_dim, obs_dim); }
  util::maps::ConstVec<S> rewards() const { return util::maps::vec(reward, size); }
  util::maps::ConstVec<S> terminations() const { return util::maps::vec(terminated, size); }
  util::maps::ConstVec<S> truncations() const { return util::maps::vec(truncated, size); }
};

template <class S>
struct BatchT {
  BatchT() = default;
  BatchT(int capacity, int obs_dim, int act_dim)
      : capacity(capacity),
        obs_dim(obs_dim),
        act_dim(act_dim),
        obs(static_cast<size_t>(capacity) * obs_dim),
        act(static_cast<size_t>(capacity) * act_dim),
        reward(capacity),
        next_obs(static_cast<size_t>(capacity) * obs_dim),
        terminated(capacity),
        truncated(capacity),
        index(capacity) {}

  int capacity = 0;
  int size = 0;
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<S> obs, act, reward, next_obs, terminated, truncated;
  std::vector<int64_t> index;  // the replay-buffer slot of each row (set by ReplayBuffer::sample)

  // Eigen views of the first `rows` rows of the storage (rows <= capacity), for filling it.
  util::maps::Rows<S> obsRows(int rows) { return util::maps::rows(obs.data(), rows, obs_dim, obs_dim); }
  util::maps::Rows<S> actRows(int rows) { return util::maps::rows(act.data(), rows, act_dim, act_dim); }
  util::maps::Rows<S> nextObsRows(int rows) { return util::maps::rows(next_obs.data(), rows, obs_dim, obs_dim); }

  BatchView<S> view() const {
    BatchView<S> v;
    v.size = size;
    v.obs_dim = obs_dim;
    v.act_dim = act_dim;
    v.obs = obs.data();
    v.act = act.data();
    v.reward = reward.data();
    v.next_obs = next_obs.data();
    v.terminated = terminated.data();
    v.truncated = truncated.data();
    return v;
  }
};

using Batch = BatchT<float>;

}  // namespace cemsac::rl
