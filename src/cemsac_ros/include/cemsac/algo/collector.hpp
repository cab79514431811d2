// The collector: episodes through an Env, one at a time on slot 0 or a population concurrently
// over the env's slots, with the interaction-step accounting, recovery from a vanished env and
// one episode event per finished episode (Tianshou's collector, as the trainers' other half).
//
// Accounting: every episode is counted (towards the budget) and stored (in the replay buffer)
// or not, as the caller's Options say; evaluation episodes are neither. An episode that the env
// interrupts (the env server died) is repeated from its start once the env is back: its partial
// transitions are removed from the buffer and its steps are not counted; what the after-step hook
// did during it (gradient updates) is kept, it cannot be undone. A step that diverged
// (StepOutcome::diverged()) is counted but its transition is not stored; it is counted as dropped.
//
// State: the collector owns none of what it advances. The counters, the three random streams and
// the time accounting are one EpisodeState, which the trainer owns (it is in its checkpoint) and
// the collector advances through a reference; the replay buffer is the trainer's too. So a
// trainer's checkpoint covers the collector and a resumed trainer continues the same streams.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/algo/events.hpp"
#include "cemsac/env/env.hpp"
#include "cemsac/rl/replay_buffer.hpp"

namespace cemsac::algo {

// What running episodes advances. One struct, shared by reference between the trainer (which
// owns it and checkpoints it) and its collector: no pointer per field, no dependence on the
// order in which the trainer declares its members.
struct EpisodeState {
  // The named streams of the run's root seed that episodes draw from.
  explicit EpisodeState(int64_t seed)
      : reset_rng(Rng::stream(seed, "env_reset")),
        eval_rng(Rng::stream(seed, "evaluation")),
        noise_rng(Rng::stream(seed, "exploration")) {}

  Rng reset_rng;                    // reset seeds of counted or stored episodes
  Rng eval_rng;                     // reset seeds of the other (evaluation) episodes
  Rng noise_rng;                    // the seed of each episode's exploration-noise stream
  int64_t total_steps = 0;          // counted interaction steps (the budget's)
  int64_t uncounted_steps = 0;      // uncounted warm-up and evaluation steps
  int64_t episodes = 0;             // episodes run, all kinds
  int64_t dropped_transitions = 0;  // diverged steps of stored episodes, not stored
  TimeBreakdown timing;             // env and policy time (and the trainer's update time)
};

class Collector {
 public:
  // A policy acting in slot `slot`: obs -> action, exploration noise from rng (its own stream per
  // episode).
  using PolicyFn = std::function<void(int slot, const double* obs, double* action, Rng& rng)>;
  // Called after each env step of a one-at-a-time episode (after the transition is stored and
  // counted).
  using StepHook = std::function<void()>;

  struct Options {
    const char* kind = "train";  // the episode event's kind
    bool count = true;           // steps count towards the budget
    bool store = true;           // transitions go into the replay buffer
    StepHook after_step;         // e.g. SAC updates; needs store (the buffer grows as it runs)
  };
  struct Result {
    double ret = 0;
    int length = 0;
    bool terminated = false, truncated = false;
    std::string reason;
    int dropped = 0;  // transitions not stored (diverged)
  };

  // env_timeout: seconds to wait for a vanished env before the run fails (TrainerError).
  // state: what the episodes advance, owned by the caller, which outlives the collector.
  Collector(Env& env, double env_timeout, EpisodeState& state);

  // nullptr: nothing is stored (CEM); else the buffer stored episodes go into.
  void setReplay(rl::ReplayBuffer* replay) { replay_ = replay; }
  void setObserver(TrainerObserver* observer) { observer_ = observer; }
  void setStopFlag(const std::atomic<bool>* flag) { stop_ = flag; }

  // One episode on slot 0, repeated from its start if the env vanishes.
  Result runEpisode(const PolicyFn& policy, const Options& options);
  // policies.size() episodes (one per policy), run concurrently over the env's slots in groups
  // of num_slots; each episode gets its reset seed and noise stream in index order, so the
  // result equals running them one by one. Transitions are stored per episode in index order.
  // No after_step hook (nothing may learn while a population is being evaluated).
  std::vector<Result> runEpisodes(const std::vector<PolicyFn>& policies, const Options& options);

  // Throws Interrupted when the stop flag is set.
  void checkStop() const;

 private:
  Result runEpisodeOnce(const PolicyFn& policy, const Options& options, uint64_t reset_seed, uint64_t noise_seed);
  // runEpisodeOnce, repeated from the episode's start (its partial steps and transitions
  // forgotten) each time the env vanishes, once it is back; then accounted and emitted.
  Result runEpisodeRetrying(const PolicyFn& policy, const Options& options, uint64_t reset_seed, uint64_t noise_seed);
  void runGroup(const std::vector<PolicyFn>& policies, size_t first, size_t count, const Options& options,
                const std::vector<uint64_t>& reset_seeds, const std::vector<uint64_t>& noise_seeds,
                std::vector<Result>& results);
  void waitForEnv(const EnvUnavailable& e);
  uint64_t drawResetSeed(const Options& o);
  void emitEpisode(int slot, const Result& r, const char* kind);

  Env& env_;
  const EnvSpec spec_;
  const double env_timeout_;
  EpisodeState& s_;
  rl::ReplayBuffer* replay_ = nullptr;
  TrainerObserver* observer_ = nullptr;
  const std::atomic<bool>* stop_ = nullptr;
};

}  // namespace cemsac::algo
