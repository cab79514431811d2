// rostest of the env server node: the services, the topics, the batch step, and every kind of
// bad input answered with success=false, the status code of its kind and a message while the
// node keeps serving. Servers (see env_server.test): /env (Hopper-v3, 1 slot), /envb (Hopper-v3,
// 4 slots), /envp (InvertedPendulum-v2), /envn (Hopper-v3, 2 slots, for never-reset slots).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <vector>

#include <cemsac_msgs/EnvState.h>
#include <cemsac_msgs/EpisodeSummary.h>
#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/GetState.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/SetState.h>
#include <cemsac_msgs/Step.h>
#include <cemsac_msgs/StepBatch.h>

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
using StepRes = cemsac_msgs::Step::Response;
using BatchRes = cemsac_msgs::StepBatch::Response;
// status codes as numbers, so that a failure prints them readably (uint8_t prints as a char)
int code(uint8_t status) { return status; }

template <class S>
S call(const std::string& name, S srv) {
  ros::NodeHandle nh;
  EXPECT_TRUE(ros::service::waitForService(name, ros::Duration(20))) << name;
  EXPECT_TRUE(ros::service::call(name, srv)) << name << ": the call itself must not fail";
  return srv;
}

cemsac_msgs::Reset reset(const std::string& server, int index, int64_t seed) {
  cemsac_msgs::Reset r;
  r.request.env_index = index;
  r.request.seed = seed;
  return call(server + "/reset", r);
}

cemsac_msgs::Step step(const std::string& server, int index, const std::vector<double>& action) {
  cemsac_msgs::Step s;
  s.request.env_index = index;
  s.request.action = action;
  return call(server + "/step", s);
}

// The node must still serve normally after a rejected request.
void expectStillServing(const std::string& server) {
  const auto r = reset(server, 0, 1);
  ASSERT_TRUE(r.response.success) << r.response.message;
  const auto s = step(server, 0, {0.0, 0.0, 0.0});
  EXPECT_TRUE(s.response.success) << s.response.message;
  EXPECT_EQ(code(s.response.status), StepRes::OK) << s.response.message;
}

}  // namespace

TEST(EnvServer, StepBeforeAnyResetIsRejected) {
  // declared first, so it runs first: slot 3 of /envb has never been reset yet
  cemsac_msgs::Step s;
  s.request.env_index = 3;
  s.request.action = {0, 0, 0};
  s = call("/envb/step", s);
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::NEVER_RESET) << s.response.message;
  EXPECT_NE(s.response.message.find("never reset"), std::string::npos) << s.response.message;
}

