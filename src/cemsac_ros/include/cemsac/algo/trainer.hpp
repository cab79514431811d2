// The resumable trainers: CEM-SAC (Algorithm 4) and the baselines SAC, CEM and CEM-TD3, each a
// step() that does one bounded unit of work (one generation; for SAC, the training steps up to
// the next evaluation point) and returns typed statistics.
//
// Common machinery lives in this base class: the env, the named random streams derived from
// the run's seed, the interaction-step accounting, episodes (one at a time or a population
// concurrently over the env's slots), evaluation of a policy, recovery from a vanished env,
// events for an observer (the ROS node publishes and records them), and checkpoints.
//
// Accounting: every episode is counted (towards the budget) and stored (in the replay buffer)
// or not, as each algorithm's spec says; evaluation episodes (the learning curve) are neither.
// An episode that the env interrupts (the env server died) is repeated from its start once the
// env is back: its partial transitions are removed from the buffer and its steps are not
// counted; gradient updates already made during it are kept (they cannot be undone).
// A step that diverged (StepOutcome::diverged(): the env reset itself mid-step) is counted but
// its transition is dropped, not stored, and counted in droppedTransitions().
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <istream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <cemsac/es/sep_cem.hpp>
#include <cemsac_common/rng.hpp>

#include "cemsac/algo/config.hpp"
#include "cemsac/env/env.hpp"
#include "cemsac/rl/replay_buffer.hpp"
#include "cemsac/rl/replay_log.hpp"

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

// What one step() did.
struct StepStats {
  int64_t generation = 0;           // generations completed after this step
  int64_t total_steps = 0;          // counted interaction steps so far
  int64_t steps = 0;                // counted steps in this step()
  int64_t uncounted_steps = 0;      // warm-up (if uncounted) and evaluation steps in this step()
  int64_t updates = 0;              // gradient updates in this step()
  int64_t episodes = 0;             // episodes run in this step() (all kinds)
  int64_t dropped_transitions = 0;  // diverged steps of stored episodes not stored, in this step()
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
// step() was interrupted through the stop flag; the partial unit of work is abandoned (resume
// from the last checkpoint repeats it).
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --- the trainer -------------------------------------------------------------------------------

class Trainer {
 public:
  virtual ~Trainer();

  // One bounded unit of work. Precondition: !done().
  virtual StepStats step() = 0;
  // The budget (or max_generations) is used up.
  bool done() const;

  const TrainerConfig& config() const { return config_; }
  Env& env() { return env_; }
  int64_t totalSteps() const { return total_steps_; }
  // Interaction steps that do not count towards the budget (uncounted warm-up, evaluation).
  int64_t uncountedSteps() const { return uncounted_steps_; }
  int64_t generation() const { return generation_; }
  int64_t updates() const { return updates_; }
  // Transitions of stored episodes that were not stored because the step diverged (run total).
  int64_t droppedTransitions() const { return dropped_transitions_; }
  double bestFitness() const { return best_fitness_; }
  double wallTime() const;
  const std::vector<CurvePoint>& curve() const { return curve_; }
  const rl::ReplayBuffer* replay() const { return replay_.get(); }
  const TimeBreakdown& timing() const { return timing_; }

  void setObserver(TrainerObserver* observer) { observer_ = observer; }
  // Checked at episode boundaries; when set, step() throws Interrupted.
  void setStopFlag(const std::atomic<bool>* flag) { stop_ = flag; }

  // Checkpoint: a header (algo, task, sizes, configuration), counters, random streams, the
  // algorithm's state and (config.checkpoint_replay) the replay buffer. load() refuses a
  // checkpoint of another algorithm, task or configuration (budget, threads, env_timeout and
  // eval settings may change) with TrainerError saying which.
  // The replay buffer goes into the stream whole, unless a replay log is attached: then save()
  // first appends the transitions added since the previous save() to the log (fsync'ed before
  // it returns) and the stream records only how much of the log is valid, so a checkpoint costs
  // what changed since the last one. load() of such a checkpoint rebuilds the buffer from the
  // attached log; without one, it leaves the buffer empty (enough to replay a policy).
  void save(std::ostream& os);
  void load(std::istream& is);
  // The log the replay buffer is kept in from now on (replay_log.hpp); attach it before load()
  // when resuming. A fresh run's log starts empty (an older file at the path is overwritten).
  void attachReplayLog(std::unique_ptr<rl::ReplayLog> log);
  const rl::ReplayLogState& replayLogState() const { return log_state_; }
  // The configuration a checkpoint (as save() wrote it, at the stream's position) was made
  // with; leaves the stream where it was. Throws TrainerError on a stream that is not one.
  static TrainerConfig peekConfig(std::istream& is);

  // --- policies: a policy writes an action for an observation (rng: its action noise)
  using PolicyFn = std::function<void(int slot, const double* obs, double* action, Rng& rng)>;
  // A deterministic policy of the trained agent, holding its own copy of the parameters:
  // "mean" (the CEM mean), "elite" (the best individual of the last generation), "actor" (the
  // RL actor: SAC's, or TD3's). Throws std::invalid_argument naming the choices this algorithm has.
  virtual PolicyFn evaluationPolicy(const std::string& which) const = 0;
  // `episodes` deterministic episodes of a policy (not counted, not stored; reported as "eval"
  // episodes to the observer). Returns each episode's return and length.
  std::vector<std::pair<double, int>> evaluatePolicy(const PolicyFn& policy, int episodes);

