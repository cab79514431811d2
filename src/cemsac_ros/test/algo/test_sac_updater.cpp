// SacUpdater, the one update schedule of SAC and CEM-SAC: nothing before learning_starts stored
// transitions, updates_per_step before the late trigger and updates_per_step_late after it, for
// each trigger; the updates it makes are the ones a hand-written loop over the same streams makes.
#include <gtest/gtest.h>

#include <vector>

#include "cemsac/algo/sac_updater.hpp"

using namespace cemsac;
using namespace cemsac::algo;

namespace {

constexpr int kObs = 3, kAct = 2;

TrainerConfig schedule(LateTrigger trigger, double value) {
  TrainerConfig c = TrainerConfig::defaults("cem_sac", "paper");
  c.hidden = {8};
  c.batch_size = 4;
  c.learning_starts = 10;
  c.replay_capacity = 100;
  c.updates_per_step = 2;
  c.updates_per_step_late = 3;
  c.late_trigger = trigger;
  c.late_trigger_value = value;
  return c;
}

void fill(rl::ReplayBuffer& replay, int n) {
  for (int i = 0; i < n; ++i) {
    const double o[kObs] = {0.1 * i, -0.2, 0.3}, a[kAct] = {0.5, -0.5}, o2[kObs] = {0.1 * i + 0.1, -0.2, 0.25};
    replay.add(o, a, 0.01 * i, o2, i % 7 == 0, false);
  }
}

std::unique_ptr<rl::Sac> makeSac(const TrainerConfig& c) {
  Rng init(11);
  return std::make_unique<rl::Sac>(kObs, rl::ActionBox{{-1, -1}, {1, 1}}, c.sacConfig(), init);
}

}  // namespace

TEST(SacUpdater, BufferFractionSwitchesAtItsShareOfTheCapacity) {
  const TrainerConfig c = schedule(LateTrigger::kBufferFraction, 0.1);
  SacUpdater u(c, kObs, kAct);
  rl::ReplayBuffer replay(kObs, kAct, c.replayConfig());
  fill(replay, 9);
  EXPECT_EQ(u.updatesPerStep(0, replay), 2);
  EXPECT_EQ(u.updatesDue(0, replay), 0) << "9 stored < learning_starts 10";
  fill(replay, 1);  // 10 of 100: the trigger and learning_starts at once
  EXPECT_EQ(u.updatesPerStep(0, replay), 3);
  EXPECT_EQ(u.updatesDue(0, replay), 3);
  // counted steps play no part in this trigger
  EXPECT_EQ(u.updatesPerStep(1000000, replay), 3);
}

TEST(SacUpdater, CountedStepsSwitchAtTheirValueWhateverTheBuffer) {
  const TrainerConfig c = schedule(LateTrigger::kCountedSteps, 500);
  SacUpdater u(c, kObs, kAct);
  rl::ReplayBuffer replay(kObs, kAct, c.replayConfig());
  fill(replay, 60);
  EXPECT_EQ(u.updatesDue(499, replay), 2);
  EXPECT_EQ(u.updatesDue(500, replay), 3);
}

TEST(SacUpdater, NeverKeepsTheEarlyRate) {
  const TrainerConfig c = schedule(LateTrigger::kNever, 0);
  SacUpdater u(c, kObs, kAct);
  rl::ReplayBuffer replay(kObs, kAct, c.replayConfig());
  fill(replay, 100);
  EXPECT_EQ(u.updatesDue(1000000, replay), 2);
}

TEST(SacUpdater, UpdatesAreThoseOfTheSameLoopByHand) {
  const TrainerConfig c = schedule(LateTrigger::kNever, 0);
  rl::ReplayBuffer replay(kObs, kAct, c.replayConfig());
  fill(replay, 20);
  auto sac = makeSac(c), by_hand = makeSac(c);
  SacUpdater u(c, kObs, kAct);
  Rng sample(1), update(2), sample2(1), update2(2);
  UpdateStats last;
  double seconds = 0;
  EXPECT_EQ(u.afterStep(*sac, replay, 0, sample, update, last, seconds), 2);
  rl::Batch batch(4, kObs, kAct);
  rl::SacUpdateStats s;
  for (int k = 0; k < 2; ++k) {
    replay.sample(sample2, 4, batch);
    s = by_hand->update(batch.view(), update2);
  }
  EXPECT_EQ(last.critic_loss, s.critic_loss);
  EXPECT_EQ(last.actor_loss, s.actor_loss);
  const std::vector<float> a(sac->actorParameters(), sac->actorParameters() + sac->actorParamCount());
  const std::vector<float> b(by_hand->actorParameters(), by_hand->actorParameters() + by_hand->actorParamCount());
  EXPECT_EQ(a, b);
  EXPECT_EQ(sample.nextU64(), sample2.nextU64()) << "the same number of minibatch draws";
  EXPECT_GT(seconds, 0.0);
}

TEST(SacUpdater, NothingMovesBeforeLearningStarts) {
  const TrainerConfig c = schedule(LateTrigger::kNever, 0);
  rl::ReplayBuffer replay(kObs, kAct, c.replayConfig());
  fill(replay, 9);
  auto sac = makeSac(c);
  const std::vector<float> before(sac->actorParameters(), sac->actorParameters() + sac->actorParamCount());
  SacUpdater u(c, kObs, kAct);
  Rng sample(1), update(2), untouched(1);
  UpdateStats last;
  double seconds = 0;
  EXPECT_EQ(u.afterStep(*sac, replay, 0, sample, update, last, seconds), 0);
  const std::vector<float> after(sac->actorParameters(), sac->actorParameters() + sac->actorParamCount());
  EXPECT_EQ(before, after);
  EXPECT_EQ(sample.nextU64(), untouched.nextU64()) << "no minibatch was drawn";
}