TEST(EnvServer, NeverResetSlotsAreRefusedWithTheirOwnCode) {
  // /envn is used by this test only: its slot 1 is never reset
  ASSERT_TRUE(reset("/envn", 0, 4).response.success);
  auto s = step("/envn", 1, {0, 0, 0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::NEVER_RESET) << s.response.message;
  cemsac_msgs::StepBatch b;
  b.request.actions.assign(6, 0.0);
  b = call("/envn/step_batch", b);
  EXPECT_FALSE(b.response.success);
  EXPECT_EQ(code(b.response.status), BatchRes::NEVER_RESET) << b.response.message;
  EXPECT_NE(b.response.message.find("env slot 1"), std::string::npos) << b.response.message;
  // the control: the same batch without the never-reset slot steps
  b.request.active = {1, 0};
  b = call("/envn/step_batch", b);
  EXPECT_TRUE(b.response.success) << b.response.message;
  EXPECT_EQ(code(b.response.status), BatchRes::OK) << b.response.message;
  EXPECT_EQ(b.response.diverged, std::vector<uint8_t>({0, 0}));
  s = step("/envn", 0, {0, 0, 0});
  EXPECT_EQ(code(s.response.status), StepRes::OK) << s.response.message;
  EXPECT_EQ(s.response.episode_step, 2u);
}

TEST(EnvServer, SpecMatchesHopper) {
  cemsac_msgs::GetSpec g = call("/env/get_spec", cemsac_msgs::GetSpec());
  EXPECT_EQ(g.response.env_id, "Hopper-v3");
  EXPECT_EQ(g.response.observation_dim, 11u);
  EXPECT_EQ(g.response.action_dim, 3u);
  EXPECT_EQ(g.response.action_low, std::vector<double>(3, -1.0));
  EXPECT_EQ(g.response.action_high, std::vector<double>(3, 1.0));
  EXPECT_EQ(g.response.max_episode_steps, 1000u);
  EXPECT_DOUBLE_EQ(g.response.dt, 0.008);
  EXPECT_EQ(g.response.num_envs, 1u);
  EXPECT_EQ(g.response.nq, 6u);
  EXPECT_EQ(g.response.nv, 6u);
  EXPECT_EQ(g.response.contact_forces, "benchmark");
  g = call("/envb/get_spec", cemsac_msgs::GetSpec());
  EXPECT_EQ(g.response.num_envs, 4u);
}

TEST(EnvServer, ResetAndStepWithInfo) {
  const auto r = reset("/env", 0, 3);
  ASSERT_TRUE(r.response.success);
  ASSERT_EQ(r.response.observation.size(), 11u);
  const auto s = step("/env", 0, {0.1, -0.2, 0.3});
  ASSERT_TRUE(s.response.success) << s.response.message;
  EXPECT_EQ(code(s.response.status), StepRes::OK);
  EXPECT_EQ(s.response.message, "");
  EXPECT_EQ(s.response.observation.size(), 11u);
  EXPECT_EQ(s.response.episode_step, 1u);
  const auto& keys = s.response.info_keys;
  ASSERT_EQ(keys.size(), s.response.info_values.size());
  double sum = 0;
  for (size_t i = 0; i < keys.size(); ++i)
    if (keys[i].rfind("reward_", 0) == 0) sum += s.response.info_values[i];
  EXPECT_NEAR(sum, s.response.reward, 1e-12);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "x_position"), keys.end());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "x_velocity"), keys.end());
}

TEST(EnvServer, SeededResetsRepeatAndNegativeSeedContinues) {
  const auto a = reset("/env", 0, 42), b = reset("/env", 0, 42);
  EXPECT_EQ(a.response.observation, b.response.observation);
  const auto c = reset("/env", 0, -1);
  EXPECT_NE(c.response.observation, b.response.observation);
  // the same seed on another server's slot gives the same start
  const auto d = reset("/envb", 2, 42);
  EXPECT_EQ(d.response.observation, a.response.observation);
}

