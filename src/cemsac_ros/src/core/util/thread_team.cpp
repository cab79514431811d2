#include "cemsac/util/thread_team.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define CEMSAC_PAUSE() _mm_pause()
#else
#define CEMSAC_PAUSE() std::this_thread::yield()
#endif

namespace cemsac::util {

namespace {
// How long a worker spins for the next run before it sleeps. Long enough to bridge the gaps
// between the phases of an update and between back-to-back updates, short enough not to steal
// a core from the simulator between environment steps.
constexpr std::chrono::microseconds kSpinWindow{50};
}  // namespace

ThreadTeam::ThreadTeam(int threads) : size_(threads) {
  if (threads < 1) {
    throw std::invalid_argument("ThreadTeam: threads = " + std::to_string(threads) + " is invalid; use 1 or more");
  }
  workers_.reserve(threads - 1);
  for (int s = 1; s < threads; ++s) workers_.emplace_back([this, s] { workerLoop(s); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  cv_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadTeam::runRaw(Fn fn, void* ctx) {
  fn_ = fn;
  ctx_ = ctx;
  pending_.store(size_ - 1, std::memory_order_relaxed);
  // publish the job; a worker that is about to sleep re-checks the epoch under the mutex
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    cv_.notify_all();
  }
  fn(ctx, 0);
  // wait for the workers: spin first (balanced phases end within microseconds of each other),
  // then yield so that a descheduled worker gets the core back
  const auto t0 = std::chrono::steady_clock::now();
  int n = 0;
  while (pending_.load(std::memory_order_acquire) != 0) {
    CEMSAC_PAUSE();
    if ((++n & 255) == 0 && std::chrono::steady_clock::now() - t0 > kSpinWindow) {
      std::this_thread::yield();
    }
  }
}

void ThreadTeam::workerLoop(int slot) {
  uint64_t seen = 0;
  for (;;) {
    // spin for a new epoch, then sleep
    const auto t0 = std::chrono::steady_clock::now();
    int n = 0;
    while (epoch_.load(std::memory_order_acquire) == seen && !stop_.load(std::memory_order_relaxed)) {
      CEMSAC_PAUSE();
      if ((++n & 255) == 0 && std::chrono::steady_clock::now() - t0 > kSpinWindow) {
        std::unique_lock<std::mutex> lock(mutex_);
        sleepers_.fetch_add(1, std::memory_order_seq_cst);
        cv_.wait(lock, [&] { return epoch_.load(std::memory_order_seq_cst) != seen || stop_.load(); });
        sleepers_.fetch_sub(1, std::memory_order_seq_cst);
        break;
      }
    }
    if (stop_.load()) return;
    seen = epoch_.load(std::memory_order_acquire);
    fn_(ctx_, slot);
    pending_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

}  // namespace cemsac::util
