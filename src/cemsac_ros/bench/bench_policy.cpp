// bench_policy: how fast a trained policy answers as a node (policy_node, docs/deploy.md).
//
//   rosrun cemsac_ros bench_policy [--envs Hopper-v3,Humanoid-v3] [--n 20000] [--algo cem_sac]
//
// For each task: a checkpoint of the algorithm's default network (reference_code profile; the
// weights do not change the cost) written as the trainer writes one, then
//   in_process          CheckpointPolicy::act, the forward pass that ~act and ~action compute,
//                       timed one action at a time on random observations;
//   service_round_trip  a persistent ~act client against a policy_node process, per call;
//   topic_round_trip    one Observation published, its Action received (matched by header.stamp:
//                       every ROS 1 publisher renumbers header.seq), per pair;
//   topic_throughput    n Observations published back to back; Actions received per second.
// One line each: policy_bench task=... path=... n=... median_us=... p99_us=... mean_us=... and the
// CPU label. Then the goals for Humanoid-v3 (an action under 0.2 ms in-process, a round
// trip under 1 ms), met or not. Starts a ROS master of its own when none runs.
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <cemsac_msgs/Act.h>
#include <cemsac_msgs/Action.h>
#include <cemsac_msgs/Observation.h>
#include <cemsac_common/bench_support.hpp>

#include "../src/node/checkpoint_file.hpp"
#include "../src/node/policy_node.hpp"
#include "cemsac/algo/trainer.hpp"
#include "cemsac/env/mujoco_env.hpp"
#include "cemsac/util/cpu.hpp"

