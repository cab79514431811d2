// cemsac_trainer: see trainer_node.hpp. `cemsac_trainer --print-defaults ALGO PROFILE` prints the
// defaults of a configuration as documented YAML (the files in config/ are checked against it);
// `cemsac_trainer --list-algorithms` prints the registered algorithms, one name a line (the
// list regenerate_configs.sh and the sweep tools read: algo/algorithm.hpp is its only copy).
#include <ros/ros.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>

#include "cemsac/algo/algorithm.hpp"
#include "trainer_node.hpp"

namespace {
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  // line-buffered even when stdout is a pipe or a file (roslaunch, a log): every "gen N" line
  // is seen when it happens, and a killed run's console keeps all it printed
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::setvbuf(stderr, nullptr, _IONBF, 0);
  if (argc == 2 && std::strcmp(argv[1], "--list-algorithms") == 0) {
    for (const auto& name : cemsac::algo::algorithmNames()) std::printf("%s\n", name.c_str());
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "--print-defaults") == 0) {
    try {
      const auto c = cemsac::algo::TrainerConfig::defaults(
          argc > 2 ? argv[2] : "cem_sac", argc > 3 ? argv[3] : toString(cemsac::algo::kDefaultProfile));
      std::printf("%s", c.documentedYaml().c_str());
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cemsac_trainer: %s\n", e.what());
      return 2;
    }
  }
  // our own SIGINT handling: the run stops at the next episode boundary, closes its bag and
  // exits 0 with the last generation's checkpoint on disk
  ros::init(argc, argv, "cemsac_trainer", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  ros::NodeHandle pnh("~");
  cemsac::node::TrainerNode node(pnh, &g_stop);
  const int rc = node.run();
  ros::shutdown();
  return rc;
}
