#include "cemsac/algo/collector.hpp"

#include <algorithm>

namespace cemsac::algo {

Collector::Collector(Env& env, double env_timeout, EpisodeState& state)
    : env_(env), spec_(env.spec()), env_timeout_(env_timeout), s_(state) {}

void Collector::checkStop() const {
  if (stop_ && stop_->load()) throw Interrupted("training interrupted");
}

void Collector::emitEpisode(int slot, const Result& r, const char* kind) {
  ++s_.episodes;
  if (!observer_) return;
  EpisodeEvent e;
  e.slot = slot;
  e.episode = s_.episodes - 1;
  e.ret = r.ret;
  e.length = r.length;
  e.terminated = r.terminated;
  e.truncated = r.truncated;
  e.reason = r.reason;
  e.kind = kind;
  e.dropped = r.dropped;
  observer_->onEpisode(e);
}

void Collector::waitForEnv(const EnvUnavailable& e) {
  if (observer_) {
    observer_->onWarning(std::string("env ") + env_.describe() + " unavailable (" + e.what() + "); waiting up to " +
                         std::to_string(static_cast<int>(env_timeout_)) +
                         " s for it to come back, then repeating the interrupted episode");
  }
  if (!env_.waitUntilAvailable(env_timeout_)) {
    throw TrainerError("env " + env_.describe() + " did not come back within " +
                       std::to_string(static_cast<int>(env_timeout_)) + " s (" + e.what() +
                       "); restart the env server and resume the run (resume:=true)");
  }
}

// Reset seeds are 63-bit: the env server's ~reset takes a non-negative int64, so the in-process
// and the ROS env see the same seeds and give the same episodes.
uint64_t Collector::drawResetSeed(const Options& o) {
  return ((o.count || o.store) ? s_.reset_rng.nextU64() : s_.eval_rng.nextU64()) >> 1;
}

Collector::Result Collector::runEpisodeOnce(const PolicyFn& policy, const Options& o, uint64_t reset_seed,
                                            uint64_t noise_seed) {
  std::vector<double> obs(spec_.obs_dim), next(spec_.obs_dim), action(spec_.act_dim);
  Rng noise(noise_seed);
  Result r;
  {
    ScopedTimer t(s_.timing.env);
    env_.reset(0, reset_seed, obs.data());
  }
  for (;;) {
    {
      ScopedTimer t(s_.timing.policy);
      policy(0, obs.data(), action.data(), noise);
    }
    StepOutcome s;
    {
      ScopedTimer t(s_.timing.env);
      s = env_.step(0, action.data(), next.data());
    }
    r.ret += s.reward;
    ++r.length;
    if (o.store) {
      if (s.diverged()) {
        ++r.dropped;
      } else {
        replay_->add(obs.data(), action.data(), s.reward, next.data(), s.terminated, s.truncated);
      }
    }
    if (o.count) {
      ++s_.total_steps;
    } else {
      ++s_.uncounted_steps;
    }
    if (o.after_step) o.after_step();
    if (s.terminated || s.truncated) {
      r.terminated = s.terminated;
      r.truncated = s.truncated;
      r.reason = s.terminated ? "terminated" : (s.message.empty() ? "time_limit" : s.message);
      return r;
    }
    obs.swap(next);
  }
}

Collector::Result Collector::runEpisode(const PolicyFn& policy, const Options& o) {
  checkStop();
  const uint64_t reset_seed = drawResetSeed(o);
  const uint64_t noise_seed = s_.noise_rng.nextU64();
  return runEpisodeRetrying(policy, o, reset_seed, noise_seed);
}

Collector::Result Collector::runEpisodeRetrying(const PolicyFn& policy, const Options& o, uint64_t reset_seed,
                                                uint64_t noise_seed) {
  for (;;) {
    const int64_t steps_before = s_.total_steps, uncounted_before = s_.uncounted_steps;
    const int64_t size_before = replay_ ? replay_->size() : 0, pos_before = replay_ ? replay_->position() : 0;
    try {
      Result r = runEpisodeOnce(policy, o, reset_seed, noise_seed);
      s_.dropped_transitions += r.dropped;
      emitEpisode(0, r, o.kind);
      return r;
    } catch (const EnvUnavailable& e) {
      waitForEnv(e);
      // forget the partial attempt: its transitions and its steps
      s_.total_steps = steps_before;
      s_.uncounted_steps = uncounted_before;
      if (replay_ && o.store) replay_->rewind(size_before, pos_before);
    }
  }
}

void Collector::runGroup(const std::vector<PolicyFn>& policies, size_t first, size_t count, const Options& o,
                         const std::vector<uint64_t>& reset_seeds, const std::vector<uint64_t>& noise_seeds,
                         std::vector<Result>& results) {
  const int n = spec_.num_slots, no = spec_.obs_dim, na = spec_.act_dim;
  std::vector<double> obs(static_cast<size_t>(n) * no), next(obs.size()), actions(static_cast<size_t>(n) * na, 0.0);
  std::vector<uint8_t> active(n, 0);
  std::vector<StepOutcome> out(n);
  std::vector<Rng> noise;
  // per episode: its transitions, appended to the buffer once the whole group has finished
  struct Trace {
    std::vector<double> obs, act, reward, next;
    std::vector<uint8_t> terminated, truncated;
  };
  std::vector<Trace> traces(count);
  for (size_t k = 0; k < count; ++k) {
    noise.emplace_back(noise_seeds[first + k]);
    ScopedTimer t(s_.timing.env);
    env_.reset(static_cast<int>(k), reset_seeds[first + k], obs.data() + k * no);
    active[k] = 1;
    results[first + k] = Result();
  }
  size_t running = count;
  while (running > 0) {
    {
      ScopedTimer t(s_.timing.policy);
      for (size_t k = 0; k < count; ++k) {
        if (active[k]) policies[first + k](static_cast<int>(k), obs.data() + k * no, actions.data() + k * na, noise[k]);
      }
    }
    {
      ScopedTimer t(s_.timing.env);
      env_.stepBatch(actions.data(), active, next.data(), out);
    }
    for (size_t k = 0; k < count; ++k) {
      if (!active[k]) continue;
      Result& r = results[first + k];
      const StepOutcome& s = out[k];
      r.ret += s.reward;
      ++r.length;
      if (o.store && s.diverged()) {
        ++r.dropped;
      } else if (o.store) {
        Trace& t = traces[k];
        t.obs.insert(t.obs.end(), obs.begin() + k * no, obs.begin() + (k + 1) * no);
        t.act.insert(t.act.end(), actions.begin() + k * na, actions.begin() + (k + 1) * na);
        t.reward.push_back(s.reward);
        t.next.insert(t.next.end(), next.begin() + k * no, next.begin() + (k + 1) * no);
        t.terminated.push_back(s.terminated);
        t.truncated.push_back(s.truncated);
      }
      if (s.terminated || s.truncated) {
        r.terminated = s.terminated;
        r.truncated = s.truncated;
        r.reason = s.terminated ? "terminated" : (s.message.empty() ? "time_limit" : s.message);
        active[k] = 0;
        --running;
      }
    }
    obs.swap(next);
  }
  // the group is complete: account for it in episode order
  for (size_t k = 0; k < count; ++k) {
    const Result& r = results[first + k];
    if (o.store) {
      const Trace& t = traces[k];
      for (size_t i = 0; i < t.reward.size(); ++i) {
        replay_->add(&t.obs[i * no], &t.act[i * na], t.reward[i], &t.next[i * no], t.terminated[i], t.truncated[i]);
      }
    }
    if (o.count) {
      s_.total_steps += r.length;
    } else {
      s_.uncounted_steps += r.length;
    }
    s_.dropped_transitions += r.dropped;
    emitEpisode(static_cast<int>(k), r, o.kind);
  }
}

std::vector<Collector::Result> Collector::runEpisodes(const std::vector<PolicyFn>& policies, const Options& o) {
  checkStop();
  const size_t m = policies.size();
  std::vector<uint64_t> reset_seeds(m), noise_seeds(m);
  for (size_t i = 0; i < m; ++i) {
    reset_seeds[i] = drawResetSeed(o);
    noise_seeds[i] = s_.noise_rng.nextU64();
  }
  std::vector<Result> results(m);
  const size_t slots = static_cast<size_t>(spec_.num_slots);
  if (slots == 1) {
    // one slot: plain episodes, same seeds and order, same result
    Options plain = o;
    plain.after_step = nullptr;
    for (size_t i = 0; i < m; ++i) {
      results[i] = runEpisodeRetrying(policies[i], plain, reset_seeds[i], noise_seeds[i]);
      checkStop();
    }
    return results;
  }
  for (size_t first = 0; first < m; first += slots) {
    const size_t count = std::min(slots, m - first);
    for (;;) {
      try {
        runGroup(policies, first, count, o, reset_seeds, noise_seeds, results);
        break;
      } catch (const EnvUnavailable& e) {
        waitForEnv(e);  // nothing of the group was accounted yet: run it again
      }
    }
    checkStop();
  }
  return results;
}

}  // namespace cemsac::algo
