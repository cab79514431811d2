// One environment slot: a task over the shared const model with its own mjData, episode
// bookkeeping and reset-noise stream. (EnvPool holds several over one model; the trainer's view
// of a whole environment, all slots together, is cemsac_ros's algo::Env.)
//
// step() follows the benchmark exactly: data.ctrl = action (raw, MuJoCo clamps a copy for
// ctrllimited actuators), mj_step frame_skip times, then (computed contact mode only)
// mj_rnePostConstraint, then the task reads reward and observation from the data as it stands.
// A simulation that MuJoCo flags as diverging (bad qpos/qvel/qacc/ctrl; MuJoCo then resets the
// data itself) ends the episode as truncated with a reason, never silently.
//
// No heap allocation happens in step(); all buffers are sized at construction.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mujoco_env_server/task.hpp"

namespace cemsac::env {

struct EnvOptions {
  ContactForces contact_forces = ContactForces::kBenchmark;
};

// Why an episode ended.
enum class EpisodeEnd {
  kNone,        // still running
  kTerminated,  // the task's health check failed (do not bootstrap)
  kTimeLimit,   // max_episode_steps reached (truncated; bootstrap)
  kDiverged,    // MuJoCo reported a bad state (truncated; see EnvSlot::endReason())
};
// "running", "terminated", "time_limit", "diverged".
const char* toString(EpisodeEnd end);

struct StepResult {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  int episode_step = 0;  // 1-based index of the step just taken
  EpisodeEnd end = EpisodeEnd::kNone;
};

// The complete physical state of a slot: setting it back reproduces the next step bit for bit.
// Besides qpos/qvel it holds the constraint solver's warm start (which changes the solver's
// result in the last bits) and the position the forward reward measures from (derived from
// the previous step's last substep, not recomputable from qpos/qvel).
struct PhysicsState {
  double time = 0.0;
  std::vector<double> qpos, qvel, act, qacc_warmstart;
  double tracked_position = 0.0;
};

class EnvSlot {
 public:
  // slot_seed: the seed of this slot's reset-noise stream (derive it with deriveSeed()).
  EnvSlot(LoadedTask task, EnvOptions options, uint64_t slot_seed);
  EnvSlot(EnvSlot&&) noexcept;
  EnvSlot& operator=(EnvSlot&&) noexcept;
  EnvSlot(const EnvSlot&) = delete;
  EnvSlot& operator=(const EnvSlot&) = delete;
  ~EnvSlot();

  // --- sizes and bounds (from the model; never hard-coded)
  const TaskSpec& spec() const { return task_.task->spec(); }
  const Task& task() const { return *task_.task; }
  int observationDim() const { return task_.task->observationDim(); }
  int actionDim() const { return model_->nu; }
  int nq() const { return model_->nq; }
  int nv() const { return model_->nv; }
  int infoDim() const { return static_cast<int>(task_.task->infoKeys().size()); }
  double dt() const { return model_->opt.timestep * spec().frame_skip; }
  // The action box: actuator ctrlrange (or +-inf for an actuator without ctrl limits).
  const std::vector<double>& actionLow() const { return action_low_; }
  const std::vector<double>& actionHigh() const { return action_high_; }
  const EnvOptions& options() const { return options_; }

  // --- episodes
  // Restarts the reset-noise stream from an explicit seed: the same seed gives the same
  // sequence of initial states, whichever slot it is used on.
  void reseed(uint64_t seed);
  // Starts the next episode: mj_resetData, qpos0 + noise, zero + noise, mj_forward.
  void reset(double* observation);
  // Why a step would be refused right now ("" when a step is allowed).
  std::string checkCanStep() const;
  // Why an action would be refused ("" when it is acceptable): wrong size, NaN/inf, or a
  // magnitude MuJoCo treats as bad (> 1e10).
  std::string checkAction(const double* action, size_t size) const;
  // One env step. Preconditions (debug-asserted): checkCanStep() and checkAction() are "".
  // Writes observationDim() values to observation and infoDim() values to info (if not null).
  StepResult step(const double* action, double* observation, double* info = nullptr);

  bool running() const { return end_ == EpisodeEnd::kNone && started_; }
  EpisodeEnd episodeEnd() const { return end_; }
  // "terminated", "time_limit", or "diverged: <what MuJoCo reported>"; "" while running.
  const std::string& endReason() const { return end_reason_; }
  int episodeStep() const { return episode_step_; }
  double episodeReturn() const { return episode_return_; }
  // 0-based index of the current (or last) episode of this slot.
  uint64_t episodeIndex() const { return episodes_started_ == 0 ? 0 : episodes_started_ - 1; }

  // --- state
  PhysicsState getState() const;
  // Restores a state from getState() exactly (sizes must match; throws std::invalid_argument).
  void setState(const PhysicsState& state, double* observation);
  // Gym's set_state: qpos and qvel only, then mj_forward. Episode counters are kept; an ended
  // or never-started episode becomes steppable. Sizes and finiteness are checked by the caller.
  // Not the whole state: the warm start stays the slot's own and the forward-reward reference
  // is recomputed, so the next step equals the original one exactly only without active
  // constraints (the contract of ~get_state/~set_state, cemsac_msgs/srv/GetState.srv).
  void setQposQvel(const double* qpos, const double* qvel, double* observation);
  void observe(double* observation) const { task_.task->observe(model_, data_.get(), observation); }

  const mjModel* model() const { return model_; }
  const mjData* data() const { return data_.get(); }

 private:
  void startEpisode();

  LoadedTask task_;
  const mjModel* model_;
  DataPtr data_;
  EnvOptions options_;
  std::vector<double> action_low_, action_high_;

  uint64_t stream_seed_;
  uint64_t resets_in_stream_ = 0;
  uint64_t episodes_started_ = 0;
  bool started_ = false;
  int episode_step_ = 0;
  double episode_return_ = 0.0;
  double tracked_position_ = 0.0;
  EpisodeEnd end_ = EpisodeEnd::kNone;
  std::string end_reason_;
};

}  // namespace cemsac::env
