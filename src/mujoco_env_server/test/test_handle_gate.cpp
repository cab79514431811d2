// The in-process handle's gate (src/node/handle_gate.hpp): calls pass through while it is open,
// close() waits for a call in flight, and no call reaches the server after close() returned.
// Without the wait the env server nodelet's manager crashed when it was unloaded under a trainer.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "../src/node/handle_gate.hpp"

namespace {

using namespace std::chrono_literals;

// A server whose step() can be held inside the call until the test lets it go.
class HeldServer : public cemsac_msgs::EnvServerHandle {
 public:
  bool getSpec(const cemsac_msgs::GetSpec::Request&, cemsac_msgs::GetSpec::Response& res) override {
    ++calls;
    res.env_id = "Held-v0";
    return true;
  }
  bool reset(const std::string&, const cemsac_msgs::Reset::Request&, cemsac_msgs::Reset::Response&) override {
    ++calls;
    return true;
  }
  bool step(const std::string&, const cemsac_msgs::Step::Request&, cemsac_msgs::Step::Response&) override {
    ++calls;
    std::unique_lock<std::mutex> lock(m);
    inside = true;
    cv.notify_all();
    cv.wait(lock, [this] { return released; });
    inside = false;
    return true;
  }
  bool stepBatch(const std::string&, const cemsac_msgs::StepBatch::Request&,
                 cemsac_msgs::StepBatch::Response&) override {
    ++calls;
    return true;
  }

  std::atomic<int> calls{0};
  std::mutex m;
  std::condition_variable cv;
  bool inside = false;
  bool released = false;
};

TEST(HandleGate, ForwardsEveryCallWhileOpen) {
  HeldServer server;
  server.released = true;
  cemsac::env::HandleGate gate(&server);
  cemsac_msgs::GetSpec spec;
  cemsac_msgs::Reset reset;
  cemsac_msgs::Step step;
  cemsac_msgs::StepBatch batch;
  EXPECT_TRUE(gate.getSpec(spec.request, spec.response));
  EXPECT_EQ(spec.response.env_id, "Held-v0");
  EXPECT_TRUE(gate.reset("c", reset.request, reset.response));
  EXPECT_TRUE(gate.step("c", step.request, step.response));
  EXPECT_TRUE(gate.stepBatch("c", batch.request, batch.response));
  EXPECT_EQ(server.calls.load(), 4);
}

TEST(HandleGate, CloseWaitsForTheCallInFlightAndThenRefusesEveryCall) {
  HeldServer server;
  cemsac::env::HandleGate gate(&server);
  std::atomic<bool> answered{false};
  std::thread client([&] {
    cemsac_msgs::Step step;
    EXPECT_TRUE(gate.step("c", step.request, step.response));
    answered = true;
  });
  {
    std::unique_lock<std::mutex> lock(server.m);
    ASSERT_TRUE(server.cv.wait_for(lock, 10s, [&] { return server.inside; })) << "the call never reached the server";
  }
  std::atomic<bool> closed{false};
  std::thread closer([&] {
    gate.close();
    closed = true;
  });
  std::this_thread::sleep_for(200ms);
  EXPECT_FALSE(closed.load()) << "close() returned while a call was still inside the server";
  // new calls are refused at once, even while close() waits
  cemsac_msgs::GetSpec spec;
  EXPECT_FALSE(gate.getSpec(spec.request, spec.response));
  {
    std::lock_guard<std::mutex> lock(server.m);
    server.released = true;
  }
  server.cv.notify_all();
  closer.join();
  client.join();
  EXPECT_TRUE(closed.load());
  EXPECT_TRUE(answered.load());
  const int before = server.calls.load();
  cemsac_msgs::StepBatch batch;
  cemsac_msgs::Reset reset;
  EXPECT_FALSE(gate.stepBatch("c", batch.request, batch.response));
  EXPECT_FALSE(gate.reset("c", reset.request, reset.response));
  EXPECT_EQ(server.calls.load(), before) << "a call reached the server after close()";
  gate.close();  // twice is fine
}

}  // namespace
