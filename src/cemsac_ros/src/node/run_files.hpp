// Where a run's files are: its bag, the checkpoint beside it, the replay log beside that, and,
// for resume:=true, which checkpoint to continue from. File names only; no ROS.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cemsac::node {

// $ROS_HOME/cemsac, else ~/.ros/cemsac: where runs go when no bag:= names one.
std::string defaultRunDir();

// RUN.bag -> RUN.ckpt (a path not ending in .bag gets .ckpt appended).
std::string checkpointBeside(const std::string& bag);

// RUN.ckpt -> RUN.replay: the replay buffer's append-only log (rl/replay_log.hpp).
std::string replayLogBeside(const std::string& checkpoint);

// RUN.ckpt -> RUN.policies: the folder of the checkpoints a run keeps (~keep_checkpoint_every),
// one per kept point, named by the run's counted steps there: RUN.policies/steps_0095434.ckpt.
// They are policies to evaluate (evaluate.launch, policy_node, render_policy), not points to
// resume from: the run went on past them, and resuming one would cut the run's replay log.
std::string keptCheckpointDir(const std::string& checkpoint);
std::string keptCheckpointPath(const std::string& checkpoint, int64_t steps);
// Whether path is a kept checkpoint (a file in a *.policies folder).
bool isKeptCheckpoint(const std::string& path);
// Keeps the checkpoint file as it is now as the one of `steps`: a hard link (no copy; the next
// checkpoint replaces the run's file by rename, so the link keeps this one), a copy where links
// are refused. Replaces a kept one of the same name. Throws std::runtime_error naming the cause.
void keepCheckpoint(const std::string& checkpoint, int64_t steps);
// The kept checkpoints of the run at this checkpoint path (sorted by name, so by steps).
std::vector<std::string> keptCheckpoints(const std::string& checkpoint);

// RUN.bag -> RUN.lock: the lock a trainer holds on its run's files while it runs.
std::string lockBeside(const std::string& bag);

// An advisory lock (flock) on a run's lock file, held for the object's lifetime and released by
// the kernel when the process dies, however it dies. The file itself stays (removing it would
// let a second process lock a new file of the same name). Throws std::runtime_error naming the
// run and the fix when another process holds it, or when the file cannot be created.
class RunLock {
 public:
  RunLock(const std::string& lock_path, const std::string& what);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

// The files of an earlier run that a fresh run at these paths would destroy: those of bag (when
// recording), checkpoint, its replay log and its kept checkpoints that exist.
std::vector<std::string> existingRunFiles(const std::string& bag, bool record, const std::string& checkpoint);

// The checkpoint resume:=true continues from: `checkpoint` when given, else the one beside `bag`
// when given, else the newest (by modification time) `prefix`*.ckpt in `dir` (prefix names the
// env, algo and seed: "Hopper-v3_sac_s0_"). Throws std::invalid_argument naming what was looked
// for and the fix when there is none, the chosen file does not exist, or it is a kept checkpoint.
std::string findResumeCheckpoint(const std::string& checkpoint, const std::string& bag, const std::string& dir,
                                 const std::string& prefix);

}  // namespace cemsac::node
