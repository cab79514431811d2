#include "evaluate_node.hpp"

#include <ros/ros.h>
#include <rosbag/bag.h>

#include <ros/callback_queue.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>

#include <cemsac_msgs/EnvState.h>
#include <cemsac_msgs/EpisodeSummary.h>
#include <cemsac_msgs/RunConfig.h>
#include <cemsac_common/ros_param_source.hpp>

#include "bag_recorder.hpp"
#include "cemsac/algo/trainer.hpp"
#include "checkpoint_file.hpp"
#include "realtime_env.hpp"
#include "ros_env.hpp"

namespace cemsac::node {
namespace {

// Records the env server's topics while the episodes run.
struct TopicRecorder {
  std::mutex mu;
  rosbag::Bag* bag = nullptr;
  size_t states = 0, episodes = 0;
  void onState(const ros::MessageEvent<cemsac_msgs::EnvState const>& e, const std::string& topic) {
    std::lock_guard<std::mutex> l(mu);
    ++states;
    if (bag) bag->write(topic, e.getReceiptTime(), *e.getMessage());
  }
  void onEpisode(const ros::MessageEvent<cemsac_msgs::EpisodeSummary const>& e, const std::string& topic) {
    std::lock_guard<std::mutex> l(mu);
    ++episodes;
    if (bag) bag->write(topic, e.getReceiptTime(), *e.getMessage());
  }
};

// Records each episode's reset seed in the order the episodes start, so that the printed
// returns name their initial states: deploy.launch (drive_env ~seeds) replays the same episodes
// through policy_node. Episodes start in index order (Trainer::runEpisodes), one reset each
// unless the env server vanished and a group was repeated (then the seeds are not printed).
class SeedLogEnv : public ForwardingEnv {
 public:
  explicit SeedLogEnv(algo::Env& inner) : ForwardingEnv(inner) {}
  void reset(int slot, uint64_t seed, double* obs) override {
    inner_.reset(slot, seed, obs);
    seeds.push_back(seed);
  }
  std::vector<uint64_t> seeds;
};

}  // namespace

int runEvaluation(ros::NodeHandle& pnh) {
  common::ParamReader params =
      common::rosParamReader(pnh, "cemsac_evaluate", "`roslaunch cemsac_ros evaluate.launch --ros-args`");
  const std::string checkpoint = params.text("checkpoint", "the .ckpt file beside a run's bag").value_or("");
  const std::string server = params.text("env_server", "the namespace of the env server's services").value_or("/env");
  const std::string expected_env = params.text("env", "the task the env server must serve; \"\": any").value_or("");
  const std::string which =
      params.text("policy", "mean, elite or actor; actor_stochastic, mean_stochastic: sampled actions")
          .value_or("mean");
  const int episodes = static_cast<int>(
      params.integer("episodes", "the number of deterministic episodes, 1..100000", 1, 100000).value_or(10));
  const bool record = params.flag("record", "record the env server's topics in ~bag").value_or(true);
  const double connect_timeout =
      params.real("connect_timeout", "seconds to wait for the env server, 0..86400").value_or(60.0);
  common::checkInRange("connect_timeout", connect_timeout, 0.0, 86400.0, "seconds");
  const bool realtime =
      params.flag("realtime", "step no faster than the task's dt, for watching in rviz").value_or(false);
  std::string bag_path = params.text("bag", "the output bag; \"\": CHECKPOINT_eval_POLICY.bag").value_or("");
  Transport transport = Transport::kAuto;
  if (auto t = params.text("transport",
                           "auto (in-process when the env server is a nodelet in this process, else its services), "
                           "service or in_process")) {
    try {
      transport = parseTransport(*t);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("parameter ~") + e.what());
    }
  }
  // after every read, so that a typo of a key (_checkpiont:=...) is named as one
  params.rejectUnknown();
  if (checkpoint.empty()) {
    throw std::invalid_argument(
        "parameter ~checkpoint is required: the .ckpt file beside a run's bag "
        "(for example checkpoint:=~/.ros/cemsac/RUN.ckpt)");
  }
  const std::string stem = checkpoint.size() > 5 && checkpoint.compare(checkpoint.size() - 5, 5, ".ckpt") == 0
                               ? checkpoint.substr(0, checkpoint.size() - 5)
                               : checkpoint;
  if (bag_path.empty()) bag_path = stem + "_eval_" + which + ".bag";

  {
    std::ifstream probe(checkpoint, std::ios::binary);
    if (!probe)
      throw std::invalid_argument("checkpoint " + checkpoint + " cannot be read: name an existing .ckpt file");
  }
  // verified whole before anything is loaded; the replay log is not needed to replay a policy
  CheckpointReader reader;
  openCheckpoint(checkpoint, reader);
  std::ifstream& is = reader.stream;
  algo::TrainerConfig config = algo::Trainer::peekConfig(is);
  config.policy_only = true;  // no replay buffer (gigabytes for Humanoid): acting needs none