TEST(EnvServer, BadActionsAreRejectedAndTheNodeKeepsServing) {
  ASSERT_TRUE(reset("/env", 0, 1).response.success);
  auto s = step("/env", 0, {0.1, 0.2});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::BAD_REQUEST) << s.response.message;
  EXPECT_NE(s.response.message.find("2 values but Hopper-v3 takes 3"), std::string::npos) << s.response.message;
  s = step("/env", 0, {0.1, kNaN, 0.0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::BAD_REQUEST) << s.response.message;
  EXPECT_NE(s.response.message.find("NaN"), std::string::npos) << s.response.message;
  s = step("/env", 0, {std::numeric_limits<double>::infinity(), 0.0, 0.0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::BAD_REQUEST) << s.response.message;
  EXPECT_NE(s.response.message.find("infinite"), std::string::npos) << s.response.message;
  // a huge action is named in a short form, not in 300 digits
  s = step("/env", 0, {0.0, 1e300, 0.0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::BAD_REQUEST) << s.response.message;
  EXPECT_NE(s.response.message.find("action[1] = 1e+300 is beyond"), std::string::npos) << s.response.message;
  EXPECT_LT(s.response.message.size(), 120u) << s.response.message;
  // a rejected step leaves the episode where it was
  s = step("/env", 0, {0.0, 0.0, 0.0});
  EXPECT_TRUE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::OK) << s.response.message;
  EXPECT_EQ(s.response.episode_step, 1u);
  expectStillServing("/env");
}

TEST(EnvServer, UnknownIndexIsRejectedEverywhere) {
  for (int index : {-1, 1, 7}) {
    EXPECT_FALSE(reset("/env", index, 0).response.success);
    const auto s = step("/env", index, {0, 0, 0});
    EXPECT_FALSE(s.response.success);
    EXPECT_EQ(code(s.response.status), StepRes::BAD_REQUEST) << s.response.message;
    EXPECT_NE(s.response.message.find("valid indices are 0..0"), std::string::npos) << s.response.message;
    cemsac_msgs::GetState g;
    g.request.env_index = index;
    EXPECT_FALSE(call("/env/get_state", g).response.success);
    cemsac_msgs::SetState st;
    st.request.env_index = index;
    EXPECT_FALSE(call("/env/set_state", st).response.success);
  }
  expectStillServing("/env");
}

TEST(EnvServer, StepAfterTheEpisodeEndedNeedsAReset) {
  ASSERT_TRUE(reset("/env", 0, 5).response.success);
  cemsac_msgs::Step s;
  int steps = 0;
  do {
    s = step("/env", 0, {1.0, -1.0, 1.0});
    ASSERT_TRUE(s.response.success) << s.response.message;
    ASSERT_EQ(code(s.response.status), StepRes::OK) << s.response.message;
    ++steps;
  } while (!s.response.terminated && !s.response.truncated && steps < 1000);
  ASSERT_TRUE(s.response.terminated) << "a bang-bang hopper falls";
  s = step("/env", 0, {0, 0, 0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::EPISODE_OVER) << s.response.message;
  EXPECT_NE(s.response.message.find("call reset"), std::string::npos) << s.response.message;
  expectStillServing("/env");
}

// A state MuJoCo cannot integrate (finite, but beyond its limits: see test_env_slot's
// DivergingSimulationEndsTheEpisodeAsTruncatedWithAReason) set into a slot of `server`.
void setDivergingState(const std::string& server, int slot) {
  cemsac_msgs::GetState g;
  g.request.env_index = slot;
  g = call(server + "/get_state", g);
  ASSERT_TRUE(g.response.success) << g.response.message;
  cemsac_msgs::SetState st;
  st.request.env_index = slot;
  st.request.qpos = g.response.qpos;
  st.request.qvel.assign(g.response.qvel.size(), 0.0);
  st.request.qvel[2] = 1e11;
  st = call(server + "/set_state", st);
  ASSERT_TRUE(st.response.success) << st.response.message;
}

TEST(EnvServer, ADivergedStepIsAnsweredWithItsCodeAndEndsTheEpisode) {
  ASSERT_TRUE(reset("/env", 0, 6).response.success);
  setDivergingState("/env", 0);
  auto s = step("/env", 0, {0, 0, 0});
  EXPECT_TRUE(s.response.success) << s.response.message;
  EXPECT_EQ(code(s.response.status), StepRes::DIVERGED) << s.response.message;
  EXPECT_TRUE(s.response.truncated);
  EXPECT_FALSE(s.response.terminated);
  EXPECT_EQ(s.response.message.rfind("diverged: ", 0), 0u) << s.response.message;
  s = step("/env", 0, {0, 0, 0});
  EXPECT_FALSE(s.response.success);
  EXPECT_EQ(code(s.response.status), StepRes::EPISODE_OVER) << s.response.message;
  expectStillServing("/env");
}

TEST(EnvServer, ADivergedSlotOfABatchIsFlaggedAndTheOthersAreNot) {
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(reset("/envb", i, 20 + i).response.success);
  setDivergingState("/envb", 1);
  cemsac_msgs::StepBatch b;
  b.request.actions.assign(12, 0.0);
  b = call("/envb/step_batch", b);
  EXPECT_TRUE(b.response.success) << b.response.message;
  EXPECT_EQ(code(b.response.status), BatchRes::DIVERGED) << b.response.message;
  EXPECT_EQ(b.response.diverged, std::vector<uint8_t>({0, 1, 0, 0}));
  EXPECT_EQ(b.response.truncated, std::vector<uint8_t>({0, 1, 0, 0}));
  // slot 1's episode is over: a batch that includes it is refused, one without it is not
  b = call("/envb/step_batch", b);
  EXPECT_FALSE(b.response.success);
  EXPECT_EQ(code(b.response.status), BatchRes::EPISODE_OVER) << b.response.message;
  EXPECT_NE(b.response.message.find("env slot 1"), std::string::npos) << b.response.message;
  b.request.active = {1, 0, 1, 1};
  b = call("/envb/step_batch", b);
  EXPECT_TRUE(b.response.success) << b.response.message;
  EXPECT_EQ(code(b.response.status), BatchRes::OK) << b.response.message;
  EXPECT_EQ(b.response.diverged, std::vector<uint8_t>({0, 0, 0, 0}));
}

TEST(EnvServer, GetAndSetStateRoundTrip) {
  ASSERT_TRUE(reset("/env", 0, 9).response.success);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(step("/env", 0, {0.2, 0.1, -0.1}).response.success);
  cemsac_msgs::GetState g;
  g.request.env_index = 0;
  g = call("/env/get_state", g);
  ASSERT_TRUE(g.response.success);
  ASSERT_EQ(g.response.qpos.size(), 6u);
  ASSERT_EQ(g.response.qvel.size(), 6u);
  EXPECT_NEAR(g.response.time, 5 * 0.008, 1e-12);
  const auto next = step("/env", 0, {0.3, 0.3, 0.3});
  ASSERT_TRUE(next.response.success);

  cemsac_msgs::SetState st;
  st.request.env_index = 0;
  st.request.qpos = g.response.qpos;
  st.request.qvel = g.response.qvel;
  st = call("/env/set_state", st);
  ASSERT_TRUE(st.response.success) << st.response.message;
  ASSERT_EQ(st.response.observation.size(), 11u);
  EXPECT_EQ(st.response.observation[0], g.response.qpos[1]);
  const auto again = step("/env", 0, {0.3, 0.3, 0.3});
  ASSERT_TRUE(again.response.success);
  // Hopper has contacts: qpos/qvel alone leave the solver's warm start behind, and GetState.srv
  // promises the next step to 1e-11 relative to max(1, |value|)
  for (size_t i = 0; i < 11; ++i) {
    const double v = next.response.observation[i];
    EXPECT_NEAR(again.response.observation[i], v, 1e-11 * std::max(1.0, std::abs(v))) << i;
  }
  EXPECT_NEAR(again.response.reward, next.response.reward, 1e-11 * std::max(1.0, std::abs(next.response.reward)));

  // wrong sizes and non-finite values are refused, and the slot is unchanged
  st.request.qpos.pop_back();
  st = call("/env/set_state", st);
  EXPECT_FALSE(st.response.success);
  EXPECT_NE(st.response.message.find("nq=6"), std::string::npos) << st.response.message;
  st.request.qpos = g.response.qpos;
  st.request.qvel[2] = kNaN;
  st = call("/env/set_state", st);
  EXPECT_FALSE(st.response.success);
  EXPECT_NE(st.response.message.find("qvel[2] is NaN"), std::string::npos) << st.response.message;
  expectStillServing("/env");
}

TEST(EnvServer, StateRoundTripWithoutContactsIsExactThroughTheServices) {
  // InvertedPendulum-v2 has no contacts (and random episodes end before the cart reaches the
  // rail's ends): GetState.srv promises the next step bit for bit, and float64 travels unrounded
  ASSERT_TRUE(reset("/envp", 0, 3).response.success);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(step("/envp", 0, {0.4}).response.success);
  cemsac_msgs::GetState g;
  g.request.env_index = 0;
  g = call("/envp/get_state", g);
  ASSERT_TRUE(g.response.success) << g.response.message;
  const auto next = step("/envp", 0, {-0.7});
  ASSERT_TRUE(next.response.success) << next.response.message;
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(step("/envp", 0, {0.9}).response.success);  // move on
  // the control: from where it moved on to, the same action gives another step
  const auto elsewhere = step("/envp", 0, {-0.7});
  ASSERT_TRUE(elsewhere.response.success);
  EXPECT_NE(elsewhere.response.observation, next.response.observation);

  cemsac_msgs::SetState st;
  st.request.env_index = 0;
  st.request.qpos = g.response.qpos;
  st.request.qvel = g.response.qvel;
  st = call("/envp/set_state", st);
  ASSERT_TRUE(st.response.success) << st.response.message;
  const auto again = step("/envp", 0, {-0.7});
  ASSERT_TRUE(again.response.success) << again.response.message;
  ASSERT_EQ(again.response.observation.size(), next.response.observation.size());
  for (size_t i = 0; i < next.response.observation.size(); ++i) {
    EXPECT_EQ(again.response.observation[i], next.response.observation[i]) << i;
  }
  EXPECT_EQ(again.response.reward, next.response.reward);
}

namespace {
struct Recorder {
  std::mutex mu;
  std::vector<cemsac_msgs::EnvState> states;
  std::vector<cemsac_msgs::EpisodeSummary> episodes;
  void onState(const cemsac_msgs::EnvState::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    states.push_back(*m);
  }
  void onEpisode(const cemsac_msgs::EpisodeSummary::ConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    episodes.push_back(*m);
  }
};

template <class Pred>
bool waitFor(Pred pred, double seconds = 10) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    if (pred()) return true;
    ros::WallDuration(0.01).sleep();
  }
  return pred();
}
}  // namespace

