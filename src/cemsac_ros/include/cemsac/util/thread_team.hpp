// A fork-join team of a fixed number of threads, for splitting one gradient update.
//
// run(f) calls f(slot) for slot = 0 .. size()-1, slot 0 on the calling thread and the others on
// workers started at construction, and returns when all have finished. Nothing is allocated per
// run (the callable is passed by pointer), so updates stay allocation-free.
//
// Waiting: between the phases of one update the gaps are microseconds, so a worker spins
// briefly (about 50 us) for the next run before it blocks on a condition variable; a team that
// is not used therefore sleeps and never competes with the simulator or with other processes.
// OpenBLAS must be pinned to one thread while a team runs (see util/blas.hpp): two pools
// spinning against each other cost a factor of three on a 2-core machine.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace cemsac::util {

class ThreadTeam {
 public:
  // threads >= 1 (throws std::invalid_argument otherwise); threads - 1 workers are started.
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return size_; }

  // f(int slot) must not throw (an exception in a worker terminates the process). Calls from
  // several threads at once are not allowed.
  template <class F>
  void run(F& f) {
    if (size_ == 1) {
      f(0);
      return;
    }
    runRaw([](void* ctx, int slot) { (*static_cast<F*>(ctx))(slot); }, &f);
  }

  // The contiguous share [begin, end) of n items that slot `slot` of `slots` handles.
  static void share(int64_t n, int slot, int slots, int64_t* begin, int64_t* end) {
    *begin = n * slot / slots;
    *end = n * (slot + 1) / slots;
  }

 private:
  using Fn = void (*)(void*, int);
  void runRaw(Fn fn, void* ctx);
  void workerLoop(int slot);

  int size_;
  std::vector<std::thread> workers_;
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  std::atomic<uint64_t> epoch_{0};
  std::atomic<int> pending_{0};
  std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace cemsac::util
