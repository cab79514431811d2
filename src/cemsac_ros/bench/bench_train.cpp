// bench_train: training throughput of each algorithm through the real env server, and where the
// wall time goes; projects the wall time of 1e6-step runs and the cost of the paper's Table III.
//
//   rosrun cemsac_ros bench_train [--env Hopper-v3[,Walker2d-v3...]] [--budget 20000] [--algos cem_sac,sac,cem,cem_td3]
//                                 [--humanoid-budget 3000] [--num-envs 5] [--threads 1]
//                                 [--profile reference_code|paper] [--transport service,nodelet]
//
// Each algorithm runs its configuration of the profile (default: the trainer's default profile)
// for `budget` counted steps (after the profile's uncounted random warm-up, if it has one) against an env_server child
// exactly as cemsac_trainer does (same env clients, same trainer), without recording, over each transport
// of --transport in turn, side by side (default both):
//   service  an env_server process of its own, called over its services (RosEnv);
//   nodelet  the env server nodelet (mujoco_env_server/EnvServer) loaded into this process with
//            nodelet::Loader, called in-process (InProcessEnv), as train.launch transport:=nodelet runs it.
// One line per run:
//   train_bench task=... transport=... algo=... counted_steps=... env_steps=... wall_s=... env_steps_per_s=...
//     updates=... updates_per_s=... ms_per_update=... share_env_server=... share_transport=...
//     share_updates=... share_policy=... share_other=...
// env_steps counts every interaction (counted, warm-up and evaluation). The env server's share
// is env_steps x the in-process cost of one env step of the same task (measured in this run with
// random actions); transport is the rest of the time spent inside env calls (service round
// trips, serialisation); updates include minibatch sampling; policy is the actor's forward pass.
//
// The projection (one line per run) assumes the measured costs per interaction step and per
// update, and the algorithm's update schedule from its configuration. CEM-SAC and SAC
// update after each training step: updates_per_step until late_trigger fires, then
// updates_per_step_late (CEM-SAC `paper`: 2 until the buffer holds 10 % of its 1e6 capacity,
// then 3; `reference_code`: 1 until the first generation start past 10 % of the budget, then 2), so
// updates(1e6) = u * (T + (1e6 - T) * late / early) with u the measured updates per counted step
// (still in the early phase at these budgets) and T the counted step where the trigger fires
// (the buffer fraction read as counted steps). CEM-TD3 makes none before td3_start_steps and
// then 1 + population/2 per counted step (its critic, then each learning actor, for the previous
// generation's steps): updates(1e6) = (1 + N/2) * (1e6 - td3_start_steps); CEM makes none.
// The uncounted warm-up happens once, so it is taken out of the measured evaluation steps per
// counted step and added once:
//   train_projection task=... transport=... algo=... steps=1000000 hours=... updates=... ms_per_update=...
//
// With several tasks (--env A,B,...), every algorithm runs on each and one line sums the
// projections, the wall time of the experiment run one run at a time (config/sweeps/six_tasks.yaml):
//   experiment_projection transport=... tasks=... algos=... runs=... hours_one_at_a_time=...
//
// With one task, every algorithm measured on it and CEM-SAC on Humanoid-v3, the cost of the
// paper's Table III (config/sweeps/table3.yaml: 6 tasks x 4 algorithms x 30 seeds x 1e6 steps)
// is projected by a stated rule: Hopper-v3, Walker2d-v3 and HalfCheetah-v3 (11-17 observations,
// 3-6 actions: the 256 x 256 hidden layer dominates every update) cost what the first task
// measured; Ant-v3, Humanoid-v3 and HumanoidStandup-v2 (111-376 observations) cost that times
// the measured Humanoid-v3 / first-task ratio of CEM-SAC (an upper bound for Ant-v3). A run keeps
// one core busy (its update thread; the env server idles during updates), so busy core-hours
// are run-hours; a Slurm allocation of cpus_per_task cores per run books that many times more:
//   table3_projection transport=... algo=... runs=... hours_per_run_small=... hours_per_run_large=... core_hours=...
//   table3_projection transport=... total runs=720 core_hours=... allocated_core_hours(cpus_per_task=2)=...
#include <nodelet/loader.h>
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <cemsac_common/bench_support.hpp>

