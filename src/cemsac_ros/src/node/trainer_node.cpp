#include "trainer_node.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include <cemsac_msgs/EpisodeSummary.h>
#include <cemsac_msgs/Fitness.h>
#include <cemsac_msgs/LearningCurve.h>
#include <cemsac_msgs/RunConfig.h>
#include <cemsac_msgs/RunEnd.h>
#include <cemsac_msgs/TrainerStatus.h>
#include <cemsac_common/ros_param_source.hpp>

#include "cemsac/nn/gemm/backend.hpp"
#include "cemsac/util/blas.hpp"
#include "cemsac/util/checksum.hpp"
#include "cemsac/util/cpu.hpp"
#include "checkpoint_file.hpp"
#include "param_loader.hpp"
#include "run_files.hpp"

namespace cemsac::node {

// --- options ------------------------------------------------------------------------------------

NodeOptions NodeOptions::read(common::ParamReader& params) {
  NodeOptions o;
  o.env = params.text("env", "the task the env server must serve; \"\": whatever it serves").value_or(o.env);
  o.env_server = params.text("env_server", "the namespace of the env server's services").value_or(o.env_server);
  if (auto t = params.text("transport",
                           "auto (in-process when the env server is a nodelet in this process, else its services), "
                           "service or in_process")) {
    try {
      o.transport = parseTransport(*t);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("parameter ~") + e.what());
    }
  }
  o.bag = params.text("bag", "the run bag's path; \"\": ~/.ros/cemsac/ENV_ALGO_sSEED_TIME.bag").value_or(o.bag);
  o.record = params.flag("record", "write the run bag").value_or(o.record);
  o.resume = params.flag("resume", "continue from the checkpoint of ~bag, or of the newest run of env, algo and seed")
                 .value_or(o.resume);
  o.overwrite = params
                    .flag("overwrite",
                          "a fresh run (resume false) may replace an earlier run's bag, checkpoint and replay log "
                          "at its paths")
                    .value_or(o.overwrite);
  o.checkpoint =
      params.text("checkpoint", "the checkpoint's path; \"\": the bag's path with .ckpt").value_or(o.checkpoint);
  if (auto p = params.real("status_period", "seconds between /cemsac/status messages")) {
    o.status_period = common::checkAbove("status_period", *p, 0.0, "seconds");
  }
  o.keep_checkpoint_every = params
                                .integer("keep_checkpoint_every",
                                         "keep the checkpoint at every multiple of this many counted steps in "
                                         "RUN.policies/; 0 = none",
                                         0, int64_t{1} << 40)
                                .value_or(o.keep_checkpoint_every);
  if (o.env_server.empty() || o.env_server[0] != '/') o.env_server = "/" + o.env_server;
  return o;
}

namespace {
// MemAvailable of /proc/meminfo in bytes; 0 when unknown
double availableMemory() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (f >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  return 0;
}

std::string gigabytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f GB", bytes / 1e9);
  return buf;
}
}  // namespace

// --- node -----------------------------------------------------------------------------------------

TrainerNode::TrainerNode(const ros::NodeHandle& pnh, const std::atomic<bool>* stop)
    : pnh_(pnh), nh_("cemsac"), stop_(stop) {}

void TrainerNode::setUp() {
  // one reader for the node's options and the configuration: it knows every key the node reads
  common::ParamReader params = common::rosParamReader(
      pnh_, "cemsac_trainer",
      "`rosrun cemsac_ros cemsac_trainer --print-defaults` and `roslaunch cemsac_ros train.launch --ros-args`");
  options_ = NodeOptions::read(params);
  config_ = loadTrainerConfig(params);
  params.rejectUnknown();
  // the arithmetic every update rests on: refuse to train on a BLAS that computes wrong results
  const std::string blas_problem = util::blas::selfCheck();
  if (!blas_problem.empty()) throw std::runtime_error(blas_problem);
  // the start-up wait for the env server is env_timeout, as every later wait
  env_ = connectEnv(options_.env_server, config_.env_timeout, options_.env, options_.transport, stop_,
                    pnh_.getNamespace());
  if (!options_.env.empty() && options_.env != env_->spec().env_id) {
    throw std::invalid_argument("parameter ~env is " + options_.env + " but the env server at " + options_.env_server +
                                " serves " + env_->spec().env_id + ": start the server with the same task");
  }
  checkMemory();
  trainer_ = algo::makeTrainer(config_, *env_);
  trainer_->setObserver(this);
  trainer_->setStopFlag(stop_);

  fitness_pub_ = nh_.advertise<cemsac_msgs::Fitness>("fitness", 100);
  curve_pub_ = nh_.advertise<cemsac_msgs::LearningCurve>("learning_curve", 100, true);
  status_pub_ = nh_.advertise<cemsac_msgs::TrainerStatus>("status", 10, true);
  episode_pub_ = nh_.advertise<cemsac_msgs::EpisodeSummary>("episode", 100);
  config_pub_ = nh_.advertise<cemsac_msgs::RunConfig>("config", 1, true);
}

