// bench_env: env steps per second of the physics alone, the in-process env, the ROS ~step
// service and the ROS ~step_batch service, per task, all in one run.
//
//   rosrun mujoco_env_server bench_env [--tasks Hopper-v3,Ant-v3] [--seconds 2] [--reps 3]
//                                      [--batch 10] [--view]
//
// Modes (one line each, `env_bench task=... mode=... steps_per_s=... ratio_to_bare=...`):
//   bare       mj_step x frame_skip on the same model, replaying the in-process run's episodes
//              (same actions, same resets), so the difference is exactly the env's own work
//   inprocess  EnvSlot::step (ctrl, physics, divergence checks, reward, observation) + resets
//   service    ~step with a persistent roscpp client against an env_server child process
//   batch10    ~step_batch with 10 slots (env steps counted over all slots)
// With --view, also the cost of the rviz view (the `service` server has no ~view_slot, the default):
//   service_view      ~step against a server with ~view_slot:=0 at its default rate (the task's
//                     real time, 1/dt), with a /tf subscriber here, as rviz would be
//   service_view_all  the same with ~view_rate:=1e6: TF of every step published and received
// Every mode runs --reps times interleaved and reports the median, so that a noisy neighbour
// on this shared machine hits every mode alike. If no ROS master runs, one is started on a free
// port for the duration (rosmaster --core); the env servers are children that are stopped at
// the end.
#include <ros/ros.h>

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <cemsac_msgs/GetSpec.h>
#include <cemsac_msgs/Reset.h>
#include <cemsac_msgs/Step.h>
#include <cemsac_msgs/StepBatch.h>

