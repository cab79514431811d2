// algo/collector.hpp on the fake env: step accounting (counted, stored, neither), a population
// over several slots equal to the same episodes one by one, an env outage waited out (the
// partial episode forgotten, then repeated with the same seed) and one too long (TrainerError).
#include "cemsac/algo/collector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "cemsac/env/fake_env.hpp"

namespace cemsac::algo {
namespace {

// The trainer's side of a collector: what the episodes advance, of seed 7.
struct Owner : EpisodeState {
  Owner() : EpisodeState(7) {}
  EpisodeState& state() { return *this; }
};

struct Recorder : TrainerObserver {
  std::vector<EpisodeEvent> episodes;
  std::vector<std::string> warnings;
  void onEpisode(const EpisodeEvent& e) override { episodes.push_back(e); }
  void onWarning(const std::string& w) override { warnings.push_back(w); }
};

// Acts a_j = the target sign with noise, in the box: returns depend on the reset seed and the noise stream.
Collector::PolicyFn noisyPolicy(int act_dim) {
  return [act_dim](int, const double* obs, double* a, Rng& rng) {
    for (int j = 0; j < act_dim; ++j) a[j] = std::max(-1.0, std::min(1.0, 0.8 * obs[0] + 0.3 * rng.normal()));
  };
}

FakeEnvConfig fakeConfig(int slots) {
  FakeEnvConfig c;
  c.num_slots = slots;
  c.episode_length = 15;
  return c;
}

TEST(Collector, CountsStoresOrNeitherAsAsked) {
  FakeEnv env(fakeConfig(1));
  Owner o;
  Collector col(env, 60.0, o.state());
  rl::ReplayBuffer buf(env.spec().obs_dim, env.spec().act_dim);
  col.setReplay(&buf);
  Recorder rec;
  col.setObserver(&rec);
  int hooks = 0;
  Collector::Options train;
  train.kind = "train";
  train.after_step = [&] { ++hooks; };
  const Collector::Result a = col.runEpisode(noisyPolicy(2), train);
  EXPECT_EQ(o.total_steps, a.length);
  EXPECT_EQ(buf.size(), a.length);
  EXPECT_EQ(hooks, a.length);
  Collector::Options eval;
  eval.kind = "eval";
  eval.count = false;
  eval.store = false;
  const Collector::Result b = col.runEpisode(noisyPolicy(2), eval);
  EXPECT_EQ(o.total_steps, a.length);  // unchanged
  EXPECT_EQ(o.uncounted_steps, b.length);
  EXPECT_EQ(buf.size(), a.length);
  ASSERT_EQ(rec.episodes.size(), 2u);
  EXPECT_EQ(rec.episodes[0].kind, "train");
  EXPECT_EQ(rec.episodes[1].kind, "eval");
  EXPECT_EQ(rec.episodes[1].episode, 1);
  EXPECT_EQ(o.episodes, 2);
  EXPECT_GT(o.timing.env, 0.0);
}

TEST(Collector, APopulationOverSlotsEqualsTheSameEpisodesOneByOne) {
  const int n = 7;  // two groups on 4 slots, the second one short
  std::vector<Collector::PolicyFn> pop(n, noisyPolicy(2));
  Collector::Options o;
  o.kind = "cem";
  std::vector<double> returns[2];
  std::vector<float> rewards[2];
  int64_t totals[2];
  for (int slots : {1, 4}) {
    FakeEnv env(fakeConfig(slots));
    Owner own;
    Collector col(env, 60.0, own.state());
    rl::ReplayBuffer buf(env.spec().obs_dim, env.spec().act_dim);
    col.setReplay(&buf);
    const int k = slots == 1 ? 0 : 1;
    for (const Collector::Result& r : col.runEpisodes(pop, o)) returns[k].push_back(r.ret);
    for (int64_t i = 0; i < buf.size(); ++i) rewards[k].push_back(buf.reward(i));
    totals[k] = own.total_steps;
  }
  EXPECT_EQ(returns[0], returns[1]);
  EXPECT_EQ(rewards[0], rewards[1]);  // stored per episode in index order
  EXPECT_EQ(totals[0], totals[1]);
  EXPECT_EQ(static_cast<int64_t>(rewards[0].size()), totals[0]);
}

TEST(Collector, AnOutageWaitedOutRepeatsTheEpisodeAndForgetsThePartialOne) {
  Collector::Options o;
  double clean_return = 0;
  int64_t clean_total = 0;
  {
    FakeEnv env(fakeConfig(1));
    Owner own;
    Collector col(env, 60.0, own.state());
    rl::ReplayBuffer buf(env.spec().obs_dim, env.spec().act_dim);
    col.setReplay(&buf);
    clean_return = col.runEpisode(noisyPolicy(2), o).ret;
    clean_total = own.total_steps;
  }
  FakeEnv env(fakeConfig(1));
  env.failAtStepCall(5, 10.0);  // down for 10 simulated seconds, within the 60 s timeout
  Owner own;
  Collector col(env, 60.0, own.state());
  rl::ReplayBuffer buf(env.spec().obs_dim, env.spec().act_dim);
  col.setReplay(&buf);
  Recorder rec;
  col.setObserver(&rec);
  const Collector::Result r = col.runEpisode(noisyPolicy(2), o);
  EXPECT_EQ(r.ret, clean_return);  // the same episode: same reset seed and noise stream
  EXPECT_EQ(own.total_steps, clean_total);
  EXPECT_EQ(buf.size(), clean_total);
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_NE(rec.warnings[0].find("unavailable"), std::string::npos) << rec.warnings[0];
  EXPECT_EQ(rec.episodes.size(), 1u);  // the partial attempt is no episode
}

TEST(Collector, AnOutageLongerThanTheTimeoutEndsTheRun) {
  FakeEnv env(fakeConfig(1));
  env.failAtStepCall(3, -1);  // never comes back
  Owner own;
  Collector col(env, 5.0, own.state());
  Collector::Options o;
  o.store = false;
  try {
    col.runEpisode(noisyPolicy(2), o);
    FAIL() << "expected TrainerError";
  } catch (const TrainerError& e) {
    EXPECT_NE(std::string(e.what()).find("did not come back within 5 s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cemsac::algo
