// What a trainer tells the outside while it runs (the ROS node publishes and records these), the
// wall-time accounting, and the errors a run ends with. Shared by the trainer and its collector.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace cemsac::algo {

// --- events ------------------------------------------------------------------------------------

struct FitnessEvent {
  int64_t generation = 0;
  int index = 0;
  std::string origin;  // "cem", "rl", "elite"
  double fitness = 0;
  int episode_length = 0;
  int64_t total_steps = 0;
};

struct EpisodeEvent {
  int slot = 0;
  int64_t episode = 0;  // trainer-wide episode number
  double ret = 0;
  int length = 0;
  bool terminated = false, truncated = false;
  std::string reason;  // "terminated", "time_limit", "diverged: ..."
  std::string kind;    // "warmup", "cem", "rl_train", "rl_score", "eval", "train"
  int dropped = 0;     // transitions of this episode not stored (its diverged last step)
};

struct UpdateStats {
  double critic_loss = std::numeric_limits<double>::quiet_NaN();
  double actor_loss = std::numeric_limits<double>::quiet_NaN();
  double alpha = std::numeric_limits<double>::quiet_NaN();
  double entropy = std::numeric_limits<double>::quiet_NaN();
};

struct CurvePoint {
  int64_t total_steps = 0;
  int64_t generation = 0;
  double wall_time = 0;
  double return_mean = 0, return_std = 0, return_min = 0, return_max = 0;
  int num_episodes = 0;
  double best_fitness = std::numeric_limits<double>::quiet_NaN();
  double cem_std_mean = std::numeric_limits<double>::quiet_NaN();
  UpdateStats updates;
};

struct Progress {
  std::string phase;
  int64_t generation = 0;
  int64_t total_steps = 0;
  int64_t budget = 0;
  int64_t updates = 0;
};

// Receives the trainer's events as they happen (all on the trainer's thread).
class TrainerObserver {
 public:
  virtual ~TrainerObserver() = default;
  virtual void onFitness(const FitnessEvent&) {}
  virtual void onEpisode(const EpisodeEvent&) {}
  virtual void onCurve(const CurvePoint&) {}
  virtual void onProgress(const Progress&) {}
  virtual void onWarning(const std::string&) {}
};

// What one runGeneration() did.
struct GenerationStats {
  int64_t generation = 0;           // generations completed after this step
  int64_t total_steps = 0;          // counted interaction steps so far
  int64_t steps = 0;                // counted steps in this runGeneration()
  int64_t uncounted_steps = 0;      // warm-up (if uncounted) and evaluation steps in this runGeneration()
  int64_t updates = 0;              // gradient updates in this runGeneration()
  int64_t episodes = 0;             // episodes run in this runGeneration() (all kinds)
  int64_t dropped_transitions = 0;  // diverged steps of stored episodes not stored, in this runGeneration()
  double seconds = 0;
  bool evaluated = false;
  CurvePoint curve;                                                // valid when evaluated
  double best_fitness = std::numeric_limits<double>::quiet_NaN();  // of the run so far
  bool done = false;
  std::string summary;  // the one-line progress summary
};

// Where a run's wall time went (seconds, cumulative over the session).
struct TimeBreakdown {
  double env = 0;      // inside Env calls (env server compute + ROS transport, or in-process physics)
  double updates = 0;  // gradient updates, including minibatch sampling
  double policy = 0;   // acting: the actor's forward pass per env step
};

// Adds the lifetime of a scope to a counter (steady clock).
class ScopedTimer {
 public:
  explicit ScopedTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// The run cannot go on (the env did not come back, a checkpoint does not fit).
class TrainerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// runGeneration() was interrupted through the stop flag; the partial unit of work is abandoned (resume
// from the last checkpoint repeats it).
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cemsac::algo