#include "cemsac_common/bench_support.hpp"
#include "mujoco_env_server/env_slot.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using cemsac::Rng;
using cemsac::bench::Child;
namespace env = cemsac::env;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Options {
  std::vector<std::string> tasks = {"Hopper-v3", "Walker2d-v3", "HalfCheetah-v3",
                                    "Ant-v3",    "Humanoid-v3", "HumanoidStandup-v2"};
  double seconds = 2.0;
  int reps = 3;
  int batch = 10;
  bool view = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_env: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--tasks") {
      o.tasks.clear();
      std::string s = next();
      size_t p = 0;
      while (p <= s.size()) {
        size_t q = s.find(',', p);
        if (q == std::string::npos) q = s.size();
        if (q > p) o.tasks.push_back(s.substr(p, q - p));
        p = q + 1;
      }
    } else if (a == "--seconds") {
      o.seconds = std::atof(next().c_str());
    } else if (a == "--reps") {
      o.reps = std::max(1, std::atoi(next().c_str()));
    } else if (a == "--batch") {
      o.batch = std::max(2, std::atoi(next().c_str()));
    } else if (a == "--view") {
      o.view = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: bench_env [--tasks A,B] [--seconds S] [--reps R] [--batch N] [--view]\n");
      std::exit(0);
    } else if (a.rfind("__", 0) == 0 || a.find(":=") != std::string::npos) {
      // ROS remapping arguments
    } else {
      std::fprintf(stderr, "bench_env: unknown argument %s (see --help)\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

// Uniform random actions in the box, cycled through by every mode.
std::vector<double> randomActions(const env::EnvSlot& e, int count, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> a(static_cast<size_t>(count) * e.actionDim());
  for (int k = 0; k < count; ++k)
    for (int j = 0; j < e.actionDim(); ++j) a[k * e.actionDim() + j] = rng.uniform(e.actionLow()[j], e.actionHigh()[j]);
  return a;
}

constexpr int kActionTable = 4096;

// In-process env: steps with resets at episode ends; records episode lengths for the bare loop.
double runInProcess(env::EnvSlot& e, const std::vector<double>& actions, double budget, std::vector<int>& episodes,
                    long& steps_out) {
  std::vector<double> obs(e.observationDim()), info(e.infoDim());
  const int na = e.actionDim();
  episodes.clear();
  e.reseed(1);
  e.reset(obs.data());
  long steps = 0;
  int k = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  do {
    for (int i = 0; i < 256; ++i) {
      const env::StepResult r = e.step(&actions[(k++ % kActionTable) * na], obs.data(), info.data());
      ++steps;
      if (r.end != env::EpisodeEnd::kNone) {
        episodes.push_back(r.episode_step);
        e.reset(obs.data());
      }
    }
    elapsed = seconds(t0, Clock::now());
  } while (elapsed < budget);
  episodes.push_back(e.episodeStep());
  steps_out = steps;
  return steps / elapsed;
}

// The same physics as runInProcess: same actions, resets at the same steps (mj_resetData,
// qpos0 + noise, mj_forward), and nothing else.
double runBare(const env::EnvSlot& e, const std::vector<double>& actions, const std::vector<int>& episodes) {
  const mjModel* m = e.model();
  env::DataPtr data = env::makeData(m);
  mjData* d = data.get();
  const int na = e.actionDim();
  const int frame_skip = e.spec().frame_skip;
  Rng rng(1);
  long steps = 0;
  int k = 0;
  const auto t0 = Clock::now();
  for (int len : episodes) {
    mj_resetData(m, d);
    e.task().addResetNoise(m, rng, d->qpos, d->qvel);
    mj_forward(m, d);
    for (int s = 0; s < len; ++s) {
      const double* a = &actions[(k++ % kActionTable) * na];
      for (int j = 0; j < na; ++j) d->ctrl[j] = a[j];
      for (int f = 0; f < frame_skip; ++f) mj_step(m, d);
      ++steps;
    }
  }
  return steps / seconds(t0, Clock::now());
}

double runService(const std::string& server, const std::vector<double>& actions, int na, double budget) {
  ros::NodeHandle nh;
  ros::ServiceClient reset = nh.serviceClient<cemsac_msgs::Reset>(server + "/reset", true);
  ros::ServiceClient step = nh.serviceClient<cemsac_msgs::Step>(server + "/step", true);
  cemsac_msgs::Reset rs;
  rs.request.env_index = 0;
  rs.request.seed = 1;
  if (!reset.call(rs) || !rs.response.success) throw std::runtime_error("reset failed on " + server);
  rs.request.seed = -1;
  cemsac_msgs::Step st;
  st.request.env_index = 0;
  st.request.action.resize(na);
  long steps = 0;
  int k = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  do {
    for (int i = 0; i < 64; ++i) {
      std::copy_n(&actions[(k++ % kActionTable) * na], na, st.request.action.begin());
      if (!step.call(st) || !st.response.success) throw std::runtime_error("step failed: " + st.response.message);
      ++steps;
      if (st.response.terminated || st.response.truncated) {
        if (!reset.call(rs)) throw std::runtime_error("reset failed");
      }
    }
    elapsed = seconds(t0, Clock::now());
  } while (elapsed < budget);
  return steps / elapsed;
}

double runBatch(const std::string& server, const std::vector<double>& actions, int na, int n, double budget) {
  ros::NodeHandle nh;
  ros::ServiceClient reset = nh.serviceClient<cemsac_msgs::Reset>(server + "/reset", true);
  ros::ServiceClient batch = nh.serviceClient<cemsac_msgs::StepBatch>(server + "/step_batch", true);
  cemsac_msgs::Reset rs;
  for (int i = 0; i < n; ++i) {
    rs.request.env_index = i;
    rs.request.seed = 1 + i;
    if (!reset.call(rs) || !rs.response.success) throw std::runtime_error("reset failed on " + server);
  }
  rs.request.seed = -1;
  cemsac_msgs::StepBatch sb;
  sb.request.actions.resize(static_cast<size_t>(n) * na);
  long steps = 0;
  int k = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  do {
    for (int it = 0; it < 16; ++it) {
      for (int i = 0; i < n; ++i)
        std::copy_n(&actions[(k++ % kActionTable) * na], na, sb.request.actions.begin() + static_cast<size_t>(i) * na);
      if (!batch.call(sb) || !sb.response.success)
        throw std::runtime_error("step_batch failed: " + sb.response.message);
      steps += n;
      for (int i = 0; i < n; ++i) {
        if (sb.response.terminated[i] || sb.response.truncated[i]) {
          rs.request.env_index = i;
          if (!reset.call(rs)) throw std::runtime_error("reset failed");
        }
      }
    }
    elapsed = seconds(t0, Clock::now());
  } while (elapsed < budget);
  return steps / elapsed;
}

// Polls (waitForService logs every wait at INFO level, which would bury the figures).
bool waitForService(const std::string& name, double timeout) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout);
  while (Clock::now() < end) {
    if (ros::service::exists(name, false)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  // a master of our own when none is reachable
  const auto master = cemsac::bench::ensureMaster("bench_env");
  ros::init(argc, argv, "bench_env", ros::init_options::AnonymousName | ros::init_options::NoRosout);
  for (int i = 0; i < 100 && !ros::master::check(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (!ros::master::check()) {
    std::fprintf(stderr, "bench_env: no ROS master at %s\n", std::getenv("ROS_MASTER_URI"));
    return 1;
  }
  ros::NodeHandle nh;
  const std::string server_bin = cemsac::bench::selfDir() + "/env_server";
  std::printf("# bench_env: %d reps x %.1f s per mode, median; MuJoCo %s; %u hardware threads\n", opt.reps, opt.seconds,
              env::mujocoVersionString().c_str(), std::thread::hardware_concurrency());
  std::fflush(stdout);

  // --view: the TF messages the view servers publish reach a subscriber here, as they would rviz
  std::atomic<long> tf_messages{0};
  ros::Subscriber tf_sub;
  ros::AsyncSpinner spinner(1);
  if (opt.view) {
    tf_sub = nh.subscribe<tf2_msgs::TFMessage>("/tf", 1000,
                                               [&tf_messages](const tf2_msgs::TFMessage::ConstPtr&) { ++tf_messages; });
    spinner.start();
  }

  int status = 0;
  for (const std::string& id : opt.tasks) {
    try {
      env::EnvSlot e(env::loadTask(id), env::EnvOptions{}, 1);
      const std::vector<double> actions = randomActions(e, kActionTable, 7);
      const int na = e.actionDim();
      const std::string single = "/bench_env_single_" + std::to_string(getpid());
      const std::string multi = "/bench_env_batch_" + std::to_string(getpid());
      Child s1({server_bin, "__name:=" + single.substr(1), "_env:=" + id, "_num_envs:=1"});
      Child sn({server_bin, "__name:=" + multi.substr(1), "_env:=" + id, "_num_envs:=" + std::to_string(opt.batch)});
      if (!waitForService(single + "/step", 30) || !waitForService(multi + "/step_batch", 30)) {
        throw std::runtime_error("the env_server children did not come up (" + server_bin + ")");
      }
      const std::string viewed = "/bench_env_view_" + std::to_string(getpid());
      const std::string viewed_all = "/bench_env_view_all_" + std::to_string(getpid());
      std::unique_ptr<Child> sv, sa;
      if (opt.view) {
        sv.reset(new Child({server_bin, "__name:=" + viewed.substr(1), "_env:=" + id, "_view_slot:=0"}));
        sa.reset(new Child(
            {server_bin, "__name:=" + viewed_all.substr(1), "_env:=" + id, "_view_slot:=0", "_view_rate:=1000000.0"}));
        if (!waitForService(viewed + "/step", 30) || !waitForService(viewed_all + "/step", 30)) {
          throw std::runtime_error("the viewing env_server children did not come up (" + server_bin + ")");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(500));  // their /tf reaches our subscriber
      }
      std::vector<double> bare, inproc, service, batch, service_view, service_view_all, tf_rate_view, tf_rate_all;
      for (int r = 0; r < opt.reps; ++r) {
        std::vector<int> episodes;
        long steps = 0;
        inproc.push_back(runInProcess(e, actions, opt.seconds, episodes, steps));
        bare.push_back(runBare(e, actions, episodes));
        service.push_back(runService(single, actions, na, opt.seconds));
        batch.push_back(runBatch(multi, actions, na, opt.batch, opt.seconds));
        if (opt.view) {
          long n0 = tf_messages;
          auto t0 = Clock::now();
          service_view.push_back(runService(viewed, actions, na, opt.seconds));
          tf_rate_view.push_back((tf_messages - n0) / seconds(t0, Clock::now()));
          n0 = tf_messages;
          t0 = Clock::now();
          service_view_all.push_back(runService(viewed_all, actions, na, opt.seconds));
          tf_rate_all.push_back((tf_messages - n0) / seconds(t0, Clock::now()));
        }
      }
      const double b = median(bare);
      auto line = [&](const char* mode, double v) {
        std::printf("env_bench task=%s mode=%s steps_per_s=%.0f ratio_to_bare=%.3f\n", id.c_str(), mode, v, v / b);
      };
      line("bare", b);
      line("inprocess", median(inproc));
      line("service", median(service));
      const std::string bname = "batch" + std::to_string(opt.batch);
      line(bname.c_str(), median(batch));
      std::printf("env_bench task=%s %s_over_service=%.2f inprocess_over_bare=%.3f\n", id.c_str(), bname.c_str(),
                  median(batch) / median(service), median(inproc) / b);
      if (opt.view) {
        line("service_view", median(service_view));
        line("service_view_all", median(service_view_all));
        std::printf(
            "env_bench task=%s view_over_service=%.3f view_all_over_service=%.3f tf_per_s_view=%.0f "
            "tf_per_s_view_all=%.0f\n",
            id.c_str(), median(service_view) / median(service), median(service_view_all) / median(service),
            median(tf_rate_view), median(tf_rate_all));
      }
      std::fflush(stdout);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "bench_env: %s: %s\n", id.c_str(), ex.what());
      status = 1;
    }
  }
  ros::shutdown();
  return status;
}
