#include "mujoco_env_server/env_pool.hpp"

#include <algorithm>
#include <stdexcept>

namespace cemsac::env {

WorkerPool::WorkerPool(int threads) {
  if (threads < 1) throw std::invalid_argument("WorkerPool needs at least 1 thread, got " + std::to_string(threads));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { workerLoop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

// Takes items until none are left; the lock is held between items, released while working.
void WorkerPool::work(std::unique_lock<std::mutex>& lock) {
  while (next_ < job_size_) {
    const int i = next_++;
    const RawJob job = job_;
    void* ctx = ctx_;
    lock.unlock();
    std::exception_ptr error;
    try {
      job(ctx, i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    if (--remaining_ == 0) done_.notify_all();
  }
}

void WorkerPool::workerLoop() {
  uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    work(lock);
  }
}

void WorkerPool::runRaw(int n, RawJob job, void* ctx) {
  if (n <= 0) return;
  if (workers_.empty() || n == 1) {
    for (int i = 0; i < n; ++i) job(ctx, i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  job_ = job;
  ctx_ = ctx;
  job_size_ = n;
  next_ = 0;
  remaining_ = n;
  error_ = nullptr;
  ++generation_;
  wake_.notify_all();
  work(lock);
  done_.wait(lock, [&] { return remaining_ == 0; });
  std::exception_ptr error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

EnvPool::EnvPool(const LoadedTask& task, int num_envs, EnvOptions options, uint64_t root_seed, int threads)
    : pool_([&] {
        if (num_envs < 1) {
          throw std::invalid_argument("num_envs must be at least 1, got " + std::to_string(num_envs));
        }
        const int hw = std::max(1u, std::thread::hardware_concurrency());
        return threads > 0 ? std::min(threads, num_envs) : std::min(num_envs, hw);
      }()) {
  slots_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) slots_.emplace_back(task, options, deriveSeed(root_seed, "env_slot", i));
}

std::string EnvPool::checkBatch(const double* actions, size_t size, const uint8_t* active, int* refused_slot) const {
  if (refused_slot) *refused_slot = -1;
  const size_t na = static_cast<size_t>(slots_.front().actionDim());
  if (size != slots_.size() * na) {
    return "actions has " + std::to_string(size) +
           " values but the batch needs num_envs x action_dim = " + std::to_string(slots_.size()) + " x " +
           std::to_string(na) + " = " + std::to_string(slots_.size() * na) + " (row-major, slot 0 first)";
  }
  for (size_t i = 0; i < slots_.size(); ++i) {
    if (active && !active[i]) continue;
    std::string why = slots_[i].checkCanStep();
    if (why.empty()) why = slots_[i].checkAction(actions + i * na, na);
    if (!why.empty()) {
      if (refused_slot) *refused_slot = static_cast<int>(i);
      return "env slot " + std::to_string(i) + ": " + why;
    }
  }
  return "";
}

void EnvPool::stepBatch(const double* actions, BatchResult& out, const uint8_t* active) {
  const int n = size();
  const int na = slots_.front().actionDim();
  const int no = slots_.front().observationDim();
  out.observations.resize(static_cast<size_t>(n) * no);
  out.rewards.resize(n);
  out.terminated.resize(n);
  out.truncated.resize(n);
  out.episode_steps.resize(n);
  pool_.run(n, [&](int i) {
    if (active && !active[i]) {
      std::fill_n(out.observations.begin() + static_cast<size_t>(i) * no, no, 0.0);
      out.rewards[i] = 0.0;
      out.terminated[i] = out.truncated[i] = 0;
      out.episode_steps[i] = 0;
      return;
    }
    const StepResult r =
        slots_[i].step(actions + static_cast<size_t>(i) * na, out.observations.data() + static_cast<size_t>(i) * no);
    out.rewards[i] = r.reward;
    out.terminated[i] = r.terminated;
    out.truncated[i] = r.truncated;
    out.episode_steps[i] = r.episode_step;
  });
}

}  // namespace cemsac::env
