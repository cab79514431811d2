// cemsac_nodelet_manager: a nodelet manager (the same load/unload services and worker threads as
// `rosrun nodelet nodelet manager`, so `nodelet load` and roslaunch use it unchanged) that ends
// as a training process should:
//   - SIGINT/SIGTERM stop the trainer nodelets in it at their next episode boundary (bag closed,
//     checkpoint kept), and the manager exits once they have ended;
//   - when every trainer in it has ended (budget reached, or an error), it exits with their
//     status (the first non-zero one), so that roslaunch and run_outcome report the real outcome;
//   - a nodelet that cannot start (a bad parameter) makes it exit 1.
// With no trainer loaded it serves its nodelets until a signal.
#include <nodelet/loader.h>
#include <ros/ros.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>

#include <cemsac_common/in_process.hpp>

namespace {
volatile std::sig_atomic_t g_signal = 0;
void onSignal(int sig) { g_signal = sig; }
}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::setvbuf(stderr, nullptr, _IONBF, 0);
  namespace ip = cemsac::common::in_process;
  ros::init(argc, argv, "cemsac_nodelet_manager", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // never destroyed: its destructor races the bond callbacks of `nodelet load` clients that go
  // away at the same time, and unloading the nodelet libraries (dlclose) under threads they
  // started (OpenBLAS's, oneDNN's) is not safe; the nodelets themselves are unloaded below
  auto* loader = new nodelet::Loader(true);  // advertises ~load_nodelet, ~unload_nodelet, ~list
  ros::AsyncSpinner spinner(1);              // the load/unload services (the nodelets have their own threads)
  spinner.start();
  bool stopping = false;
  while (ros::ok()) {
    if (g_signal && !stopping) {
      ROS_INFO("cemsac_nodelet_manager: %s: stopping the runs at their next episode boundary",
               g_signal == SIGINT ? "SIGINT" : "SIGTERM");
      stopping = true;
    }
    if (stopping) ip::stopRuns();  // also those that enrol after the signal
    const bool runs_done = ip::endedRuns() > 0 && ip::runningRuns() == 0;
    if (runs_done || ip::exitRequested() || (stopping && ip::runningRuns() == 0)) break;
    ros::WallDuration(0.05).sleep();
  }
  ip::stopRuns();
  // unloads every nodelet: a run's nodelet joins its thread (its bag is closed by then)
  loader->clear();
  const int status = ip::exitStatus();
  ros::shutdown();
  std::fflush(nullptr);
  // without static destructors, for the reason above: everything a run writes is closed
  std::_Exit(status);
}
