// The resumable trainers: CEM-SAC (Algorithm 4) and the baselines SAC, CEM and CEM-TD3, each a
// runGeneration() that runs one generation and returns its typed statistics. A generation is the
// unit between two learning-curve points: for the CEM methods one CEM generation; for SAC, which
// has none, the training steps up to the next evaluation point. generation() counts them.
//
// Common machinery lives in this base class: the env, the named random streams derived from
// the run's seed, evaluation of a policy, the learning curve, events for an observer (the ROS
// node publishes and records them), and checkpoints. Episodes, their step accounting and the
// recovery from a vanished env are the collector's (algo/collector.hpp), which the trainer owns
// and whose state it keeps. The algorithms (rl/sac.hpp, rl/td3.hpp, es/sep_cem.hpp) are the
// policies' learning side; each trainer subclass combines them in its runGeneration().
//
// Accounting (counted, stored, repeated after an env outage, dropped when diverged): see
// algo/collector.hpp.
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

#include "cemsac/algo/collector.hpp"
#include "cemsac/algo/config.hpp"
#include "cemsac/algo/events.hpp"
#include "cemsac/env/env.hpp"
#include "cemsac/rl/replay_buffer.hpp"
#include "cemsac/rl/replay_log.hpp"

namespace cemsac::algo {

// --- the trainer -------------------------------------------------------------------------------

class Trainer {
 public:
  virtual ~Trainer();

  // One generation (above), then its learning-curve point. Precondition: !done().
  virtual GenerationStats runGeneration() = 0;
  // The budget (or max_generations) is used up.
  bool done() const;

  const TrainerConfig& config() const { return config_; }
  Env& env() { return env_; }
  int64_t totalSteps() const { return collected_.total_steps; }
  // Interaction steps that do not count towards the budget (uncounted warm-up, evaluation).
  int64_t uncountedSteps() const { return collected_.uncounted_steps; }
  int64_t generation() const { return generation_; }
  int64_t updates() const { return updates_; }
  // Transitions of stored episodes that were not stored because the step diverged (run total).
  int64_t droppedTransitions() const { return collected_.dropped_transitions; }
  double bestFitness() const { return best_fitness_; }
  double wallTime() const;
  const std::vector<CurvePoint>& curve() const { return curve_; }
  const rl::ReplayBuffer* replay() const { return replay_.get(); }
  const TimeBreakdown& timing() const { return collected_.timing; }

  void setObserver(TrainerObserver* observer) {
    observer_ = observer;
    collector_.setObserver(observer);
  }
  // Checked at episode boundaries; when set, runGeneration() throws Interrupted.
  void setStopFlag(const std::atomic<bool>* flag) {
    stop_ = flag;
    collector_.setStopFlag(flag);
  }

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
  // CRC-32C of what decides the rest of the run: the counters, the RNG streams and the
  // algorithm's state (networks, optimisers, the CEM distribution). Not the wall-clock times or
  // the run's file names, which a checkpoint also holds: two runs of one seed and configuration
  // (over two transports, on two builds) agree on it after every generation when they are the
  // same run, bit for bit. The node prints it with each generation (state_crc=).
  uint32_t stateChecksum() const;
  // The log the replay buffer is kept in from now on (replay_log.hpp); attach it before load()
  // when resuming. A fresh run's log starts empty (an older file at the path is overwritten).
  void attachReplayLog(std::unique_ptr<rl::ReplayLog> log);
  const rl::ReplayLogState& replayLogState() const { return log_state_; }
  // The configuration a checkpoint (as save() wrote it, at the stream's position) was made
  // with; leaves the stream where it was. Throws TrainerError on a stream that is not one.
  static TrainerConfig peekConfig(std::istream& is);

  // --- policies: a policy writes an action for an observation (rng: its action noise)
  using PolicyFn = Collector::PolicyFn;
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

  // Episodes through the collector (algo/collector.hpp, where their accounting is described).
  using StepHook = Collector::StepHook;
  using EpisodeOptions = Collector::Options;
  using EpisodeResult = Collector::Result;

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
  // Warm-up: uniform random episodes until warmup_steps transitions are stored (first runGeneration()).
  void runWarmup();
  // The counter the trainers add their gradient-update time to (timing().updates).
  double& updateTime() { return collected_.timing.updates; }
  bool warmupPending() const { return config_.warmup_steps > 0 && !warmup_done_; }
  // Inside a generation: the budget is used up and budget_rule says to cut the generation
  // there (cut_generation); finish_generation never cuts (done() is checked between generations).
  bool budgetCutsGeneration() const;

  // The end of a CEM-based generation: the CEM mean's learning-curve point when due (acted
  // with act_with(genome), and the CEM spread), then the generation count and the statistics.
  void endCemGeneration(GenerationStats& stats, const es::SepCem& cem,
                        const std::function<PolicyFn(const float* genome)>& act_with);

  void reportFitness(int index, const std::string& origin, double fitness, int length);
  void progress(const std::string& phase);
  void checkStop() const;
  // A generation's statistics: begun at its start, finished at its end, which counts the
  // generation (curve: its learning-curve point, nullptr when none was due).
  GenerationStats beginStats() const;
  void finishGeneration(GenerationStats& s, const CurvePoint* curve);
  // The gradient updates a subclass ran, and the statistics of its last one (reported with the
  // next curve point).
  void addUpdates(int64_t n) { updates_ += n; }
  UpdateStats& lastUpdate() { return last_update_; }

  // What the subclasses read and use: the run's configuration and task, and the named streams
  // and the replay buffer that their updates draw from. Everything else a run keeps (counters,
  // the curve, the replay log, the clock, the episodes' state) is the base class's own, changed
  // only through the functions above.

  const TrainerConfig config_;
  Env& env_;
  const EnvSpec spec_;

  // named streams of the run's seed (the episodes' own are in the EpisodeState below)
  Rng sample_rng_;  // minibatch indices
  Rng update_rng_;  // noise inside the updates
  Rng cem_rng_;     // CEM sampling

  std::unique_ptr<rl::ReplayBuffer> replay_;

 private:
  void finishStats(GenerationStats& s, const CurvePoint* curve);

  TrainerObserver* observer_ = nullptr;
  const std::atomic<bool>* stop_ = nullptr;

  std::unique_ptr<rl::ReplayLog> replay_log_;
  rl::ReplayLogState log_state_;
  int64_t generation_ = 0;
  int64_t updates_ = 0;
  int64_t last_eval_steps_ = -1;
  bool warmup_done_ = false;
  double best_fitness_ = -std::numeric_limits<double>::infinity();
  UpdateStats last_update_;
  std::vector<CurvePoint> curve_;
  double wall_offset_ = 0;  // wall time of earlier sessions (resume)
  std::chrono::steady_clock::time_point wall_start_;

  // What the episodes advance (counters, the reset and noise streams, timing): the trainer's and
  // its checkpoint's; the collector advances it through a reference.
  EpisodeState collected_;
  // Runs the episodes.
  Collector collector_;
};

// Builds the trainer of config.algo over env. Throws std::invalid_argument on a bad config.
std::unique_ptr<Trainer> makeTrainer(const TrainerConfig& config, Env& env);

}  // namespace cemsac::algo
