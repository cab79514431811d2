// cemsac_trainer: runs a trainer (CEM-SAC or a baseline) against an env server, publishes its
// progress on /cemsac/{fitness,learning_curve,status,episode,config}, records the run bag, writes
// a checkpoint after every generation, and resumes from one (resume:=true).
//
// Exit codes: 0 when the budget is reached or the run was stopped with SIGINT (bag closed,
// checkpoint of the last completed generation on disk); 1 on an error the user must fix (bad
// parameter, missing env server, env server gone for longer than env_timeout), with a message.
#pragma once

#include <ros/ros.h>

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include <cemsac_common/param_reader.hpp>

#include "bag_recorder.hpp"
#include "cemsac/algo/trainer.hpp"
#include "ros_env.hpp"
#include "run_files.hpp"

namespace cemsac::node {

// Node-level parameters (the hyperparameters are in algo::TrainerConfig).
struct NodeOptions {
  std::string env;                         // ~env: expected task id ("" = whatever the server serves)
  std::string env_server = "/env";         // ~env_server: namespace of the env server's services
  Transport transport = Transport::kAuto;  // ~transport: auto, service or in_process (ros_env.hpp)
  std::string bag;                         // ~bag: run bag path ("" = ~/.ros/cemsac/ENV_ALGO_sSEED_TIME.bag)
  bool record = true;                      // ~record: write the run bag
  bool resume = false;                     // ~resume: continue from the checkpoint of ~bag (or the newest matching run)
  bool overwrite = false;                  // ~overwrite: a fresh run may replace an earlier run's files at its paths
  std::string checkpoint;                  // ~checkpoint: checkpoint path ("" = the bag path with .ckpt)
  double status_period = 1.0;              // ~status_period: seconds between /cemsac/status messages
  // ~keep_checkpoint_every: keep the checkpoint of the first generation end at or past every
  // multiple of this many counted steps in RUN.policies/ (run_files.hpp); 0 = keep none
  int64_t keep_checkpoint_every = 0;

  // Reads the options above that are set; throws std::invalid_argument naming a wrong one.
  static NodeOptions read(common::ParamReader& params);
};

class TrainerNode : public algo::TrainerObserver {
 public:
  TrainerNode(const ros::NodeHandle& pnh, const std::atomic<bool>* stop);
  // Runs to the end of the budget (or SIGINT); returns the exit code.
  int run();

  void onFitness(const algo::FitnessEvent& e) override;
  void onEpisode(const algo::EpisodeEvent& e) override;
  void onCurve(const algo::CurvePoint& c) override;
  void onProgress(const algo::Progress& p) override;
  void onWarning(const std::string& w) override;

 private:
  void setUp();
  void checkMemory() const;
  void startFresh();
  void resumeRun();
  void attachReplayLog();
  void publishConfig();
  void publishStatus(const std::string& phase, bool force);
  void saveCheckpoint(const ros::Time& stamp);
  // the kept checkpoint of this generation's end, when one is due (keep_checkpoint_every)
  void keepCheckpointIfDue();
  void finish(bool finished, const std::string& reason);
  void printCurve() const;

  ros::NodeHandle pnh_, nh_;
  const std::atomic<bool>* stop_;
  NodeOptions options_;
  algo::TrainerConfig config_;
  std::unique_ptr<ContractEnv> env_;
  std::unique_ptr<algo::Trainer> trainer_;
  std::optional<BagRecorder> bag_;
  std::unique_ptr<RunLock> lock_;  // the run's files are this trainer's while it runs
  std::string run_id_, bag_path_, checkpoint_path_;
  int64_t next_keep_ = 0;  // counted steps at which the next checkpoint is kept

  ros::Publisher fitness_pub_, curve_pub_, status_pub_, episode_pub_, config_pub_;
  std::string phase_;
  ros::WallTime last_status_;
  int64_t last_status_steps_ = 0, last_status_updates_ = 0;
  double steps_per_second_ = 0, updates_per_second_ = 0;
};

}  // namespace cemsac::node
