// env_server: serves one Gym MuJoCo task, or the task of a task file, over ROS. See
// env_server_node.hpp. `env_server --list-tasks` prints the registered task ids and exits;
// `env_server --check-task ID_OR_FILE` loads one and says what is wrong with it.
#include <ros/ros.h>

#include <cstdio>
#include <cstring>

#include "env_server_node.hpp"

int main(int argc, char** argv) {
  // the registry's task ids, one per line, without a master: the list the Python tools and
  // check_launch_args read (cemsac_analysis/tasks.py)
  if (argc == 2 && std::strcmp(argv[1], "--list-tasks") == 0) {
    for (const auto& id : cemsac::env::taskIds()) std::printf("%s\n", id.c_str());
    return 0;
  }
  // loads a task (an id or a task file: its model compiles and every key and name in it is
  // valid) and prints its id and sizes, or the loader's message and exits 1 (check_launch_args)
  if (argc == 3 && std::strcmp(argv[1], "--check-task") == 0) {
    try {
      const cemsac::env::LoadedTask t = cemsac::env::loadTask(argv[2]);
      std::printf("%s: observation %d, action %d, frame_skip %d, max_episode_steps %d\n", t.task->spec().id.c_str(),
                  t.task->observationDim(), t.model->nu, t.task->spec().frame_skip, t.task->spec().max_episode_steps);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  ros::init(argc, argv, "env_server");
  ros::NodeHandle pnh("~");
  try {
    cemsac::env::setWarningSink([](const std::string& msg) { ROS_WARN_THROTTLE(1.0, "%s", msg.c_str()); });
    const auto config = cemsac::env::EnvServerConfig::fromParameters(pnh);
    cemsac::env::EnvServerNode node(pnh, config);
    node.advertise();
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("env_server: %s", e.what());
    return 1;
  }
  return 0;
}