void TrainerNode::checkMemory() const {
  // refused here, naming the figures, rather than as a std::bad_alloc naming nothing later
  const algo::TrainerConfig::MemoryEstimate need = config_.estimateMemory(env_->spec().obs_dim, env_->spec().act_dim);
  const double available = availableMemory();
  if (available > 0 && need.total() > available) {
    throw std::invalid_argument("this configuration needs about " + gigabytes(need.total()) + " of memory on " +
                                env_->spec().env_id + " (the replay buffer " + gigabytes(need.replay) +
                                " for replay_capacity " + std::to_string(config_.replay_capacity) + ", the networks " +
                                gigabytes(need.networks) +
                                " for hidden, population and batch_size) but the machine has " + gigabytes(available) +
                                " available: lower replay_capacity, hidden or population, or free memory");
  }
}

void TrainerNode::startFresh() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string& id = env_->spec().env_id;
  run_id_ = id + "_" + config_.algo + "_s" + std::to_string(config_.seed) + "_" + stamp;
  bag_path_ = options_.bag.empty() ? defaultRunDir() + "/" + run_id_ + ".bag" : options_.bag;
  checkpoint_path_ = options_.checkpoint.empty() ? checkpointBeside(bag_path_) : options_.checkpoint;
  makeParentDirectories(checkpoint_path_);
  makeParentDirectories(bag_path_);  // the lock file sits beside the bag, recorded or not
  lock_ = std::make_unique<RunLock>(lockBeside(bag_path_), "the run " + bag_path_);
  // a run's files are never destroyed implicitly: an earlier run at these paths is continued
  // or replaced only when asked
  const std::vector<std::string> earlier = existingRunFiles(bag_path_, options_.record, checkpoint_path_);
  if (!earlier.empty() && !options_.overwrite) {
    std::string list;
    for (const auto& f : earlier) list += (list.empty() ? "" : ", ") + f;
    throw std::invalid_argument("an earlier run's files are at this run's paths (" + list +
                                "): resume:=true continues that run, overwrite:=true replaces it, or give this run "
                                "another bag:=");
  }
  // an earlier run's kept policies would mix with this run's
  for (const auto& f : keptCheckpoints(checkpoint_path_)) std::remove(f.c_str());
  next_keep_ = options_.keep_checkpoint_every;
  attachReplayLog();
  if (options_.record) bag_.emplace(bag_path_);
  publishConfig();
  if (bag_) bag_->commit();
}

void TrainerNode::attachReplayLog() {
  // the replay buffer lives in an append-only log beside the checkpoint (RUN.replay), so that a
  // checkpoint writes only the transitions added since the previous one. Attached on resume
  // even when checkpoint_replay is now off: a checkpoint that names a log restores its buffer.
  if (!config_.checkpoint_replay && !options_.resume) return;
  const uint64_t id = util::io::crc32c(0, run_id_.data(), run_id_.size()) |
                      (static_cast<uint64_t>(util::io::crc32c(0x5eed, run_id_.data(), run_id_.size())) << 32);
  trainer_->attachReplayLog(std::make_unique<rl::ReplayLog>(replayLogBeside(checkpoint_path_), id));
}