  const std::unique_ptr<ContractEnv> env_ptr =
      connectEnv(server, connect_timeout, expected_env, transport, nullptr, pnh.getNamespace());
  ContractEnv& env = *env_ptr;
  if (!expected_env.empty() && expected_env != env.spec().env_id) {
    throw std::invalid_argument("parameter ~env is " + expected_env + " but the env server at " + server + " serves " +
                                env.spec().env_id);
  }
  RealTimeEnv paced(env);
  SeedLogEnv seed_log(realtime ? static_cast<algo::Env&>(paced) : env);
  auto trainer = algo::makeTrainer(config, seed_log);
  trainer->load(is);  // refuses a checkpoint of another task, with the reason
  reader.finish();
  const algo::Trainer::PolicyFn policy = trainer->evaluationPolicy(which);

  // record what the env server publishes during the episodes
  rosbag::Bag bag;
  TopicRecorder rec;
  if (record) {
    makeParentDirectories(bag_path);
    bag.open(bag_path, rosbag::bagmode::Write);
    rec.bag = &bag;
    // the bag names its task and run, so that state_view and render_bag replay it on their own
    // (not /cemsac/config: the analysis tools would take the bag for a run)
    cemsac_msgs::RunConfig rc;
    rc.header.stamp = ros::Time::now();
    rc.run_id = reader.header.run_id;
    rc.env_id = env.spec().env_id;
    rc.algo = toString(config.algo);
    rc.profile = toString(config.profile);
    rc.seed = config.seed;
    rc.budget = static_cast<uint64_t>(config.budget);
    rc.contact_forces = env.spec().contact_forces;
    bag.write("/cemsac/evaluated_run", rc.header.stamp, rc);
  }
  // a queue of its own: as a nodelet, the manager's spinner serves the global one
  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  const std::string state_topic = server + "/state", episode_topic = server + "/episode";
  ros::Subscriber s1 = nh.subscribe<cemsac_msgs::EnvState>(
      state_topic, 10000,
      [&rec, state_topic](const ros::MessageEvent<cemsac_msgs::EnvState const>& e) { rec.onState(e, state_topic); });
  ros::Subscriber s2 = nh.subscribe<cemsac_msgs::EpisodeSummary>(
      episode_topic, 1000, [&rec, episode_topic](const ros::MessageEvent<cemsac_msgs::EpisodeSummary const>& e) {
        rec.onEpisode(e, episode_topic);
      });
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();
  // a late subscription loses the first messages: wait until both are connected
  const ros::WallTime connect_end = ros::WallTime::now() + ros::WallDuration(10);
  while ((s1.getNumPublishers() == 0 || s2.getNumPublishers() == 0) && ros::WallTime::now() < connect_end) {
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.3).sleep();

  const bool stochastic = which.find("_stochastic") != std::string::npos;
  std::printf("evaluating the %s policy of %s (%s on %s, generation %ld, %ld steps) for %d %s episodes\n",
              which.c_str(), reader.header.run_id.c_str(), toString(config.algo), env.spec().env_id.c_str(),
              static_cast<long>(trainer->generation()), static_cast<long>(trainer->totalSteps()), episodes,
              stochastic ? "stochastic" : "deterministic");
  const auto results = trainer->evaluatePolicy(policy, episodes);
  size_t steps = 0;
  double sum = 0, sq = 0;
  const bool seeds_known = seed_log.seeds.size() == results.size();
  for (size_t i = 0; i < results.size(); ++i) {
    if (seeds_known) {
      std::printf("episode %zu: return %.3f, length %d, seed %llu\n", i, results[i].first, results[i].second,
                  static_cast<unsigned long long>(seed_log.seeds[i]));
    } else {
      std::printf("episode %zu: return %.3f, length %d\n", i, results[i].first, results[i].second);
    }
    steps += results[i].second;
    sum += results[i].first;
  }
  const double mean = sum / results.size();
  for (const auto& r : results) sq += (r.first - mean) * (r.first - mean);
  std::printf("mean return %.3f +- %.3f over %zu episodes\n", mean, std::sqrt(sq / results.size()), results.size());

  // every message of the episodes is in before the bag closes
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10);
  for (;;) {
    {
      std::lock_guard<std::mutex> l(rec.mu);
      if (rec.states >= steps && rec.episodes >= results.size()) break;
    }
    if (ros::WallTime::now() > end) {
      ROS_WARN("cemsac_evaluate: received %zu of %zu state messages; the bag may miss some", rec.states, steps);
      break;
    }
    ros::WallDuration(0.05).sleep();
  }
  spinner.stop();
  if (record) {
    std::lock_guard<std::mutex> l(rec.mu);
    bag.close();
    std::printf("bag: %s (%zu states, %zu episodes)\n", bag_path.c_str(), rec.states, rec.episodes);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace cemsac::node
