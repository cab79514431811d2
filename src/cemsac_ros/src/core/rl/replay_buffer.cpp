#include "cemsac/rl/replay_buffer.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <new>
#include <stdexcept>

#include "cemsac/util/binary_io.hpp"
#include "cemsac/util/eigen_maps.hpp"

namespace cemsac::rl {

void ReplayConfig::validate() const {
  if (capacity < 1) {
    throw std::invalid_argument("ReplayConfig.capacity = " + std::to_string(capacity) +
                                " is invalid; use a value >= 1 (paper 1000000)");
  }
}

namespace {
int64_t checkedCapacity(const ReplayConfig& c) {
  c.validate();
  return c.capacity;
}
constexpr size_t kHugePage = size_t(2) << 20;
// How many rows ahead sample() prefetches.
constexpr int kPrefetchAhead = 8;

inline void prefetchBytes(const void* p, size_t bytes) {
  const char* c = static_cast<const char*>(p);
  for (size_t o = 0; o < bytes; o += 64) __builtin_prefetch(c + o, 0, 0);
}
}  // namespace

void ReplayBuffer::FreeDeleter::operator()(void* p) const { std::free(p); }

template <class T>
ReplayBuffer::Array<T> ReplayBuffer::allocate(size_t count) {
  // 2 MiB aligned and rounded, uninitialised (pages are committed on first write), huge pages advised
  const size_t bytes = (count * sizeof(T) + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, bytes);
  if (!p) throw std::bad_alloc();
  ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure (no THP) is harmless
  return Array<T>(static_cast<T*>(p));
}

ReplayBuffer::ReplayBuffer(int obs_dim, int act_dim, const ReplayConfig& config)
    : obs_dim_(obs_dim), act_dim_(act_dim), capacity_(checkedCapacity(config)) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("ReplayBuffer: obs_dim = " + std::to_string(obs_dim) +
                                ", act_dim = " + std::to_string(act_dim) + "; both must be > 0");
  }
  obs_ = allocate<float>(static_cast<size_t>(capacity_) * obs_dim);
  next_obs_ = allocate<float>(static_cast<size_t>(capacity_) * obs_dim);
  act_ = allocate<float>(static_cast<size_t>(capacity_) * act_dim);
  reward_ = allocate<float>(capacity_);
  terminated_ = allocate<uint8_t>(capacity_);
  truncated_ = allocate<uint8_t>(capacity_);
}

void ReplayBuffer::add(const double* obs, const double* act, double reward, const double* next_obs, bool terminated,
                       bool truncated) {
  float* o = obs_.get() + pos_ * obs_dim_;
  float* o2 = next_obs_.get() + pos_ * obs_dim_;
  float* a = act_.get() + pos_ * act_dim_;
  for (int i = 0; i < obs_dim_; ++i) o[i] = static_cast<float>(obs[i]);
  for (int i = 0; i < obs_dim_; ++i) o2[i] = static_cast<float>(next_obs[i]);
  for (int j = 0; j < act_dim_; ++j) a[j] = static_cast<float>(act[j]);
  reward_[pos_] = static_cast<float>(reward);
  terminated_[pos_] = terminated ? 1 : 0;
  truncated_[pos_] = truncated ? 1 : 0;
  pos_ = pos_ + 1 == capacity_ ? 0 : pos_ + 1;
  if (size_ < capacity_) ++size_;
  ++added_;
  if (added_ > high_water_) high_water_ = added_;
}

void ReplayBuffer::clear() {
  size_ = 0;
  pos_ = 0;
  added_ = 0;
  high_water_ = 0;
}

void ReplayBuffer::restoreCounters(int64_t added, int64_t high_water) {
  if (added < 0 || high_water < added) {
    throw std::invalid_argument("ReplayBuffer::restoreCounters: added = " + std::to_string(added) +
                                ", high water = " + std::to_string(high_water) + " is not a state of a buffer");
  }
  added_ = added;
  high_water_ = high_water;
  size_ = std::min(added, capacity_);
  pos_ = added % capacity_;
}