void TrainerNode::resumeRun() {
  // the named run is locked before anything of it is read: another trainer may be writing it
  if (!options_.bag.empty()) {
    lock_ = std::make_unique<RunLock>(lockBeside(options_.bag), "the run " + options_.bag);
  }
  // which checkpoint: the named one, the one of the named bag, or the newest of this env/algo/seed
  const std::string path =
      findResumeCheckpoint(options_.checkpoint, options_.bag, defaultRunDir(),
                           env_->spec().env_id + "_" + config_.algo + "_s" + std::to_string(config_.seed) + "_");
  // verified whole (length and checksum) before anything is loaded
  CheckpointReader reader;
  openCheckpoint(path, reader);
  const CheckpointHeader& header = reader.header;
  run_id_ = header.run_id;
  bag_path_ = options_.bag.empty() ? header.bag_path : options_.bag;
  checkpoint_path_ = path;
  if (!lock_) {
    lock_ = std::make_unique<RunLock>(lockBeside(bag_path_), "the run " + bag_path_);
  }
  attachReplayLog();
  trainer_->load(reader.stream);
  reader.finish();
  if (options_.keep_checkpoint_every > 0) {
    next_keep_ = (trainer_->totalSteps() / options_.keep_checkpoint_every + 1) * options_.keep_checkpoint_every;
  }
  ROS_INFO("cemsac_trainer: resuming %s from %s at generation %ld, %ld steps", run_id_.c_str(), path.c_str(),
           static_cast<long>(trainer_->generation()), static_cast<long>(trainer_->totalSteps()));
  if (options_.record) {
    BagRecorder::Expected expected{run_id_, {}};
    for (const auto& c : trainer_->curve()) expected.curve_steps.push_back(c.total_steps);
    bag_.emplace(BagRecorder::resume(bag_path_, header.bag_stamp, expected));
  }
  publishConfig();
  if (bag_) {
    // the copied bag already starts with the config; mark where this session began
    bag_->discardPending();
  }
}

void TrainerNode::publishConfig() {
  cemsac_msgs::RunConfig m;
  m.header.stamp = ros::Time::now();
  m.run_id = run_id_;
  m.env_id = env_->spec().env_id;
  m.algo = config_.algo;
  m.profile = toString(config_.profile);
  m.seed = config_.seed;
  m.budget = config_.budget;
  m.contact_forces = env_->spec().contact_forces;
  for (const auto& [k, v] : config_.entries()) {
    m.keys.push_back(k);
    m.values.push_back(v);
  }
  // what this machine made of the configuration: the env server's slots, and the GEMM backend
  // `auto` resolved to with the CPU that decided it (same-seed runs are bit-identical only on
  // the same resolved backend)
  const nn::GemmConfig used = nn::resolve(config_.gemmConfig());
  const std::vector<std::pair<std::string, std::string>> resolved = {
      {"env_slots", std::to_string(env_->spec().num_slots)},       {"gemm_backend_resolved", used.backend},
      {"cpu_family", std::to_string(util::cpu().family)},          {"avx512f", util::cpu().avx512f ? "true" : "false"},
      {"avx512_bf16", util::cpu().avx512_bf16 ? "true" : "false"}, {"onednn_isa", util::cpu().onednn_isa}};
  m.yaml = config_.yaml() + "env_id: " + m.env_id + "\ncontact_forces: " + m.contact_forces + "\n";
  for (const auto& [k, v] : resolved) {
    m.keys.push_back(k);
    m.values.push_back(v);
    m.yaml += k + ": " + v + "\n";
  }
  config_pub_.publish(m);
  if (bag_) bag_->add("/cemsac/config", m.header.stamp, m);
  ROS_INFO(
      "cemsac_trainer: %s on %s (%s profile, seed %ld, budget %ld steps, %d env slot(s), contact_forces=%s, "
      "env transport %s)\n"
      "  bag: %s\n  checkpoint: %s",
      config_.algo.c_str(), m.env_id.c_str(), toString(config_.profile), static_cast<long>(config_.seed),
      static_cast<long>(config_.budget), env_->spec().num_slots, m.contact_forces.c_str(), env_->transport(),
      bag_ ? bag_path_.c_str() : "(not recording)", checkpoint_path_.c_str());
}

void TrainerNode::onFitness(const algo::FitnessEvent& e) {
  cemsac_msgs::Fitness m;
  m.header.stamp = ros::Time::now();
  m.generation = static_cast<uint32_t>(e.generation);
  m.index = e.index;
  m.origin = e.origin;
  m.fitness = e.fitness;
  m.episode_length = e.episode_length;
  m.total_steps = e.total_steps;
  fitness_pub_.publish(m);
  if (bag_) bag_->add("/cemsac/fitness", m.header.stamp, m);
}