TEST(EnvServer, StateAndEpisodeTopics) {
  ros::NodeHandle nh;
  Recorder rec;
  ros::Subscriber s1 = nh.subscribe("/env/state", 2000, &Recorder::onState, &rec);
  ros::Subscriber s2 = nh.subscribe("/env/episode", 100, &Recorder::onEpisode, &rec);
  ASSERT_TRUE(waitFor([&] { return s1.getNumPublishers() > 0 && s2.getNumPublishers() > 0; }));
  ros::WallDuration(0.3).sleep();  // the server side of the connection settles too

  ASSERT_TRUE(reset("/env", 0, 11).response.success);
  std::vector<cemsac_msgs::Step> steps;
  double total = 0;
  do {
    steps.push_back(step("/env", 0, {1.0, -1.0, 1.0}));
    ASSERT_TRUE(steps.back().response.success);
    total += steps.back().response.reward;
  } while (!steps.back().response.terminated && !steps.back().response.truncated);

  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> l(rec.mu);
    return rec.states.size() >= steps.size() && !rec.episodes.empty();
  }));
  std::lock_guard<std::mutex> l(rec.mu);
  ASSERT_EQ(rec.states.size(), steps.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    const auto& m = rec.states[i];
    EXPECT_EQ(m.env_index, 0u);
    EXPECT_EQ(m.episode_step, i + 1);
    EXPECT_EQ(m.observation, steps[i].response.observation);
    EXPECT_EQ(m.action, std::vector<double>({1.0, -1.0, 1.0}));
    EXPECT_EQ(m.reward, steps[i].response.reward);
    EXPECT_EQ(m.terminated, steps[i].response.terminated);
  }
  ASSERT_EQ(rec.episodes.size(), 1u);
  const auto& e = rec.episodes[0];
  EXPECT_EQ(e.length, steps.size());
  EXPECT_NEAR(e.return_, total, 1e-9);
  EXPECT_TRUE(e.terminated);
  EXPECT_FALSE(e.truncated);
  EXPECT_EQ(e.reason, "terminated");
  EXPECT_EQ(e.episode, rec.states.back().episode);
}