void ReplayBuffer::sample(Rng& rng, int batch_size, Batch& out) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::sample: the buffer is empty");
  if (batch_size < 1 || batch_size > out.capacity || out.obs_dim != obs_dim_ || out.act_dim != act_dim_) {
    throw std::invalid_argument("ReplayBuffer::sample: batch of capacity " + std::to_string(out.capacity) + " (obs " +
                                std::to_string(out.obs_dim) + ", act " + std::to_string(out.act_dim) +
                                ") cannot hold " + std::to_string(batch_size) + " transitions of obs " +
                                std::to_string(obs_dim_) + ", act " + std::to_string(act_dim_));
  }
  const size_t ob = sizeof(float) * obs_dim_, ab = sizeof(float) * act_dim_;
  // all indices first (the RNG order is one draw per row, in row order), then the row copies with
  // the rows kPrefetchAhead ahead already in flight
  int64_t* idx = out.index.data();
  for (int k = 0; k < batch_size; ++k) idx[k] = static_cast<int64_t>(rng.uniformInt(static_cast<uint64_t>(size_)));
  const util::maps::ConstRows<float> obs =
      util::maps::rows(static_cast<const float*>(obs_.get()), size_, obs_dim_, obs_dim_);
  const util::maps::ConstRows<float> next_obs =
      util::maps::rows(static_cast<const float*>(next_obs_.get()), size_, obs_dim_, obs_dim_);
  const util::maps::ConstRows<float> act =
      util::maps::rows(static_cast<const float*>(act_.get()), size_, act_dim_, act_dim_);
  util::maps::Rows<float> out_obs = out.obsRows(batch_size), out_next_obs = out.nextObsRows(batch_size),
                          out_act = out.actRows(batch_size);
  for (int k = 0; k < batch_size; ++k) {
    if (k + kPrefetchAhead < batch_size) {
      const int64_t j = idx[k + kPrefetchAhead];
      prefetchBytes(obs_.get() + j * obs_dim_, ob);
      prefetchBytes(next_obs_.get() + j * obs_dim_, ob);
      prefetchBytes(act_.get() + j * act_dim_, ab);
    }
    const int64_t i = idx[k];
    out_obs.row(k) = obs.row(i);
    out_next_obs.row(k) = next_obs.row(i);
    out_act.row(k) = act.row(i);
  }
  // the per-row scalars gathered by index (Eigen's indexed views)
  const auto rows = util::maps::vec(static_cast<const int64_t*>(idx), batch_size);
  util::maps::vec(out.reward.data(), batch_size) =
      util::maps::vec(static_cast<const float*>(reward_.get()), size_)(rows);
  util::maps::vec(out.terminated.data(), batch_size) =
      (util::maps::vec(static_cast<const uint8_t*>(terminated_.get()), size_)(rows) != 0).cast<float>();
  util::maps::vec(out.truncated.data(), batch_size) =
      (util::maps::vec(static_cast<const uint8_t*>(truncated_.get()), size_)(rows) != 0).cast<float>();
  out.size = batch_size;
}

void ReplayBuffer::save(std::ostream& os) const {
  util::io::writeHeader(os, "CSREPLAY", 2);
  util::io::writePod<int32_t>(os, obs_dim_);
  util::io::writePod<int32_t>(os, act_dim_);
  util::io::writePod<int64_t>(os, capacity_);
  util::io::writePod<int64_t>(os, size_);
  util::io::writePod<int64_t>(os, pos_);
  util::io::writePod<int64_t>(os, added_);
  util::io::writePod<int64_t>(os, high_water_);
  const uint64_t n = static_cast<uint64_t>(size_);
  util::io::writeArray(os, obs_.get(), n * obs_dim_);
  util::io::writeArray(os, act_.get(), n * act_dim_);
  util::io::writeArray(os, reward_.get(), n);
  util::io::writeArray(os, next_obs_.get(), n * obs_dim_);
  util::io::writeArray(os, terminated_.get(), n);
  util::io::writeArray(os, truncated_.get(), n);
  util::io::checkStream(os, "ReplayBuffer: save");
}