void TrainerNode::onEpisode(const algo::EpisodeEvent& e) {
  cemsac_msgs::EpisodeSummary m;
  m.header.stamp = ros::Time::now();
  m.env_index = e.slot;
  m.episode = static_cast<uint32_t>(e.episode);
  m.return_ = e.ret;
  m.length = e.length;
  m.terminated = e.terminated;
  m.truncated = e.truncated;
  m.reason = e.reason;
  m.kind = e.kind;
  episode_pub_.publish(m);
  if (bag_) bag_->add("/cemsac/episode", m.header.stamp, m);
  publishStatus(phase_, false);
}

void TrainerNode::onCurve(const algo::CurvePoint& c) {
  cemsac_msgs::LearningCurve m;
  m.header.stamp = ros::Time::now();
  m.total_steps = c.total_steps;
  m.generation = static_cast<uint32_t>(c.generation);
  m.wall_time = c.wall_time;
  m.return_mean = c.return_mean;
  m.return_std = c.return_std;
  m.return_min = c.return_min;
  m.return_max = c.return_max;
  m.num_episodes = c.num_episodes;
  m.best_fitness = c.best_fitness;
  m.cem_std_mean = c.cem_std_mean;
  m.critic_loss = c.updates.critic_loss;
  m.actor_loss = c.updates.actor_loss;
  m.alpha = c.updates.alpha;
  m.entropy = c.updates.entropy;
  curve_pub_.publish(m);
  if (bag_) bag_->add("/cemsac/learning_curve", m.header.stamp, m);
}

void TrainerNode::onProgress(const algo::Progress& p) {
  phase_ = p.phase;
  publishStatus(p.phase, false);
}

void TrainerNode::onWarning(const std::string& w) { ROS_WARN("cemsac_trainer: %s", w.c_str()); }

void TrainerNode::publishStatus(const std::string& phase, bool force) {
  const ros::WallTime now = ros::WallTime::now();
  const double dt = (now - last_status_).toSec();
  if (!force && dt < options_.status_period) return;
  if (dt > 0 && !last_status_.isZero()) {
    // an exponential average over the recent windows
    const double sps = (trainer_->totalSteps() - last_status_steps_) / dt;
    const double ups = (trainer_->updates() - last_status_updates_) / dt;
    steps_per_second_ = steps_per_second_ > 0 ? 0.7 * steps_per_second_ + 0.3 * sps : sps;
    updates_per_second_ = updates_per_second_ > 0 ? 0.7 * updates_per_second_ + 0.3 * ups : ups;
  }
  last_status_ = now;
  last_status_steps_ = trainer_->totalSteps();
  last_status_updates_ = trainer_->updates();
  cemsac_msgs::TrainerStatus m;
  m.header.stamp = ros::Time::now();
  m.algo = config_.algo;
  m.env_id = env_->spec().env_id;
  m.generation = static_cast<uint32_t>(trainer_->generation());
  m.total_steps = trainer_->totalSteps();
  m.budget = config_.budget;
  m.steps_per_second = steps_per_second_;
  m.updates_per_second = updates_per_second_;
  const int64_t left = std::max<int64_t>(0, config_.budget - trainer_->totalSteps());
  m.eta_seconds = steps_per_second_ > 0 ? left / steps_per_second_ : std::numeric_limits<double>::quiet_NaN();
  m.phase = phase;
  char line[256];
  std::snprintf(line, sizeof(line), "%s %s: %ld/%ld steps (%.1f%%), %.0f steps/s, %.0f updates/s, ETA %s, %s",
                m.algo.c_str(), m.env_id.c_str(), static_cast<long>(m.total_steps), static_cast<long>(m.budget),
                100.0 * m.total_steps / std::max<double>(1, m.budget), m.steps_per_second, m.updates_per_second,
                std::isfinite(m.eta_seconds) ? (std::to_string(static_cast<long>(m.eta_seconds)) + " s").c_str() : "?",
                phase.c_str());
  m.summary = line;
  status_pub_.publish(m);
  if (bag_) bag_->add("/cemsac/status", m.header.stamp, m);
}

void TrainerNode::saveCheckpoint(const ros::Time& stamp) {
  CheckpointHeader header;
  header.run_id = run_id_;
  header.bag_path = bag_path_;
  header.bag_stamp = stamp;
  header.has_spec = true;  // the checkpoint is a deployable policy on its own (policy_node)
  header.spec = env_->spec();
  writeCheckpoint(checkpoint_path_, header, [&](std::ostream& os) { trainer_->save(os); });
}