TEST(EnvServer, BatchStepMatchesSingleSlotsAndPublishesEverySlot) {
  ros::NodeHandle nh;
  Recorder rec;
  ros::Subscriber sub = nh.subscribe("/envb/state", 2000, &Recorder::onState, &rec);
  ASSERT_TRUE(waitFor([&] { return sub.getNumPublishers() > 0; }));
  ros::WallDuration(0.3).sleep();

  for (int i = 0; i < 4; ++i) ASSERT_TRUE(reset("/envb", i, 100 + i).response.success);
  ASSERT_TRUE(reset("/env", 0, 102).response.success);  // the same start as /envb slot 2
  cemsac_msgs::StepBatch b;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) b.request.actions.push_back(0.1 * (i + 1) * (j % 2 ? -1 : 1));
  b = call("/envb/step_batch", b);
  ASSERT_TRUE(b.response.success) << b.response.message;
  EXPECT_EQ(code(b.response.status), BatchRes::OK) << b.response.message;
  EXPECT_EQ(b.response.diverged, std::vector<uint8_t>(4, 0));
  ASSERT_EQ(b.response.observations.size(), 4u * 11u);
  ASSERT_EQ(b.response.rewards.size(), 4u);
  ASSERT_EQ(b.response.terminated.size(), 4u);
  ASSERT_EQ(b.response.truncated.size(), 4u);
  const auto single = step("/env", 0, {b.request.actions.begin() + 6, b.request.actions.begin() + 9});
  ASSERT_TRUE(single.response.success);
  for (int k = 0; k < 11; ++k) EXPECT_EQ(b.response.observations[2 * 11 + k], single.response.observation[k]) << k;
  EXPECT_EQ(b.response.rewards[2], single.response.reward);

  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> l(rec.mu);
    return rec.states.size() >= 4;
  }));
  {
    std::lock_guard<std::mutex> l(rec.mu);
    std::vector<bool> seen(4, false);
    for (const auto& m : rec.states) seen.at(m.env_index) = true;
    EXPECT_EQ(seen, std::vector<bool>(4, true));
  }

  // the active mask steps only the chosen slots
  cemsac_msgs::StepBatch masked;
  masked.request.actions.assign(12, 0.0);
  masked.request.active = {1, 0, 1, 0};
  masked = call("/envb/step_batch", masked);
  ASSERT_TRUE(masked.response.success) << masked.response.message;
  EXPECT_EQ(masked.response.episode_steps, std::vector<uint32_t>({2, 0, 2, 0}));
}

