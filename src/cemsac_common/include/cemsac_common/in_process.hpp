// What nodelets in one process share (no ROS here): the env servers that were loaded into it,
// found by name, and the runs (trainers, evaluations) going on in it, so that the process's
// manager can stop them on a signal and exit with their status.
//
// The registry is one instance per process because it lives in a shared library
// (libcemsac_in_process.so) that every nodelet library links: pluginlib loads each nodelet
// library on its own, and inline or template statics would give each its own copy.
#pragma once

#include <atomic>
#include <memory>
#include <string>

namespace cemsac::common::in_process {

// --- env servers ------------------------------------------------------------------------------
// A server publishes itself under its namespace ("/env") with the kind of interface it offers
// (a string naming the interface and its version, e.g. cemsac_msgs::EnvServerHandle::kKind).
// The registry holds it weakly: a server that is destroyed is gone from it at once.
// Throws std::invalid_argument if another live server holds the name.
void publishServer(const std::string& name, const char* kind, const std::shared_ptr<void>& server);
// Removes the entry of `name` if it is this server (a later server of the same name stays).
void withdrawServer(const std::string& name, const void* server);
// The live server of that name and kind, or null (none, or one of another kind).
std::shared_ptr<void> findServer(const std::string& name, const char* kind);

template <class T>
std::shared_ptr<T> findServerAs(const std::string& name) {
  return std::static_pointer_cast<T>(findServer(name, T::kKind));
}

// --- runs -------------------------------------------------------------------------------------
// A trainer or evaluation nodelet enrols its stop flag while it runs and reports its exit
// status when it ends.
void enrolRun(std::atomic<bool>* stop);
void runEnded(std::atomic<bool>* stop, int exit_status);
// Sets the stop flag of every run going on (the manager's SIGINT/SIGTERM).
void stopRuns();
int runningRuns();
// How many runs have ended, and the process's exit status: the first non-zero status of an
// ended run (or of requestExit), else 0.
int endedRuns();
int exitStatus();

// A nodelet that cannot start (a bad parameter, a task that does not load) asks the process to
// end with this status; the cemsac nodelet manager does, after its trainers stopped.
void requestExit(int exit_status);
bool exitRequested();

}  // namespace cemsac::common::in_process
