// Several env slots over one shared const mjModel (one mjData each), stepped in parallel for a
// batch step, as MuJoCo's own testspeed sample does.
//
// The worker threads sleep on a condition variable between batches (no spinning: the trainer
// and OpenBLAS may want the cores). A batch is validated as a whole before any slot moves, so
// a rejected batch changes nothing.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "mujoco_env_server/env_slot.hpp"

namespace cemsac::env {

// A fixed set of threads that run an index range of work items; the caller takes part.
class WorkerPool {
 public:
  // threads: total threads including the caller (>= 1).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs fn(i) for i in [0, n), spread over the threads; returns when all are done. The first
  // exception thrown by fn is rethrown here (the other items still run). fn is called through a
  // plain function pointer, so no std::function (and no allocation) per batch.
  template <class Fn>
  void run(int n, Fn&& fn) {
    runRaw(
        n, [](void* ctx, int i) { (*static_cast<std::remove_reference_t<Fn>*>(ctx))(i); }, &fn);
  }

 private:
  using RawJob = void (*)(void*, int);
  void runRaw(int n, RawJob job, void* ctx);
  void workerLoop();
  void work(std::unique_lock<std::mutex>& lock);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  RawJob job_ = nullptr;
  void* ctx_ = nullptr;
  int job_size_ = 0;
  int next_ = 0;
  int remaining_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// The result arrays of a batch step, sized num_envs (x observation_dim for observations).
struct BatchResult {
  std::vector<double> observations;
  std::vector<double> rewards;
  std::vector<uint8_t> terminated, truncated;
  std::vector<int> episode_steps;
};

class EnvPool {
 public:
  // root_seed: slot i's reset stream is deriveSeed(root_seed, "env_slot", i).
  // threads: 0 picks min(num_envs, hardware threads).
  EnvPool(const LoadedTask& task, int num_envs, EnvOptions options, uint64_t root_seed, int threads = 0);

  int size() const { return static_cast<int>(slots_.size()); }
  EnvSlot& slot(int i) { return slots_.at(i); }
  const EnvSlot& slot(int i) const { return slots_.at(i); }
  int threads() const { return pool_.threads(); }

  // Why a batch of actions (num_envs x action_dim, row-major) would be refused; "" if none.
  // active: nullptr (every slot) or num_envs flags (inactive slots are neither checked nor
  // stepped). refused_slot (if not null) is set to the slot the answer names, -1 when it names
  // none (a wrong size, or nothing refused).
  std::string checkBatch(const double* actions, size_t size, const uint8_t* active = nullptr,
                         int* refused_slot = nullptr) const;
  // Steps every active slot once, in parallel. Precondition: checkBatch() is "". Fills `out`
  // (zeros for inactive slots; resized once, then reused without allocation).
  void stepBatch(const double* actions, BatchResult& out, const uint8_t* active = nullptr);

 private:
  std::vector<EnvSlot> slots_;
  WorkerPool pool_;
};

}  // namespace cemsac::env
