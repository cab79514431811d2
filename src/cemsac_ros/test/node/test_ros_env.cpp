// rostest of RosEnv, the trainer's client of the env server: it decides on the status code of
// ~step and ~step_batch (Step.srv), never on the message's text. A never-reset slot (a server
// that restarted mid-episode) is EnvUnavailable, so that the trainer waits and repeats the
// episode; the other refusals are errors; a diverged step is marked as diverged, one by one and
// in a batch. Server (see ros_env.test): /env, Hopper-v3 with 2 slots.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <limits>
#include <stdexcept>
#include <vector>

#include <cemsac_msgs/GetState.h>
#include <cemsac_msgs/SetState.h>

#include "ros_env.hpp"

namespace {

using cemsac::algo::EnvUnavailable;
using cemsac::algo::StepOutcome;
using cemsac::node::RosEnv;

// A state MuJoCo cannot integrate (qvel beyond its limit of 1e10) in one slot of /env.
void setDivergingState(int slot) {
  cemsac_msgs::GetState g;
  g.request.env_index = slot;
  ASSERT_TRUE(ros::service::call("/env/get_state", g));
  ASSERT_TRUE(g.response.success) << g.response.message;
  cemsac_msgs::SetState st;
  st.request.env_index = slot;
  st.request.qpos = g.response.qpos;
  st.request.qvel.assign(g.response.qvel.size(), 0.0);
  st.request.qvel[2] = 1e11;
  ASSERT_TRUE(ros::service::call("/env/set_state", st));
  ASSERT_TRUE(st.response.success) << st.response.message;
}

// Runs the episode in `slot` to its end with a bang-bang action (a Hopper falls).
void runToTheEnd(RosEnv& env, int slot) {
  const std::vector<double> a = {1.0, -1.0, 1.0};
  std::vector<double> obs(env.spec().obs_dim);
  for (int t = 0; t < 1000; ++t) {
    const StepOutcome o = env.step(slot, a.data(), obs.data());
    if (o.terminated || o.truncated) return;
  }
  FAIL() << "the episode did not end";
}

// What a call threw: nothing, EnvUnavailable (the trainer waits for the server), or another
// std::runtime_error (the trainer stops), with its text.
enum class Thrown { kNothing, kUnavailable, kError };
template <class F>
Thrown thrown(F f, std::string* what = nullptr) {
  try {
    f();
  } catch (const EnvUnavailable& e) {
    if (what) *what = e.what();
    return Thrown::kUnavailable;
  } catch (const std::runtime_error& e) {
    if (what) *what = e.what();
    return Thrown::kError;
  }
  return Thrown::kNothing;
}

class RosEnvTest : public testing::Test {
 protected:
  RosEnv env{"/env", 30.0};
  std::vector<double> obs = std::vector<double>(2 * 11), zeros = std::vector<double>(2 * 3, 0.0);
};

}  // namespace

TEST_F(RosEnvTest, ANeverResetSlotMeansTheServerRestarted) {
  // declared first: slot 1 has not been reset by anyone yet
  std::vector<StepOutcome> out;
  EXPECT_EQ(thrown([&] { env.step(1, zeros.data(), obs.data()); }), Thrown::kUnavailable);
  EXPECT_EQ(thrown([&] { env.stepBatch(zeros.data(), {1, 1}, obs.data(), out); }), Thrown::kUnavailable);
  // the control: once reset, the same step goes through
  env.reset(1, 3, obs.data());
  EXPECT_EQ(thrown([&] { env.step(1, zeros.data(), obs.data()); }), Thrown::kNothing);
}

TEST_F(RosEnvTest, AStepAfterTheEndIsAnErrorButNotAVanishedServer) {
  env.reset(0, 5, obs.data());
  runToTheEnd(env, 0);
  std::string what;
  EXPECT_EQ(thrown([&] { env.step(0, zeros.data(), obs.data()); }, &what), Thrown::kError);
  EXPECT_NE(what.find("refused"), std::string::npos) << what;
  std::vector<StepOutcome> out;
  env.reset(1, 6, obs.data());
  EXPECT_EQ(thrown([&] { env.stepBatch(zeros.data(), {1, 1}, obs.data(), out); }), Thrown::kError);
  // the control: without the ended slot the batch steps
  EXPECT_EQ(thrown([&] { env.stepBatch(zeros.data(), {0, 1}, obs.data(), out); }), Thrown::kNothing);
}

TEST_F(RosEnvTest, ABadActionIsAnErrorButNotAVanishedServer) {
  env.reset(0, 7, obs.data());
  const std::vector<double> bad = {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  std::string what;
  EXPECT_EQ(thrown([&] { env.step(0, bad.data(), obs.data()); }, &what), Thrown::kError);
  EXPECT_NE(what.find("NaN"), std::string::npos) << what;
}

TEST_F(RosEnvTest, ADivergedStepIsMarkedDiverged) {
  env.reset(0, 8, obs.data());
  StepOutcome o = env.step(0, zeros.data(), obs.data());
  EXPECT_FALSE(o.diverged()) << o.message;
  setDivergingState(0);
  o = env.step(0, zeros.data(), obs.data());
  EXPECT_TRUE(o.truncated);
  EXPECT_TRUE(o.diverged());
  EXPECT_EQ(o.message.rfind("diverged: ", 0), 0u) << o.message;
}

TEST_F(RosEnvTest, ADivergedSlotOfABatchIsMarkedAndOnlyIt) {
  env.reset(0, 9, obs.data());
  env.reset(1, 10, obs.data());
  std::vector<StepOutcome> out;
  env.stepBatch(zeros.data(), {1, 1}, obs.data(), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out[0].diverged());
  EXPECT_FALSE(out[1].diverged());
  setDivergingState(1);
  env.stepBatch(zeros.data(), {1, 1}, obs.data(), out);
  EXPECT_FALSE(out[0].diverged()) << out[0].message;
  EXPECT_TRUE(out[1].truncated);
  EXPECT_TRUE(out[1].diverged());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ros_env");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  ros::shutdown();
  return rc;
}