namespace {

using namespace cemsac;
using Clock = std::chrono::steady_clock;

struct Stats {
  double median_us = 0, p99_us = 0, mean_us = 0;
};

Stats stats(std::vector<double> s) {
  Stats r;
  if (s.empty()) return r;
  std::sort(s.begin(), s.end());
  double sum = 0;
  for (double v : s) sum += v;
  r.median_us = 1e6 * s[s.size() / 2];
  r.p99_us = 1e6 * s[std::min(s.size() - 1, s.size() * 99 / 100)];
  r.mean_us = 1e6 * sum / s.size();
  return r;
}

void printLine(const std::string& task, const char* path, size_t n, const Stats& s) {
  std::printf("policy_bench task=%s path=%s n=%zu median_us=%.1f p99_us=%.1f mean_us=%.1f %s\n", task.c_str(), path, n,
              s.median_us, s.p99_us, s.mean_us, util::cpuLabel().c_str());
  std::fflush(stdout);
}

std::vector<std::vector<double>> randomObservations(int dim, size_t count, uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<double>> out(count, std::vector<double>(static_cast<size_t>(dim)));
  for (auto& o : out)
    for (auto& v : o) v = rng.normal();
  return out;
}

// A checkpoint of config's untrained networks on task, with the task's spec, at path.
void writeBenchCheckpoint(const std::string& task, const std::string& algo, const std::string& path) {
  algo::MujocoEnv env(task, 1, env::ContactForces::kBenchmark, 1);
  algo::TrainerConfig c = algo::TrainerConfig::defaults(algo, "reference_code");
  c.replay_capacity = 1000;  // the file holds no buffer; keep the writer small
  c.checkpoint_replay = false;
  auto trainer = algo::makeTrainer(c, env);
  node::CheckpointHeader h;
  h.run_id = "bench_policy_" + task;
  h.has_spec = true;
  h.spec = env.spec();
  node::writeCheckpoint(path, h, [&](std::ostream& os) { trainer->save(os); });
}

struct Goals {
  double in_process_us = -1, round_trip_us = -1;
};

Goals benchTask(const std::string& task, const std::string& algo, size_t n, int index) {
  Goals g;
  const std::string ckpt = "/tmp/bench_policy_" + std::to_string(getpid()) + "_" + task + ".ckpt";
  writeBenchCheckpoint(task, algo, ckpt);
  node::CheckpointPolicy policy(ckpt, "", nullptr);
  const int obs_dim = policy.spec().obs_dim, act_dim = policy.spec().act_dim;
  const auto obs = randomObservations(obs_dim, 1024, 7);
  std::vector<double> action(static_cast<size_t>(act_dim));
  for (size_t i = 0; i < 1000; ++i) policy.act(obs[i % obs.size()].data(), action.data());  // warm
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    policy.act(obs[i % obs.size()].data(), action.data());
    t[i] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const Stats in_process = stats(t);
  g.in_process_us = in_process.median_us;
  std::printf("# %s: %s policy '%s', %d observations, %d actions\n", task.c_str(), algo.c_str(), policy.which().c_str(),
              obs_dim, act_dim);
  printLine(task, "in_process", n, in_process);

  // policy_node as its own process, as deploy.launch runs it
  const std::string name = "bench_policy_node_" + std::to_string(index);
  bench::Child child({bench::selfDir() + "/policy_node", "__name:=" + name, "_checkpoint:=" + ckpt, "_report_every:=0",
                      "_queue_size:=10000"});
  const std::string act_name = "/" + name + "/act";
  if (!ros::service::waitForService(act_name, ros::Duration(60))) {
    std::printf("# %s: policy_node did not start within 60 s: the ROS paths are skipped\n", task.c_str());
    std::remove(ckpt.c_str());
    return g;
  }
  ros::NodeHandle nh;
  ros::ServiceClient client = nh.serviceClient<cemsac_msgs::Act>(act_name, true);
  cemsac_msgs::Act srv;
  const size_t n_ros = std::max<size_t>(n / 4, 100);
  for (size_t i = 0; i < 200; ++i) {  // warm
    srv.request.observation = obs[i % obs.size()];
    client.call(srv);
  }
  t.assign(n_ros, 0.0);
  for (size_t i = 0; i < n_ros; ++i) {
    srv.request.observation = obs[i % obs.size()];
    const auto t0 = Clock::now();
    if (!client.call(srv) || !srv.response.success) {
      std::printf("# %s: ~act failed at call %zu\n", task.c_str(), i);
      break;
    }
    t[i] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const Stats service = stats(t);
  printLine(task, "service_round_trip", n_ros, service);

  // topics: one observation, its action back
  std::mutex mu;
  std::condition_variable cv;
  ros::Time last_stamp;
  size_t received = 0;
  Clock::time_point last_time;
  ros::CallbackQueue queue;
  ros::NodeHandle tnh;
  tnh.setCallbackQueue(&queue);
  ros::Subscriber sub = tnh.subscribe<cemsac_msgs::Action>(
      "/" + name + "/action", 10000,
      [&](const cemsac_msgs::Action::ConstPtr& a) {
        std::lock_guard<std::mutex> l(mu);
        last_stamp = a->header.stamp;
        ++received;
        last_time = Clock::now();
        cv.notify_all();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Publisher pub = tnh.advertise<cemsac_msgs::Observation>("/" + name + "/observation", 10000);
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();
  const auto connect_end = Clock::now() + std::chrono::seconds(20);
  while ((pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) && Clock::now() < connect_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  cemsac_msgs::Observation m;
  ros::Time previous;
  auto next_stamp = [&] {  // one stamp per observation, strictly increasing
    ros::Time t = ros::Time::now();
    if (t <= previous) t = previous + ros::Duration(0, 1);
    return previous = t;
  };
  auto round_trip = [&](const std::vector<double>& o) {
    const ros::Time stamp = next_stamp();
    m.header.stamp = stamp;
    m.observation = o;
    std::unique_lock<std::mutex> l(mu);
    pub.publish(m);
    return cv.wait_for(l, std::chrono::seconds(5), [&] { return last_stamp == stamp; });
  };
  for (size_t i = 0; i < 200; ++i) {  // warm
    if (!round_trip(obs[i % obs.size()])) {
      std::printf("# %s: no action on the topic within 5 s: the topic paths are skipped\n", task.c_str());
      std::remove(ckpt.c_str());
      return g;
    }
  }
  t.assign(n_ros, 0.0);
  for (size_t i = 0; i < n_ros; ++i) {
    const auto t0 = Clock::now();
    if (!round_trip(obs[i % obs.size()])) {
      std::printf("# %s: no action for observation %zu within 5 s\n", task.c_str(), i);
      break;
    }
    t[i] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const Stats topic = stats(t);
  printLine(task, "topic_round_trip", n_ros, topic);
  g.round_trip_us = std::max(service.median_us, topic.median_us);

  // throughput: every observation published back to back (the node's queue holds them all)
  {
    std::lock_guard<std::mutex> l(mu);
    received = 0;
  }
  const auto t0 = Clock::now();
  for (size_t i = 0; i < n_ros; ++i) {
    m.header.stamp = next_stamp();
    m.observation = obs[i % obs.size()];
    pub.publish(m);
  }
  {
    std::unique_lock<std::mutex> l(mu);
    size_t seen = received;
    // until all arrived, or a second passes without one
    while (received < n_ros) {
      if (!cv.wait_for(l, std::chrono::seconds(1), [&] { return received != seen; })) break;
      seen = received;
    }
    const double wall = std::chrono::duration<double>(last_time - t0).count();
    std::printf("policy_bench task=%s path=topic_throughput sent=%zu received=%zu actions_per_s=%.0f %s\n",
                task.c_str(), n_ros, received, wall > 0 ? received / wall : 0.0, util::cpuLabel().c_str());
  }
  spinner.stop();
  std::remove(ckpt.c_str());
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> envs = {"Hopper-v3", "Humanoid-v3"};
  std::string algo = "cem_sac";
  size_t n = 20000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_policy: %s needs a value\n", a.c_str());
      return 1;
    }
    const std::string v = argv[++i];
    if (a == "--envs") {
      envs.clear();
      for (size_t s = 0, e; s <= v.size(); s = e + 1) {
        e = v.find(',', s);
        if (e == std::string::npos) e = v.size();
        if (e > s) envs.push_back(v.substr(s, e - s));
      }
    } else if (a == "--n") {
      n = std::max<long>(100, std::atol(v.c_str()));
    } else if (a == "--algo") {
      algo = v;
    } else {
      std::fprintf(stderr, "bench_policy: unknown option %s (--envs, --n, --algo)\n", a.c_str());
      return 1;
    }
  }
  const auto master = cemsac::bench::ensureMaster("bench_policy");
  ros::init(argc, argv, "bench_policy", ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
  ros::start();
  std::printf("# bench_policy on %s; nothing else should run (a sweep or a build changes the figures)\n",
              cemsac::util::cpuDescription().c_str());
  try {
    int index = 0;
    for (const auto& task : envs) {
      const Goals g = benchTask(task, algo, n, index++);
      if (task == "Humanoid-v3") {
        std::printf(
            "goal task=Humanoid-v3 in_process_median_us=%.1f (< 200: %s) round_trip_median_us=%.1f (< 1000: %s)\n",
            g.in_process_us, g.in_process_us >= 0 && g.in_process_us < 200 ? "met" : "NOT met", g.round_trip_us,
            g.round_trip_us >= 0 && g.round_trip_us < 1000 ? "met" : "NOT met");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_policy: %s\n", e.what());
    ros::shutdown();
    return 1;
  }
  ros::shutdown();
  return 0;
}