 protected:
  Trainer(const TrainerConfig& config, Env& env);

  // --- what each algorithm provides
  virtual void saveState(std::ostream& os) const = 0;
  virtual void loadState(std::istream& is) = 0;

  // Called after each env step of an episode (after the transition is stored and counted).
  using StepHook = std::function<void()>;

  struct EpisodeOptions {
    const char* kind = "train";
    bool count = true;    // steps count towards the budget
    bool store = true;    // transitions go into the replay buffer
    StepHook after_step;  // e.g. SAC updates; needs store (the buffer grows as it runs)
  };
  struct EpisodeResult {
    double ret = 0;
    int length = 0;
    bool terminated = false, truncated = false;
    std::string reason;
    int dropped = 0;  // transitions not stored (diverged)
  };

  // One episode on slot 0 with the given policy, retried from its start if the env vanishes.
  EpisodeResult runEpisode(const PolicyFn& policy, const EpisodeOptions& options);
  // policies.size() episodes (one per policy), run concurrently over the env's slots in groups
  // of num_slots; each episode gets its reset seed and noise stream in index order, so the
  // result equals running them one by one. Transitions are stored per episode in index order.
  // No after_step hook (nothing may learn while a population is being evaluated).
  std::vector<EpisodeResult> runEpisodes(const std::vector<PolicyFn>& policies, const EpisodeOptions& options);

  // eval_episodes deterministic episodes of a policy (not counted, not stored): a curve point,
  // also sent to the observer and appended to curve().
  CurvePoint evaluate(const PolicyFn& deterministic_policy,
                      double cem_std_mean = std::numeric_limits<double>::quiet_NaN());
  // eval_every: whether a learning-curve point is due at a generation end.
  bool evaluationDue() const;

  // Uniform random actions in the box.
  PolicyFn randomPolicy() const;
  // Warm-up: uniform random episodes until warmup_steps transitions are stored (first step()).
  void runWarmup();
  bool warmupPending() const { return config_.warmup_steps > 0 && !warmup_done_; }

  // The end of a CEM-based generation: the CEM mean's learning-curve point when due (acted
  // with act_with(genome), and the CEM spread), then the generation count and the statistics.
  void endCemGeneration(StepStats& stats, const es::SepCem& cem,
                        const std::function<PolicyFn(const float* genome)>& act_with);

  void reportFitness(int index, const std::string& origin, double fitness, int length);
  void progress(const std::string& phase);
  void checkStop() const;
  StepStats beginStats() const;
  void finishStats(StepStats& s, const CurvePoint* curve);

  const TrainerConfig config_;
  Env& env_;
  const EnvSpec spec_;
  TrainerObserver* observer_ = nullptr;
  const std::atomic<bool>* stop_ = nullptr;

  // named streams of the run's seed
  Rng reset_rng_;   // reset seeds of counted/stored episodes
  Rng noise_rng_;   // per-episode action-noise stream seeds
  Rng eval_rng_;    // reset seeds of evaluation episodes
  Rng sample_rng_;  // minibatch indices
  Rng update_rng_;  // noise inside the updates
  Rng cem_rng_;     // CEM sampling

  std::unique_ptr<rl::ReplayBuffer> replay_;
  std::unique_ptr<rl::ReplayLog> replay_log_;
  rl::ReplayLogState log_state_;
  int64_t total_steps_ = 0;
  int64_t uncounted_steps_ = 0;
  int64_t generation_ = 0;
  int64_t updates_ = 0;
  int64_t episodes_ = 0;
  int64_t dropped_transitions_ = 0;
  int64_t last_eval_steps_ = -1;
  bool warmup_done_ = false;
  double best_fitness_ = -std::numeric_limits<double>::infinity();
  UpdateStats last_update_;
  std::vector<CurvePoint> curve_;
  TimeBreakdown timing_;
  double wall_offset_ = 0;  // wall time of earlier sessions (resume)
  std::chrono::steady_clock::time_point wall_start_;

 private:
  EpisodeResult runEpisodeOnce(const PolicyFn& policy, const EpisodeOptions& options, uint64_t reset_seed,
                               uint64_t noise_seed);
  // runEpisodeOnce, repeated from the episode's start (its partial steps and transitions
  // forgotten) each time the env vanishes, once it is back; then accounted and emitted.
  EpisodeResult runEpisodeRetrying(const PolicyFn& policy, const EpisodeOptions& options, uint64_t reset_seed,
                                   uint64_t noise_seed);
  void runGroup(const std::vector<PolicyFn>& policies, size_t first, size_t count, const EpisodeOptions& options,
                const std::vector<uint64_t>& reset_seeds, const std::vector<uint64_t>& noise_seeds,
                std::vector<EpisodeResult>& results);
  void waitForEnv(const EnvUnavailable& e);
  uint64_t drawResetSeed(const EpisodeOptions& o);
  void emitEpisode(int slot, const EpisodeResult& r, const char* kind);
};

// Builds the trainer of config.algo over env. Throws std::invalid_argument on a bad config.
std::unique_ptr<Trainer> makeTrainer(const TrainerConfig& config, Env& env);

}  // namespace cemsac::algo