void TrainerNode::keepCheckpointIfDue() {
  const int64_t every = options_.keep_checkpoint_every, steps = trainer_->totalSteps();
  if (every <= 0 || steps < next_keep_) return;
  next_keep_ = (steps / every + 1) * every;
  try {
    keepCheckpoint(checkpoint_path_, steps);
  } catch (const std::exception& e) {
    // a kept checkpoint is for looking back; the run and its own checkpoint go on without it
    ROS_WARN("cemsac_trainer: %s; the run goes on", e.what());
  }
}

void TrainerNode::finish(bool finished, const std::string& reason) {
  if (!bag_) return;
  cemsac_msgs::RunEnd m;
  m.header.stamp = ros::Time::now();
  m.finished = finished;
  m.reason = reason;
  m.total_steps = trainer_ ? trainer_->totalSteps() : 0;
  m.generation = trainer_ ? static_cast<uint32_t>(trainer_->generation()) : 0;
  m.wall_time = trainer_ ? trainer_->wallTime() : 0;
  bag_->add("/cemsac/run_end", m.header.stamp, m);
  bag_->commit();
}

void TrainerNode::printCurve() const {
  std::ostringstream os;
  os << "learning curve of " << run_id_ << " (mean-policy return over " << config_.eval_episodes
     << " deterministic episodes):\n";
  os << "  total_steps  generation   return_mean  return_std\n";
  char line[128];
  for (const auto& c : trainer_->curve()) {
    std::snprintf(line, sizeof(line), "  %11ld  %10ld  %12.2f  %10.2f\n", static_cast<long>(c.total_steps),
                  static_cast<long>(c.generation), c.return_mean, c.return_std);
    os << line;
  }
  if (bag_) os << "bag: " << bag_path_ << "\n";
  os << "checkpoint: " << checkpoint_path_ << "\n";
  std::printf("%s", os.str().c_str());
  std::fflush(stdout);
}

int TrainerNode::run() {
  try {
    setUp();
    if (options_.resume) {
      resumeRun();
    } else {
      startFresh();
    }
  } catch (const algo::Interrupted& e) {
    // SIGINT/SIGTERM while waiting for the env server: nothing was written yet
    ROS_INFO("cemsac_trainer: %s; the run did not start and wrote nothing", e.what());
    return 0;
  } catch (const std::exception& e) {
    ROS_FATAL("cemsac_trainer: %s", e.what());
    return 1;
  }
  try {
    while (!trainer_->done()) {
      if (stop_->load()) throw algo::Interrupted("stopped before the next generation");
      const algo::GenerationStats s = trainer_->runGeneration();
      const ros::Time stamp = ros::Time::now();
      publishStatus(phase_, true);
      if (bag_) bag_->commit();
      saveCheckpoint(stamp);
      keepCheckpointIfDue();
      ROS_INFO("cemsac_trainer: %s state_crc=%08x", s.summary.c_str(), trainer_->stateChecksum());
    }
    finish(true, "budget_reached");
    ROS_INFO("cemsac_trainer: budget reached: %ld steps in %ld generations, %.0f s",
             static_cast<long>(trainer_->totalSteps()), static_cast<long>(trainer_->generation()),
             trainer_->wallTime());
    printCurve();
    return 0;
  } catch (const algo::Interrupted&) {
    // the generation in progress is abandoned: resume repeats it from the last checkpoint
    if (bag_) bag_->discardPending();
    finish(false, "interrupted");
    if (std::ifstream(checkpoint_path_).good()) {
      ROS_INFO(
          "cemsac_trainer: interrupted at %ld steps; the checkpoint of generation %ld is %s (resume:=true continues)",
          static_cast<long>(trainer_->totalSteps()), static_cast<long>(trainer_->generation()),
          checkpoint_path_.c_str());
    } else {
      ROS_INFO(
          "cemsac_trainer: interrupted at %ld steps, before the first generation ended: no checkpoint was written, "
          "so there is nothing to resume (start the run again, with overwrite:=true to reuse its bag:=)",
          static_cast<long>(trainer_->totalSteps()));
    }
    printCurve();
    return 0;
  } catch (const std::exception& e) {
    if (bag_) bag_->discardPending();
    try {
      finish(false, std::string("error: ") + e.what());
    } catch (const std::exception&) {
    }
    ROS_FATAL("cemsac_trainer: %s", e.what());
    return 1;
  }
}

}  // namespace cemsac::node