#include "../src/node/ros_env.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"
#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/util/cpu.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace cemsac;

struct Options {
  // one task, or several (--env A,B,...: every algorithm on each, and the experiment's total)
  std::vector<std::string> envs = {"Hopper-v3"};
  int64_t budget = 20000;
  std::vector<std::string> algos = {"cem_sac", "sac", "cem", "cem_td3"};
  int64_t humanoid_budget = 3000;
  int num_envs = 5;
  int threads = 1;
  std::string profile = algo::toString(algo::kDefaultProfile);
  std::vector<std::string> transports = {"service", "nodelet"};
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t p = 0;
  while (p <= s.size()) {
    size_t q = s.find(',', p);
    if (q == std::string::npos) q = s.size();
    if (q > p) out.push_back(s.substr(p, q - p));
    p = q + 1;
  }
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_train: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--env")
      o.envs = split(next());
    else if (a == "--budget")
      o.budget = std::atoll(next().c_str());
    else if (a == "--algos")
      o.algos = split(next());
    else if (a == "--humanoid-budget")
      o.humanoid_budget = std::atoll(next().c_str());
    else if (a == "--num-envs")
      o.num_envs = std::atoi(next().c_str());
    else if (a == "--threads")
      o.threads = std::atoi(next().c_str());
    else if (a == "--profile")
      o.profile = next();
    else if (a == "--transport") {
      o.transports = split(next());
      for (const auto& t : o.transports) {
        if (t != "service" && t != "nodelet") {
          std::fprintf(stderr, "bench_train: --transport %s: use service, nodelet or both (service,nodelet)\n",
                       t.c_str());
          std::exit(2);
        }
      }
    } else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: bench_train [--env ID[,ID...]] [--budget N] [--algos a,b] [--humanoid-budget N] [--num-envs N] "
          "[--threads N] [--profile reference_code|paper] [--transport service,nodelet]\n");
      std::exit(0);
    } else if (a.rfind("__", 0) != 0) {
      std::fprintf(stderr, "bench_train: unknown argument %s (see --help)\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

// Seconds per env step of the task in-process, random actions, resets at episode ends.
double inprocessStepSeconds(const std::string& env_id) {
  algo::MujocoEnv env(env_id, 1);
  const auto& s = env.spec();
  std::vector<double> obs(s.obs_dim), a(s.act_dim);
  Rng rng(1);
  uint64_t seed = 0;
  env.reset(0, seed++, obs.data());
  long steps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < 1.5) {
    for (int i = 0; i < 200; ++i) {
      for (int j = 0; j < s.act_dim; ++j) a[j] = rng.uniform(s.action_low[j], s.action_high[j]);
      const algo::StepOutcome o = env.step(0, a.data(), obs.data());
      ++steps;
      if (o.terminated || o.truncated) env.reset(0, seed++, obs.data());
    }
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return elapsed / steps;
}

struct Result {
  double wall = 0, updates_per_counted = 0, ms_per_update = 0, nonupdate_per_step = 0, eval_per_counted = 0;
  double warmup_steps = 0;  // uncounted random warm-up (once per run)
  double hours_1e6 = 0;     // the projected 1e6-step run (project())
};

Result runOne(const std::string& env_id, node::ContractEnv& env, const std::string& transport_name,
              const std::string& algo_name, const std::string& profile, int64_t budget, int threads,
              double step_seconds) {
  algo::TrainerConfig c = algo::TrainerConfig::defaults(algo_name, profile);
  c.budget = budget;
  c.threads = threads;
  // the measured run is the start of a 1e6-step run, whose update switch at a fraction of the
  // budget comes at that fraction of 1e6 counted steps, past this short budget: a switch at the
  // fraction of the short budget would measure the late phase and the projection count it twice
  if (c.late_trigger == algo::LateTrigger::kBudgetFraction) {
    c.late_trigger = algo::LateTrigger::kCountedSteps;
    c.late_trigger_value *= 1e6;
  }
  auto trainer = algo::makeTrainer(c, env);
  const auto t0 = Clock::now();
  while (!trainer->done()) trainer->runGeneration();
  Result r;
  r.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const algo::TimeBreakdown& t = trainer->timing();
  // every interaction: counted, warm-up and evaluation
  const int64_t all_steps = trainer->totalSteps() + trainer->uncountedSteps();
  const double env_server = all_steps * step_seconds;
  const double transport = std::max(0.0, t.env - env_server);
  const double other = std::max(0.0, r.wall - t.env - t.updates - t.policy);
  const int64_t updates = trainer->updates();
  std::printf(
      "train_bench task=%s transport=%s algo=%s counted_steps=%ld env_steps=%ld wall_s=%.1f env_steps_per_s=%.0f "
      "updates=%ld updates_per_s=%.1f ms_per_update=%.3f share_env_server=%.3f share_transport=%.3f "
      "share_updates=%.3f share_policy=%.3f share_other=%.3f %s\n",
      env_id.c_str(), transport_name.c_str(), algo_name.c_str(), static_cast<long>(trainer->totalSteps()),
      static_cast<long>(all_steps), r.wall, all_steps / r.wall, static_cast<long>(updates), updates / r.wall,
      updates ? 1e3 * t.updates / updates : 0.0, env_server / r.wall, transport / r.wall, t.updates / r.wall,
      t.policy / r.wall, other / r.wall, util::cpuLabel().c_str());
  std::fflush(stdout);
  r.updates_per_counted = static_cast<double>(updates) / trainer->totalSteps();
  r.ms_per_update = updates ? 1e3 * t.updates / updates : 0.0;
  r.nonupdate_per_step = (r.wall - t.updates) / all_steps;
  r.warmup_steps = c.warmup_counted ? 0.0 : static_cast<double>(c.warmup_steps);
  r.eval_per_counted =
      std::max(0.0, static_cast<double>(trainer->uncountedSteps()) - r.warmup_steps) / trainer->totalSteps();
  return r;
}

// Updates of a 1e6-step run: CEM-SAC and SAC from the measured updates per counted step, CEM-TD3
// from its configuration (see the header).
double projectedUpdates(const std::string& algo_name, const std::string& profile, double u) {
  const double steps = 1e6;
  if (algo_name == "cem") return 0;
  const algo::TrainerConfig c = algo::TrainerConfig::defaults(algo_name, profile);
  // CEM-TD3 (cem_td3_trainer.cpp, CEM-RL's rule): none before td3_start_steps, then each
  // generation trains the critic for the previous generation's steps and each of the
  // population/2 learning actors for as many again. A short run's u averages the idle start
  // in (a 12,000-step run: one sixth of the rate), so the schedule comes from the configuration.
  if (algo_name == "cem_td3")
    return (1.0 + static_cast<double>(c.population / 2)) *
           std::max(0.0, steps - static_cast<double>(c.td3_start_steps));
  double trigger = steps;  // "never"
  if (c.late_trigger == algo::LateTrigger::kCountedSteps) trigger = std::min(steps, c.late_trigger_value);
  // at the first generation start past the fraction: read as the fraction itself (a generation
  // is a few thousand of the 1e6 steps)
  if (c.late_trigger == algo::LateTrigger::kBudgetFraction) trigger = std::min(steps, c.late_trigger_value * steps);
  if (c.late_trigger == algo::LateTrigger::kBufferFraction)
    trigger = std::min(steps, c.late_trigger_value * c.replay_capacity);
  const double late = c.updates_per_step > 0 ? static_cast<double>(c.updates_per_step_late) / c.updates_per_step : 1.0;
  return u * (trigger + (steps - trigger) * late);
}

void project(const std::string& env_id, const std::string& transport, const std::string& algo_name,
             const std::string& profile, Result& r) {
  const double steps = 1e6;
  const double updates = projectedUpdates(algo_name, profile, r.updates_per_counted);
  const double seconds =
      (steps * (1 + r.eval_per_counted) + r.warmup_steps) * r.nonupdate_per_step + updates * r.ms_per_update * 1e-3;
  r.hours_1e6 = seconds / 3600.0;
  // an algorithm that updates but made no update in the measured run (CEM-TD3's first
  // generations act before its td3_start_steps) has no cost per update to project from
  if (algo_name != "cem" && r.updates_per_counted == 0) {
    r.hours_1e6 = std::numeric_limits<double>::quiet_NaN();
    std::printf(
        "train_projection task=%s transport=%s algo=%s profile=%s steps=1000000 hours=nan (no update in the "
        "measured run: raise --budget) %s\n",
        env_id.c_str(), transport.c_str(), algo_name.c_str(), profile.c_str(), util::cpuLabel().c_str());
    std::fflush(stdout);
    return;
  }
  std::printf(
      "train_projection task=%s transport=%s algo=%s profile=%s steps=1000000 hours=%.2f updates=%.0f "
      "ms_per_update=%.3f "
      "seconds_per_interaction_without_updates=%.6f %s\n",
      env_id.c_str(), transport.c_str(), algo_name.c_str(), profile.c_str(), r.hours_1e6, updates, r.ms_per_update,
      r.nonupdate_per_step, util::cpuLabel().c_str());
  std::fflush(stdout);
}

// Table III's cost by the rule in the header, from the 1e6-step projections of this run.
void projectTable3(const std::string& transport, const std::vector<std::pair<std::string, double>>& small_hours,
                   double large_ratio) {
  const int seeds = 30, tasks_per_class = 3;
  double total = 0;
  int runs = 0;
  for (const auto& [algo_name, hours] : small_hours) {
    const int n = 2 * tasks_per_class * seeds;
    const double core_hours = seeds * tasks_per_class * (hours + hours * large_ratio);
    std::printf(
        "table3_projection transport=%s algo=%s runs=%d hours_per_run_small=%.2f hours_per_run_large=%.2f "
        "core_hours=%.0f\n",
        transport.c_str(), algo_name.c_str(), n, hours, hours * large_ratio, core_hours);
    total += core_hours;
    runs += n;
  }
  std::printf(
      "table3_projection transport=%s total runs=%d core_hours=%.0f allocated_core_hours(cpus_per_task=2)=%.0f "
      "large_task_ratio=%.2f\n",
      transport.c_str(), runs, total, 2 * total, large_ratio);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  const auto master = bench::ensureMaster("bench_train");
  ros::init(argc, argv, "bench_train", ros::init_options::AnonymousName | ros::init_options::NoRosout);
  for (int i = 0; i < 100 && !ros::master::check(); ++i) ros::WallDuration(0.1).sleep();
  if (!ros::master::check()) {
    std::fprintf(stderr, "bench_train: no ROS master\n");
    return 1;
  }
  const std::string server_bin = bench::selfDir() + "/../mujoco_env_server/env_server";
  try {
    algo::TrainerConfig::defaults("cem_sac", opt.profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_train: --profile: %s\n", e.what());
    return 2;
  }
  // the CPU by family and AVX-512 flags (family 25 came with and without AVX-512), and the
  // backend gemm_backend: auto resolves to there
  std::printf("# bench_train: %s configurations, %d env slots, %d update thread(s), %s\n# cpu: %s; %s\n",
              opt.profile.c_str(), opt.num_envs, opt.threads, util::cpuLabel().c_str(), util::cpuDescription().c_str(),
              nn::autoBackendReason().c_str());
  // the in-process env servers: nodelets of this process (no ROS API of the loader's own)
  nodelet::Loader loader(false);
  // hours of each algorithm's 1e6-step run, by transport
  using Hours = std::map<std::string, std::vector<std::pair<std::string, double>>>;
  auto runTask = [&](const std::string& env_id, int64_t budget, const std::vector<std::string>& algos) {
    const double step_seconds = inprocessStepSeconds(env_id);
    std::printf("# %s: in-process env step %.1f us\n", env_id.c_str(), 1e6 * step_seconds);
    const std::string tag = std::to_string(getpid()) + "_" + std::to_string(budget);
    // service: an env server process of its own
    const std::string server = "/bench_train_env_" + tag;
    bench::Child child(
        {server_bin, "__name:=" + server.substr(1), "_env:=" + env_id, "_num_envs:=" + std::to_string(opt.num_envs)});
    // nodelet: the same server loaded into this process
    const std::string in_process = "/bench_train_nodelet_" + tag;
    ros::param::set(in_process + "/env", env_id);
    ros::param::set(in_process + "/num_envs", opt.num_envs);
    if (!loader.load(in_process, "mujoco_env_server/EnvServer", {}, {})) {
      throw std::runtime_error("could not load the nodelet mujoco_env_server/EnvServer (is the workspace sourced?)");
    }
    Hours hours;
    for (const auto& a : algos) {
      for (const auto& t : opt.transports) {
        std::unique_ptr<node::ContractEnv> env =
            t == "nodelet" ? node::connectEnv(in_process, 30, env_id, node::Transport::kInProcess, nullptr)
                           : node::connectEnv(server, 30, env_id, node::Transport::kService, nullptr);
        Result r = runOne(env_id, *env, t, a, opt.profile, budget, opt.threads, step_seconds);
        project(env_id, t, a, opt.profile, r);
        hours[t].emplace_back(a, r.hours_1e6);
      }
    }
    loader.unload(in_process);
    return hours;
  };
  try {
    if (opt.envs.size() > 1) {
      // an experiment of every algorithm on every task (config/sweeps/six_tasks.yaml's shape), one
      // run at a time: its wall time is the sum of its runs' projections
      std::map<std::string, double> total;
      std::map<std::string, int> unprojected;
      for (const auto& env_id : opt.envs) {
        for (const auto& [t, runs] : runTask(env_id, opt.budget, opt.algos)) {
          for (const auto& run : runs) {
            if (std::isnan(run.second))
              ++unprojected[t];
            else
              total[t] += run.second;
          }
        }
      }
      for (const auto& [t, hours] : total) {
        std::printf(
            "experiment_projection transport=%s tasks=%zu algos=%zu runs=%zu hours_one_at_a_time=%.1f "
            "runs_not_projected=%d %s\n",
            t.c_str(), opt.envs.size(), opt.algos.size(), opt.envs.size() * opt.algos.size(), hours, unprojected[t],
            util::cpuLabel().c_str());
      }
      std::fflush(stdout);
    } else {
      const std::string& env_id = opt.envs.front();
      const Hours small = runTask(env_id, opt.budget, opt.algos);
      if (opt.humanoid_budget > 0 && env_id != "Humanoid-v3") {
        const Hours large = runTask("Humanoid-v3", opt.humanoid_budget, {"cem_sac"});
        for (const auto& t : opt.transports) {
          const auto& s = small.at(t);
          const auto cem_sac = std::find_if(s.begin(), s.end(), [](const auto& p) { return p.first == "cem_sac"; });
          if (s.size() == 4 && cem_sac != s.end() && cem_sac->second > 0) {
            projectTable3(t, s, large.at(t).front().second / cem_sac->second);
          }
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_train: %s\n", e.what());
    return 1;
  }
  ros::shutdown();
  return 0;
}
