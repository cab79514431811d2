#include "cemsac/env/mujoco_env.hpp"

#include <algorithm>
#include <stdexcept>

namespace cemsac::algo {

MujocoEnv::MujocoEnv(const std::string& env_id, int num_slots, env::ContactForces contact_forces, int threads) {
  const env::LoadedTask task = env::loadTask(env_id);
  pool_ = std::make_unique<env::EnvPool>(task, num_slots, env::EnvOptions{contact_forces}, 0, threads);
  // every slot runs the same task on the same model: slot 0 speaks for all; a task file names
  // its own id (EnvSpec's fields in their order: id, sizes, box, limit, dt, slots, contacts)
  const env::EnvSlot& e = pool_->slot(0);
  spec_ = {e.spec().id,   e.observationDim(), e.actionDim(),
           e.actionLow(), e.actionHigh(),     e.spec().max_episode_steps,
           e.dt(),        num_slots,          env::toString(contact_forces)};
}

void MujocoEnv::reset(int slot, uint64_t seed, double* obs) {
  env::EnvSlot& e = pool_->slot(slot);
  e.reseed(seed);
  e.reset(obs);
}

StepOutcome MujocoEnv::step(int slot, const double* action, double* obs) {
  env::EnvSlot& e = pool_->slot(slot);
  std::string why = e.checkCanStep();
  if (why.empty()) why = e.checkAction(action, spec_.act_dim);
  if (!why.empty()) throw std::runtime_error("MujocoEnv slot " + std::to_string(slot) + ": " + why);
  const env::StepResult r = e.step(action, obs);
  StepOutcome out;
  out.reward = r.reward;
  out.terminated = r.terminated;
  out.truncated = r.truncated;
  if (r.end == env::EpisodeEnd::kDiverged) out.message = e.endReason();
  return out;
}

void MujocoEnv::stepBatch(const double* actions, const std::vector<uint8_t>& active, double* obs,
                          std::vector<StepOutcome>& out) {
  const int n = spec_.num_slots;
  const std::string why = pool_->checkBatch(actions, static_cast<size_t>(n) * spec_.act_dim, active.data());
  if (!why.empty()) throw std::runtime_error("MujocoEnv batch: " + why);
  pool_->stepBatch(actions, batch_, active.data());
  out.resize(n);
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    std::copy_n(&batch_.observations[static_cast<size_t>(i) * spec_.obs_dim], spec_.obs_dim,
                obs + static_cast<size_t>(i) * spec_.obs_dim);
    out[i].reward = batch_.rewards[i];
    out[i].terminated = batch_.terminated[i];
    out[i].truncated = batch_.truncated[i];
    out[i].message = pool_->slot(i).episodeEnd() == env::EpisodeEnd::kDiverged ? pool_->slot(i).endReason() : "";
  }
}

}  // namespace cemsac::algo
