// The gradient updates of the SAC-based trainers (SAC and CEM-SAC), one schedule for both: after
// each stored env step of a training episode, no update before learning_starts transitions are
// stored, then updates_per_step updates, or updates_per_step_late once late_trigger has fired
// (buffer_fraction: the buffer holds late_trigger_value of its capacity; counted_steps: the run
// has counted late_trigger_value steps; budget_fraction: at a generation start, the run had
// counted late_trigger_value x budget steps; never). Each update samples a minibatch of
// batch_size with the sample stream and runs one Sac::update with the update stream.
//
// budget_fraction is decided where the published code decides it, at the top of a generation
// (esrl_trainer_v3.py: `if env_step >= 0.1 * max_step`), so the trainer reports each generation
// start (atGenerationStart). Nothing is stored: the counted steps only grow, a resumed run starts
// at a generation start, and the decision there is the one the uninterrupted run made.
#pragma once

#include <cstdint>

#include <cemsac/rl/batch.hpp>
#include <cemsac/rl/replay_buffer.hpp>
#include <cemsac/rl/sac.hpp>
#include <cemsac_common/rng.hpp>

#include "cemsac/algo/config.hpp"
#include "cemsac/algo/trainer.hpp"

namespace cemsac::algo {

class SacUpdater {
 public:
  // config must outlive the updater (the trainer's own copy); the minibatch is sized here once.
  SacUpdater(const TrainerConfig& config, int obs_dim, int act_dim);

  // A generation (SAC: an evaluation period) starts with counted_steps counted.
  void atGenerationStart(int64_t counted_steps);
  // Updates per env step right now (the paper's 2 -> 3, the code's 1 -> 2), learning_starts aside.
  int updatesPerStep(int64_t counted_steps, const rl::ReplayBuffer& replay) const;
  // The updates due after one stored env step: 0 before learning_starts stored transitions.
  int updatesDue(int64_t counted_steps, const rl::ReplayBuffer& replay) const;
  // Runs updatesDue() updates of sac; returns how many. last gets the last update's statistics;
  // their time is added to seconds.
  int afterStep(rl::Sac& sac, const rl::ReplayBuffer& replay, int64_t counted_steps, Rng& sample_rng, Rng& update_rng,
                UpdateStats& last, double& seconds);

 private:
  const TrainerConfig& config_;
  rl::Batch batch_;
  bool late_since_generation_start_ = false;  // budget_fraction: fired at the last generation start
};

}  // namespace cemsac::algo
