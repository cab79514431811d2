#include "mujoco_env_server/env_slot.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace cemsac::env {
namespace {

// The warnings after which MuJoCo has reset the data (or zeroed ctrl): the step is garbage.
constexpr int kDivergenceWarnings[] = {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC, mjWARN_BADCTRL};

const char* warningName(int w) {
  switch (w) {
    case mjWARN_BADQPOS:
      return "mjWARN_BADQPOS (NaN, Inf or huge value in qpos)";
    case mjWARN_BADQVEL:
      return "mjWARN_BADQVEL (NaN, Inf or huge value in qvel)";
    case mjWARN_BADQACC:
      return "mjWARN_BADQACC (NaN, Inf or huge value in qacc)";
    case mjWARN_BADCTRL:
      return "mjWARN_BADCTRL (NaN, Inf or huge value in ctrl)";
    default:
      return "unknown MuJoCo warning";
  }
}

// MuJoCo's own threshold for a "bad" number (mjMAXVAL in engine_macro.h).
constexpr double kMujocoMaxValue = 1e10;

// A number for a message, in its shortest readable form: std::to_string prints 1e300 with 300
// digits and 1e-9 as 0.000000.
std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

const char* toString(EpisodeEnd end) {
  switch (end) {
    case EpisodeEnd::kNone:
      return "running";
    case EpisodeEnd::kTerminated:
      return "terminated";
    case EpisodeEnd::kTimeLimit:
      return "time_limit";
    case EpisodeEnd::kDiverged:
      return "diverged";
  }
  return "unknown";
}

EnvSlot::EnvSlot(LoadedTask task, EnvOptions options, uint64_t slot_seed)
    : task_(std::move(task)), model_(task_.model.get()), options_(options), stream_seed_(slot_seed) {
  if (!task_.model || !task_.task) throw std::invalid_argument("EnvSlot needs a loaded task (see loadTask())");
  data_ = makeData(model_);
  action_low_.resize(model_->nu);
  action_high_.resize(model_->nu);
  for (int i = 0; i < model_->nu; ++i) {
    const bool limited = model_->actuator_ctrllimited[i];
    action_low_[i] = limited ? model_->actuator_ctrlrange[2 * i] : -std::numeric_limits<double>::infinity();
    action_high_[i] = limited ? model_->actuator_ctrlrange[2 * i + 1] : std::numeric_limits<double>::infinity();
  }
}

EnvSlot::EnvSlot(EnvSlot&&) noexcept = default;
EnvSlot& EnvSlot::operator=(EnvSlot&&) noexcept = default;
EnvSlot::~EnvSlot() = default;

void EnvSlot::reseed(uint64_t seed) {
  stream_seed_ = deriveSeed(seed, "explicit_reset_seed");
  resets_in_stream_ = 0;
}

void EnvSlot::reset(double* observation) {
  const mjModel* m = model_;
  mjData* d = data_.get();
  // each episode gets its own stream, so episode k's initial state does not depend on how many
  // numbers earlier episodes drew
  Rng rng = Rng::stream(stream_seed_, "episode", resets_in_stream_++);
  mj_resetData(m, d);
  // init_qpos = qpos0 (mj_resetData set it), init_qvel = 0
  task_.task->addResetNoise(m, rng, d->qpos, d->qvel);
  mj_forward(m, d);
  startEpisode();
  observe(observation);
}

void EnvSlot::startEpisode() {
  ++episodes_started_;
  started_ = true;
  episode_step_ = 0;
  episode_return_ = 0.0;
  end_ = EpisodeEnd::kNone;
  end_reason_.clear();
  tracked_position_ = task_.task->trackedPosition(model_, data_.get());
}

std::string EnvSlot::checkCanStep() const {
  if (!started_) return "env slot was never reset: call reset before the first step";
  if (end_ != EpisodeEnd::kNone) {
    return "the episode already ended (" + end_reason_ + ") after " + std::to_string(episode_step_) +
           " steps: call reset to start a new one";
  }
  return "";
}

std::string EnvSlot::checkAction(const double* action, size_t size) const {
  const int nu = model_->nu;
  if (size != static_cast<size_t>(nu)) {
    return "action has " + std::to_string(size) + " values but " + spec().id + " takes " + std::to_string(nu) +
           " (action_dim): send one value per actuator";
  }
  for (int i = 0; i < nu; ++i) {
    if (!std::isfinite(action[i])) {
      return "action[" + std::to_string(i) + "] is " + (std::isnan(action[i]) ? "NaN" : "infinite") +
             ": every action value must be a finite number (the box is [" + shortNumber(action_low_[i]) + ", " +
             shortNumber(action_high_[i]) + "])";
    }
    if (std::abs(action[i]) > kMujocoMaxValue) {
      return "action[" + std::to_string(i) + "] = " + shortNumber(action[i]) +
             " is beyond MuJoCo's limit of 1e10 for control values; keep actions inside the box";
    }
  }
  return "";
}

StepResult EnvSlot::step(const double* action, double* observation, double* info) {
  assert(checkCanStep().empty());
  assert(checkAction(action, model_->nu).empty());
  const mjModel* m = model_;
  mjData* d = data_.get();

  const double x_before = tracked_position_;
  for (int i = 0; i < m->nu; ++i) d->ctrl[i] = action[i];
  for (int w : kDivergenceWarnings) d->warning[w].number = 0;

  int bad_warning = -1, bad_substep = 0;
  for (int k = 0; k < spec().frame_skip && bad_warning < 0; ++k) {
    mj_step(m, d);
    for (int w : kDivergenceWarnings) {
      if (d->warning[w].number > 0) {
        bad_warning = w;
        bad_substep = k + 1;
        break;
      }
    }
  }
  if (options_.contact_forces == ContactForces::kComputed) mj_rnePostConstraint(m, d);

  StepResult result;
  result.episode_step = ++episode_step_;
  double scratch_info[16];
  double* info_out = info ? info : scratch_info;
  assert(info || infoDim() <= 16);

  if (bad_warning < 0) {
    const RewardAndTermination outcome = task_.task->evaluate(m, d, x_before, action, info_out);
    observe(observation);
    result.reward = outcome.reward;
    result.terminated = outcome.terminated;
    bool finite = std::isfinite(outcome.reward);
    for (int i = 0; i < observationDim() && finite; ++i) finite = std::isfinite(observation[i]);
    if (!finite) {
      // a non-finite result that MuJoCo did not flag (for example a huge velocity that
      // overflowed in a reward term): treat it like a divergence
      result.reward = 0.0;
      result.terminated = false;
      end_ = EpisodeEnd::kDiverged;
      end_reason_ = "diverged: non-finite reward or observation at step " + std::to_string(episode_step_);
    }
  } else {
    // MuJoCo has already reset the data to qpos0: the transition is meaningless, so it earns
    // nothing and ends the episode as truncated
    for (int i = 0; i < infoDim(); ++i) info_out[i] = 0.0;
    observe(observation);
    end_ = EpisodeEnd::kDiverged;
    end_reason_ = std::string("diverged: ") + warningName(bad_warning) + " at substep " + std::to_string(bad_substep) +
                  " of step " + std::to_string(episode_step_) + "; MuJoCo reset the state";
  }

  if (end_ == EpisodeEnd::kDiverged) {
    result.truncated = true;
  } else if (result.terminated) {
    end_ = EpisodeEnd::kTerminated;
    end_reason_ = "terminated";
  } else if (episode_step_ >= spec().max_episode_steps) {
    // a time-limit cut is a truncation: the learner must bootstrap through it
    result.truncated = true;
    end_ = EpisodeEnd::kTimeLimit;
    end_reason_ = "time_limit";
  }
  result.end = end_;
  episode_return_ += result.reward;
  tracked_position_ = task_.task->trackedPosition(m, d);
  return result;
}

PhysicsState EnvSlot::getState() const {
  const mjModel* m = model_;
  const mjData* d = data_.get();
  PhysicsState s;
  s.time = d->time;
  s.qpos.assign(d->qpos, d->qpos + m->nq);
  s.qvel.assign(d->qvel, d->qvel + m->nv);
  s.act.assign(d->act, d->act + m->na);
  s.qacc_warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
  s.tracked_position = tracked_position_;
  return s;
}

void EnvSlot::setState(const PhysicsState& s, double* observation) {
  const mjModel* m = model_;
  mjData* d = data_.get();
  if (static_cast<int>(s.qpos.size()) != m->nq || static_cast<int>(s.qvel.size()) != m->nv ||
      static_cast<int>(s.act.size()) != m->na || static_cast<int>(s.qacc_warmstart.size()) != m->nv) {
    throw std::invalid_argument("state sizes (qpos " + std::to_string(s.qpos.size()) + ", qvel " +
                                std::to_string(s.qvel.size()) + ") do not match " + spec().id + " (nq " +
                                std::to_string(m->nq) + ", nv " + std::to_string(m->nv) + ")");
  }
  d->time = s.time;
  mju_copy(d->qpos, s.qpos.data(), m->nq);
  mju_copy(d->qvel, s.qvel.data(), m->nv);
  if (m->na) mju_copy(d->act, s.act.data(), m->na);
  // mj_forward recomputes derived quantities for the observation, but it also writes state:
  // it normalises free-joint quaternions in qpos (normalising twice is not a no-op in the last
  // bit) and overwrites the warm start with its own qacc. Put both back afterwards, so that the
  // next mj_step starts exactly where the saved one would have.
  mj_forward(m, d);
  mju_copy(d->qpos, s.qpos.data(), m->nq);
  mju_copy(d->qacc_warmstart, s.qacc_warmstart.data(), m->nv);
  if (!started_ || end_ != EpisodeEnd::kNone) startEpisode();
  tracked_position_ = s.tracked_position;
  observe(observation);
}

void EnvSlot::setQposQvel(const double* qpos, const double* qvel, double* observation) {
  const mjModel* m = model_;
  mjData* d = data_.get();
  mju_copy(d->qpos, qpos, m->nq);
  mju_copy(d->qvel, qvel, m->nv);
  mj_forward(m, d);
  if (!started_ || end_ != EpisodeEnd::kNone) startEpisode();
  tracked_position_ = task_.task->trackedPosition(m, d);
  observe(observation);
}

}  // namespace cemsac::env
