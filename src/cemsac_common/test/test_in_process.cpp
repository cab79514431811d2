// The in-process registry: servers found by name and kind, held weakly; trainers stopped together
// and the first failure kept as the process's status.
#include <gtest/gtest.h>

#include "cemsac_common/in_process.hpp"

namespace ip = cemsac::common::in_process;

namespace {
struct Server {
  static constexpr const char* kKind = "test::Server/1";
  int value = 0;
};
}  // namespace

TEST(InProcess, ServersAreFoundByNameAndKindWhileTheyLive) {
  auto s = std::make_shared<Server>();
  s->value = 7;
  ip::publishServer("/env", Server::kKind, s);
  ASSERT_NE(ip::findServerAs<Server>("/env"), nullptr);
  EXPECT_EQ(ip::findServerAs<Server>("/env")->value, 7);
  EXPECT_EQ(ip::findServer("/env", "another::Kind/1"), nullptr);
  EXPECT_EQ(ip::findServer("/other", Server::kKind), nullptr);
  // a second live server of the same name is refused, naming it
  auto t = std::make_shared<Server>();
  try {
    ip::publishServer("/env", Server::kKind, t);
    FAIL() << "a second server under /env was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/env"), std::string::npos) << e.what();
  }
  // withdrawing another server's entry leaves this one
  ip::withdrawServer("/env", t.get());
  EXPECT_NE(ip::findServer("/env", Server::kKind), nullptr);
  // destroyed: gone at once, and the name is free again
  s.reset();
  EXPECT_EQ(ip::findServer("/env", Server::kKind), nullptr);
  ip::publishServer("/env", Server::kKind, t);
  EXPECT_EQ(ip::findServerAs<Server>("/env").get(), t.get());
  ip::withdrawServer("/env", t.get());
  EXPECT_EQ(ip::findServer("/env", Server::kKind), nullptr);
}

TEST(InProcess, TrainersStopTogetherAndTheFirstFailureIsTheStatus) {
  std::atomic<bool> a{false}, b{false};
  const int ended = ip::endedRuns();
  ip::enrolRun(&a);
  ip::enrolRun(&b);
  EXPECT_EQ(ip::runningRuns(), 2);
  ip::stopRuns();
  EXPECT_TRUE(a.load());
  EXPECT_TRUE(b.load());
  ip::runEnded(&a, 0);
  EXPECT_EQ(ip::exitStatus(), 0);
  ip::runEnded(&b, 1);
  EXPECT_EQ(ip::runningRuns(), 0);
  EXPECT_EQ(ip::endedRuns(), ended + 2);
  EXPECT_EQ(ip::exitStatus(), 1);
}