void ReplayBuffer::load(std::istream& is) {
  util::io::readHeader(is, "CSREPLAY", 2, "ReplayBuffer");
  util::io::readExpect<int32_t>(is, obs_dim_, "ReplayBuffer: obs_dim");
  util::io::readExpect<int32_t>(is, act_dim_, "ReplayBuffer: act_dim");
  util::io::readExpect<int64_t>(is, capacity_, "ReplayBuffer: capacity");
  const int64_t size = util::io::readPod<int64_t>(is, "ReplayBuffer: size");
  const int64_t pos = util::io::readPod<int64_t>(is, "ReplayBuffer: position");
  const int64_t added = util::io::readPod<int64_t>(is, "ReplayBuffer: added");
  const int64_t high_water = util::io::readPod<int64_t>(is, "ReplayBuffer: high water");
  if (high_water < added || size < 0 || size > capacity_ || pos < 0 || pos >= capacity_ ||
      (size < capacity_ && pos != size) || added < size || added % capacity_ != pos) {
    throw std::runtime_error("ReplayBuffer: checkpoint has an inconsistent size " + std::to_string(size) +
                             " / position " + std::to_string(pos) + " for capacity " + std::to_string(capacity_));
  }
  const uint64_t n = static_cast<uint64_t>(size);
  // mark empty while the arrays are overwritten, so a failed load leaves a consistent (empty) buffer
  size_ = 0;
  pos_ = 0;
  added_ = 0;
  high_water_ = 0;
  util::io::readArray(is, obs_.get(), n * obs_dim_, "ReplayBuffer: observations");
  util::io::readArray(is, act_.get(), n * act_dim_, "ReplayBuffer: actions");
  util::io::readArray(is, reward_.get(), n, "ReplayBuffer: rewards");
  util::io::readArray(is, next_obs_.get(), n * obs_dim_, "ReplayBuffer: next observations");
  util::io::readArray(is, terminated_.get(), n, "ReplayBuffer: terminated flags");
  util::io::readArray(is, truncated_.get(), n, "ReplayBuffer: truncated flags");
  size_ = size;
  pos_ = pos;
  added_ = added;
  high_water_ = high_water;
}

void ReplayBuffer::skip(std::istream& is) {
  util::io::readHeader(is, "CSREPLAY", 2, "ReplayBuffer");
  const int32_t obs_dim = util::io::readPod<int32_t>(is, "ReplayBuffer: obs_dim");
  const int32_t act_dim = util::io::readPod<int32_t>(is, "ReplayBuffer: act_dim");
  util::io::readPod<int64_t>(is, "ReplayBuffer: capacity");
  const int64_t size = util::io::readPod<int64_t>(is, "ReplayBuffer: size");
  for (int i = 0; i < 3; ++i) util::io::readPod<int64_t>(is, "ReplayBuffer: counters");
  if (obs_dim <= 0 || act_dim <= 0 || size < 0) {
    throw std::runtime_error("ReplayBuffer: checkpoint has sizes obs " + std::to_string(obs_dim) + ", act " +
                             std::to_string(act_dim) + ", " + std::to_string(size) + " slots: not a buffer");
  }
  const uint64_t n = static_cast<uint64_t>(size);
  // the arrays in save()'s order: (elements per slot, bytes per element)
  const std::pair<uint64_t, uint64_t> arrays[] = {{static_cast<uint64_t>(obs_dim), sizeof(float)},
                                                  {static_cast<uint64_t>(act_dim), sizeof(float)},
                                                  {1, sizeof(float)},
                                                  {static_cast<uint64_t>(obs_dim), sizeof(float)},
                                                  {1, sizeof(uint8_t)},
                                                  {1, sizeof(uint8_t)}};
  for (const auto& [per_slot, bytes] : arrays) {
    const uint64_t count = util::io::readPod<uint64_t>(is, "ReplayBuffer: array length");
    if (count != n * per_slot) {
      throw std::runtime_error("ReplayBuffer: an array of " + std::to_string(count) + " elements in a buffer of " +
                               std::to_string(n) + " slots: the checkpoint is damaged");
    }
    is.seekg(static_cast<std::streamoff>(count * bytes), std::ios::cur);
    if (!is) throw std::runtime_error("ReplayBuffer: unexpected end of checkpoint stream");
  }
}

void ReplayBuffer::saveFile(const std::string& path) const {
  util::io::writeFileAtomic(path, [this](std::ostream& os) { save(os); });
}

void ReplayBuffer::loadFile(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::runtime_error("ReplayBuffer: cannot open " + path + " for reading");
  load(is);
}

void ReplayBuffer::rewind(int64_t size, int64_t position) {
  if (size < 0 || size > size_ || position < 0 || position >= capacity_ || (size < capacity_ && position != size)) {
    throw std::invalid_argument("ReplayBuffer::rewind to size " + std::to_string(size) + ", position " +
                                std::to_string(position) + " is not a state of this buffer (size " +
                                std::to_string(size_) + ", position " + std::to_string(pos_) + ")");
  }
  // the transitions forgotten: the ring distance back from the current position
  const int64_t forgotten = (pos_ - position + capacity_) % capacity_;
  added_ -= forgotten;
  size_ = size;
  pos_ = position;
}

}  // namespace cemsac::rl
