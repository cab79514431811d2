// Replay buffer: a preallocated float32 ring of transitions (s, a, r, s', terminated, truncated),
// uniform sampling with replacement from an explicit RNG, checkpointable.
//
// Storage is structure-of-arrays, allocated once at construction. The arrays are allocated
// uninitialised, so the operating system commits memory page by page as the ring fills: a
// 1e6-transition Humanoid buffer reserves 3.1 GB of address space but uses only what is stored.
// They are 2 MiB aligned and advised as transparent huge pages (MADV_HUGEPAGE, where the kernel
// allows it), because sampling reads rows at random over gigabytes and 4 KiB pages would cost
// a TLB miss per row.
// Bytes per transition = 4 (2 obs_dim + act_dim + 1) + 2 (two flag bytes):
//   Hopper (11, 3) 106 B, Walker2d/HalfCheetah (17, 6) 166 B, Ant (111, 8) 926 B,
//   Humanoid/HumanoidStandup (376, 17) 3082 B; times 1e6 for the default capacity.
// s' is stored apart from s (not recovered from the next slot) because the trainer interleaves
// transitions of several env slots, and because an episode's last s' is not the next s.
//
// Observations arrive as double (env units) and are stored as float32; actions in env units.
// terminated and truncated are kept apart (only terminated stops the bootstrap).
#pragma once

#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <string>

#include <cemsac_common/rng.hpp>

#include "cemsac/rl/batch.hpp"

namespace cemsac::rl {

struct ReplayConfig {
  int64_t capacity = 1000000;  // transitions (paper Table II: 1e6), >= 1
  // Throws std::invalid_argument naming the field, the value and the allowed range.
  void validate() const;
};

class ReplayBuffer {
 public:
  ReplayBuffer(int obs_dim, int act_dim, const ReplayConfig& config = ReplayConfig());

  static size_t bytesPerTransition(int obs_dim, int act_dim) {
    return 4 * (2 * static_cast<size_t>(obs_dim) + act_dim + 1) + 2;
  }

  int obsDim() const { return obs_dim_; }
  int actDim() const { return act_dim_; }
  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }
  // The slot the next add() writes (the oldest transition once the ring is full).
  int64_t position() const { return pos_; }
  // Transitions added since construction or clear(), less those rewound: transition number g
  // (0-based) sits in slot g % capacity() while added() - g <= capacity(). The replay log
  // (replay_log.hpp) persists the transitions by this number.
  int64_t added() const { return added_; }
  // The largest added() since construction or clear(). Above added() after a rewind: the slots
  // of transitions added() .. highWater() - 1 still hold the forgotten transitions until they
  // are overwritten (and may be sampled meanwhile), so the replay log persists them too.
  int64_t highWater() const { return high_water_; }

  // obs, next_obs: obsDim() doubles; act: actDim() doubles. Overwrites the oldest when full.
  void add(const double* obs, const double* act, double reward, const double* next_obs, bool terminated,
           bool truncated);
  void clear();
  // Forgets the transitions added since the buffer had this size and position (an episode the
  // env interrupted). Slots that had been overwritten since keep the newer data until the ring
  // comes round again. Fewer than capacity() transitions may have been added since (an episode
  // is far shorter than the ring). Throws std::invalid_argument for a state the buffer was
  // never in.
  void rewind(int64_t size, int64_t position);

  // batch_size transitions drawn uniformly with replacement: index k = rng.uniformInt(size()),
  // k = 0 .. batch_size-1 in order (one draw each), recorded in out.index. out must have
  // capacity >= batch_size and matching dimensions; out.size is set. No allocation. Rows are
  // copied with software prefetch a few rows ahead (random rows miss every cache level).
  // Throws std::logic_error when empty, std::invalid_argument on a mismatched batch.
  void sample(Rng& rng, int batch_size, Batch& out) const;

  // Read access to stored slot i (0 <= i < size()).
  const float* obs(int64_t i) const { return obs_.get() + i * obs_dim_; }
  const float* act(int64_t i) const { return act_.get() + i * act_dim_; }
  const float* nextObs(int64_t i) const { return next_obs_.get() + i * obs_dim_; }
  float reward(int64_t i) const { return reward_[i]; }
  bool terminated(int64_t i) const { return terminated_[i] != 0; }
  bool truncated(int64_t i) const { return truncated_[i] != 0; }

  // Slot storage for the replay log, which reads and writes the arrays by slot ranges:
  // row i of obs/next_obs holds obsDim() floats, of act actDim(), of reward/flags one each.
  float* obsData() { return obs_.get(); }
  float* actData() { return act_.get(); }
  float* rewardData() { return reward_.get(); }
  float* nextObsData() { return next_obs_.get(); }
  uint8_t* terminatedData() { return terminated_.get(); }
  uint8_t* truncatedData() { return truncated_.get(); }
  const float* obsData() const { return obs_.get(); }
  const float* actData() const { return act_.get(); }
  const float* rewardData() const { return reward_.get(); }
  const float* nextObsData() const { return next_obs_.get(); }
  const uint8_t* terminatedData() const { return terminated_.get(); }
  const uint8_t* truncatedData() const { return truncated_.get(); }
  // Sets the counters after the replay log wrote the slots: size = min(added, capacity),
  // position = added % capacity, highWater() = high_water (>= added).
  void restoreCounters(int64_t added, int64_t high_water);

  // Stream checkpoint of the dimensions, capacity, size, position and the stored slots.
  // load() requires the same dimensions and capacity (std::runtime_error otherwise).
  void save(std::ostream& os) const;
  void load(std::istream& is);
  // Moves the stream past a buffer that save() wrote, reading only its counters and array
  // lengths (which must agree with its size): loading a policy needs no replay data, and a
  // Humanoid buffer is gigabytes. std::runtime_error on a stream that is not one.
  static void skip(std::istream& is);
  // File checkpoint, written atomically (path.tmp, fsync, rename).
  void saveFile(const std::string& path) const;
  void loadFile(const std::string& path);

 private:
  int obs_dim_, act_dim_;
  int64_t capacity_;
  int64_t size_ = 0, pos_ = 0, added_ = 0, high_water_ = 0;
  struct FreeDeleter {
    void operator()(void* p) const;
  };
  template <class T>
  using Array = std::unique_ptr<T[], FreeDeleter>;
  template <class T>
  static Array<T> allocate(size_t count);
  Array<float> obs_, act_, next_obs_, reward_;
  Array<uint8_t> terminated_, truncated_;
};

}  // namespace cemsac::rl
