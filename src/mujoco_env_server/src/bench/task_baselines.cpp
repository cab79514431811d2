// task_baselines: the returns of the two policies that learn nothing, on every registered task:
// the zero action (the box's centre where 0 lies outside it) and uniform random actions in the
// box. A learned policy's score means something only above both: issue 19's table puts them
// beside every final score, and a run that ends near them has not learned.
//
// In-process (EnvSlot, the env server's own step), the benchmark contact mode, episodes to the
// task's time limit or termination. Episode k starts from reset seed `seed + k` (the same initial
// states for both policies) and draws its random actions from stream ("random_actions", k).
//   rosrun mujoco_env_server task_baselines [--episodes N] [--seed S] [--env ID ...]
// One line per task and policy: mean, standard deviation, min and max of the returns, and the
// mean episode length.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "mujoco_env_server/env_slot.hpp"
#include "mujoco_env_server/task.hpp"

using namespace cemsac;

namespace {

struct Summary {
  double mean = 0, sd = 0, lo = 0, hi = 0, length = 0;
};

Summary summarize(const std::vector<double>& returns, const std::vector<int>& lengths) {
  Summary s;
  const double n = static_cast<double>(returns.size());
  for (double r : returns) s.mean += r / n;
  for (double r : returns) s.sd += (r - s.mean) * (r - s.mean) / n;  // population SD, as Table III's
  s.sd = std::sqrt(s.sd);
  s.lo = *std::min_element(returns.begin(), returns.end());
  s.hi = *std::max_element(returns.begin(), returns.end());
  for (int l : lengths) s.length += l / n;
  return s;
}

// One policy's episodes on one slot: random = false acts with the zero action (clamped into the
// box), true with uniform random actions in it.
Summary run(env::EnvSlot& e, bool random, int episodes, uint64_t seed) {
  const int na = e.actionDim();
  std::vector<double> obs(e.observationDim()), info(e.infoDim()), a(na);
  std::vector<double> returns;
  std::vector<int> lengths;
  for (int k = 0; k < episodes; ++k) {
    e.reseed(seed + k);
    e.reset(obs.data());
    Rng rng = Rng::stream(seed, "random_actions", k);
    double ret = 0;
    int len = 0;
    for (;;) {
      for (int j = 0; j < na; ++j) {
        const double lo = e.actionLow()[j], hi = e.actionHigh()[j];
        a[j] = random ? rng.uniform(lo, hi) : std::min(std::max(0.0, lo), hi);
      }
      const env::StepResult r = e.step(a.data(), obs.data(), info.data());
      ret += r.reward;
      ++len;
      if (r.terminated || r.truncated) break;
    }
    returns.push_back(ret);
    lengths.push_back(len);
  }
  return summarize(returns, lengths);
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "task_baselines: %s\nusage: task_baselines [--episodes N] [--seed S] [--env ID ...]\n", why);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int episodes = 10;
  uint64_t seed = 0;
  std::vector<std::string> ids;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--episodes" && i + 1 < argc) {
      episodes = std::atoi(argv[++i]);
      if (episodes < 1) usage("--episodes takes a whole number >= 1");
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--env" && i + 1 < argc) {
      ids.push_back(argv[++i]);
    } else {
      usage(("unknown argument '" + arg + "'").c_str());
    }
  }
  if (ids.empty()) ids = env::taskIds();
  std::printf(
      "# task_baselines --episodes %d --seed %llu: returns of the zero action and of uniform random actions "
      "(mean +- SD over the episodes, min, max, mean length)\n",
      episodes, static_cast<unsigned long long>(seed));
  for (const std::string& id : ids) {
    try {
      env::EnvSlot e(env::loadTask(id), env::EnvOptions{}, 1);
      for (const bool random : {false, true}) {
        const Summary s = run(e, random, episodes, seed);
        std::printf("%s %s return %.1f +- %.1f min %.1f max %.1f length %.1f\n", id.c_str(),
                    random ? "random_action" : "zero_action", s.mean, s.sd, s.lo, s.hi, s.length);
        std::fflush(stdout);
      }
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "task_baselines: %s: %s\n", id.c_str(), ex.what());
      return 1;
    }
  }
  return 0;
}
