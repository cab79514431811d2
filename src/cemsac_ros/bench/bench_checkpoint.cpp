// bench_checkpoint: bytes and seconds of one checkpoint of a run with a full replay buffer,
// before (the whole buffer inside the checkpoint, as every generation wrote it until the replay
// log) and after (the replay log: one appended segment of the transitions new since the last
// checkpoint). Both write to the same directory with fsync, as the trainer does.
//
//   rosrun cemsac_ros bench_checkpoint [--tasks Hopper-v3,Humanoid-v3] [--capacity 1000000]
//       [--new 10000] [--reps 3] [--dir /tmp]
//
// The rest of a checkpoint (networks, Adam state, counters, curve: a CEM-SAC trainer's
// checkpoint without its buffer) is the same before and after; it is measured too and added to
// both. --new: transitions stored per generation (a CEM-SAC generation on a locomotion task
// stores a few thousand to a few tens of thousands). Prints one line per task and a summary.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/fake_env.hpp"
#include "cemsac/rl/replay_log.hpp"
#include "cemsac/util/binary_io.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

uint64_t fileSize(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_size) : 0;
}

void addRandom(cemsac::rl::ReplayBuffer& b, cemsac::Rng& rng, int64_t n) {
  std::vector<double> o(b.obsDim()), o2(b.obsDim()), a(b.actDim());
  for (int64_t i = 0; i < n; ++i) {
    for (double& x : o) x = rng.uniform() - 0.5;
    for (double& x : o2) x = rng.uniform() - 0.5;
    for (double& x : a) x = rng.uniform() - 0.5;
    b.add(o.data(), a.data(), rng.uniform(), o2.data(), false, false);
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string tasks = "Hopper-v3,Humanoid-v3", dir = "/tmp";
  int64_t capacity = 1000000, fresh = 10000;
  int reps = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_checkpoint: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--tasks")
      tasks = value();
    else if (a == "--capacity")
      capacity = std::atoll(value().c_str());
    else if (a == "--new")
      fresh = std::atoll(value().c_str());
    else if (a == "--reps")
      reps = std::atoi(value().c_str());
    else if (a == "--dir")
      dir = value();
    else {
      std::fprintf(stderr, "usage: bench_checkpoint [--tasks A,B] [--capacity N] [--new N] [--reps N] [--dir D]\n");
      return 2;
    }
  }
  if (capacity < 1 || fresh < 1 || fresh > capacity || reps < 1) {
    std::fprintf(stderr, "bench_checkpoint: need 1 <= --new <= --capacity and --reps >= 1\n");
    return 2;
  }
  const std::map<std::string, std::pair<int, int>> dims = {
      {"Hopper-v3", {11, 3}},         {"Walker2d-v3", {17, 6}},   {"HalfCheetah-v3", {17, 6}},
      {"Ant-v3", {111, 8}},           {"Humanoid-v3", {376, 17}}, {"HumanoidStandup-v2", {376, 17}},
      {"InvertedPendulum-v2", {4, 1}}};
  std::printf("# bench_checkpoint: capacity %ld (full), %ld new transitions per checkpoint, %d reps, median; dir %s\n",
              static_cast<long>(capacity), static_cast<long>(fresh), reps, dir.c_str());
  std::stringstream list(tasks);
  std::string task;
  while (std::getline(list, task, ',')) {
    const auto it = dims.find(task);
    if (it == dims.end()) {
      std::fprintf(stderr, "bench_checkpoint: unknown task %s\n", task.c_str());
      return 2;
    }
    const int obs = it->second.first, act = it->second.second;
    const std::string stem = dir + "/bench_checkpoint_" + std::to_string(::getpid()) + "_" + task;

    // the rest of the checkpoint: a CEM-SAC trainer of this size without its buffer
    cemsac::algo::FakeEnvConfig fc;
    fc.obs_dim = obs;
    fc.act_dim = act;
    cemsac::algo::FakeEnv env(fc);
    auto config = cemsac::algo::TrainerConfig::defaults("cem_sac", "paper");
    config.checkpoint_replay = false;
    config.replay_capacity = 1000;
    auto trainer = cemsac::algo::makeTrainer(config, env);
    std::vector<double> rest_s;
    uint64_t rest_bytes = 0;
    for (int r = 0; r < reps; ++r) {
      const auto t = Clock::now();
      cemsac::util::io::writeFileAtomic(stem + ".ckpt", [&](std::ostream& os) { trainer->save(os); });
      rest_s.push_back(since(t));
      rest_bytes = fileSize(stem + ".ckpt");
    }

    cemsac::rl::ReplayBuffer buffer(obs, act, cemsac::rl::ReplayConfig{capacity});
    cemsac::Rng rng(7);
    addRandom(buffer, rng, capacity);
    // before: the whole buffer, atomically (tmp, fsync, rename), every checkpoint
    std::vector<double> before_s;
    uint64_t before_bytes = 0;
    for (int r = 0; r < reps; ++r) {
      addRandom(buffer, rng, fresh);
      const auto t = Clock::now();
      buffer.saveFile(stem + ".inline");
      before_s.push_back(since(t));
      before_bytes = fileSize(stem + ".inline");
    }
    std::remove((stem + ".inline").c_str());
    // after: the log already holds everything up to the last checkpoint (not timed); each
    // checkpoint appends the new transitions
    cemsac::rl::ReplayLog log(stem + ".replay", 1);
    cemsac::rl::ReplayLogState st = log.append(buffer, cemsac::rl::ReplayLogState());
    std::vector<double> after_s;
    uint64_t after_bytes = 0;
    for (int r = 0; r < reps; ++r) {
      addRandom(buffer, rng, fresh);
      const uint64_t was = st.valid_bytes;
      const auto t = Clock::now();
      st = log.append(buffer, st);
      after_s.push_back(since(t));
      after_bytes = st.valid_bytes - was;
    }
    // resume cost: rebuilding the buffer from the whole log (once per resume, not per checkpoint)
    cemsac::rl::ReplayBuffer restored(obs, act, cemsac::rl::ReplayConfig{capacity});
    const auto t = Clock::now();
    log.restore(restored, st);
    const double restore_s = since(t);
    const uint64_t log_bytes = fileSize(stem + ".replay");
    std::remove((stem + ".replay").c_str());
    std::remove((stem + ".ckpt").c_str());

    const double rest = median(rest_s), before = median(before_s) + rest, after = median(after_s) + rest;
    std::printf(
        "checkpoint task=%s obs=%d act=%d buffer=%ld new=%ld before_bytes=%lu before_s=%.3f after_bytes=%lu "
        "after_s=%.4f bytes_ratio=%.1f time_ratio=%.1f (rest of checkpoint %lu bytes %.4f s; resume: log %lu "
        "bytes restored in %.2f s)\n",
        task.c_str(), obs, act, static_cast<long>(capacity), static_cast<long>(fresh),
        static_cast<unsigned long>(before_bytes + rest_bytes), before,
        static_cast<unsigned long>(after_bytes + rest_bytes), after,
        static_cast<double>(before_bytes + rest_bytes) / static_cast<double>(after_bytes + rest_bytes), before / after,
        static_cast<unsigned long>(rest_bytes), rest, static_cast<unsigned long>(log_bytes), restore_s);
    std::fflush(stdout);
  }
  return 0;
}