TEST(EnvServer, BadBatchesAreRejectedWholeAndNothingMoves) {
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(reset("/envb", i, 7).response.success);
  cemsac_msgs::StepBatch b;
  b.request.actions.assign(11, 0.0);
  b = call("/envb/step_batch", b);
  EXPECT_FALSE(b.response.success);
  EXPECT_EQ(code(b.response.status), BatchRes::BAD_REQUEST) << b.response.message;
  EXPECT_NE(b.response.message.find("4 x 3 = 12"), std::string::npos) << b.response.message;
  b.request.actions.assign(12, 0.0);
  b.request.actions[10] = kNaN;
  b = call("/envb/step_batch", b);
  EXPECT_FALSE(b.response.success);
  EXPECT_EQ(code(b.response.status), BatchRes::BAD_REQUEST) << b.response.message;
  EXPECT_NE(b.response.message.find("env slot 3"), std::string::npos) << b.response.message;
  b.request.actions[10] = 0.0;
  b.request.active = {1, 1};
  b = call("/envb/step_batch", b);
  EXPECT_FALSE(b.response.success);
  EXPECT_EQ(code(b.response.status), BatchRes::BAD_REQUEST) << b.response.message;
  EXPECT_NE(b.response.message.find("one flag per slot"), std::string::npos) << b.response.message;
  // nothing was stepped: each slot's next step is its first
  for (int i = 0; i < 4; ++i) {
    const auto s = step("/envb", i, {0, 0, 0});
    ASSERT_TRUE(s.response.success) << s.response.message;
    EXPECT_EQ(s.response.episode_step, 1u) << "slot " << i;
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_env_server_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  ros::shutdown();
  return rc;
}
