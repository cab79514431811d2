cmake_minimum_required(VERSION 3.10)
project(mujoco_env_server)

## Dependencies (the compile options come with cemsac_common: its cmake/cemsac_compile_options.cmake)
find_package(catkin REQUIRED COMPONENTS roscpp std_msgs cemsac_msgs cemsac_common rosbag geometry_msgs tf2_msgs
             visualization_msgs nodelet pluginlib)
find_package(Threads REQUIRED)
# task files (task_file.hpp): Debian's libyaml-cpp-dev; its headers stay inside the core's sources
find_package(yaml-cpp REQUIRED)
# Debian's mujoco CMake config is broken (it names a missing qhull include dir and needs
# OpenGL), so find the header and the library directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
set(MUJOCO_INCLUDE_DIRS ${MUJOCO_INCLUDE_DIR})
set(MUJOCO_LIBRARIES ${MUJOCO_LIBRARY})

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES mujoco_env_core
  CATKIN_DEPENDS roscpp std_msgs cemsac_msgs cemsac_common geometry_msgs tf2_msgs visualization_msgs nodelet pluginlib
  DEPENDS MUJOCO
)

# Include directories are per target: the core library and its gtests see this package's headers
# and MuJoCo's, not catkin's; the nodes and rostests add ${catkin_INCLUDE_DIRS}. (cemsac_ros's
# learning core links mujoco_env_core for the in-process env and stays ROS-free.) The RNG streams
# come from cemsac_common, whose include directory is only its own.

# Models are found through this directory at run time (overridable with the environment
# variable CEMSAC_MODEL_DIR, for an installed or relocated package).
set(MODEL_DIR_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/models)

## Core library: tasks, env, env slots (no ROS)
add_library(mujoco_env_core
  src/core/mujoco_runtime.cpp
  src/core/task.cpp
  src/core/task_registry.cpp
  # the built-in tasks, one file each (adding one: docs/extending.md, "A task")
  src/core/tasks/hopper.cpp
  src/core/tasks/walker2d.cpp
  src/core/tasks/half_cheetah.cpp
  src/core/tasks/ant.cpp
  src/core/tasks/humanoid.cpp
  src/core/tasks/humanoid_standup.cpp
  src/core/tasks/inverted_pendulum.cpp
  src/core/tasks/inverted_double_pendulum.cpp
  src/core/task_file.cpp
  src/core/env_slot.cpp
  src/core/env_pool.cpp
  src/core/scene.cpp
)
target_compile_definitions(mujoco_env_core PRIVATE MUJOCO_ENV_MODEL_DIR="${MODEL_DIR_SOURCE}")
target_include_directories(mujoco_env_core PUBLIC include)
# PUBLIC: MuJoCo's headers are part of the core's interface (mujoco_runtime.hpp), for targets of
# this workspace that link mujoco_env_core (cemsac_ros's core). catkin_lint warns about exporting
# an outside path because an installed CMake export would freeze it; catkin installs no target
# exports, and installed dependents get MuJoCo's path from catkin_package(DEPENDS MUJOCO).
#catkin_lint: ignore_once external_interface_path
target_include_directories(mujoco_env_core PUBLIC ${MUJOCO_INCLUDE_DIR})
# the RNG streams (task reset noise): cemsac_common's target, its own include directory only
cemsac_require_target(cemsac_rng "mujoco_env_core" cemsac_common)
target_include_directories(mujoco_env_core PRIVATE ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(mujoco_env_core cemsac_rng ${MUJOCO_LIBRARY} ${YAML_CPP_LIBRARIES} Threads::Threads)

## Node: one library, run as a process of its own (env_server) or as a nodelet
## (mujoco_env_server/EnvServer, nodelet_plugins.xml) that also offers the contract in-process
add_library(env_server_node src/node/env_server_node.cpp src/node/view_publisher.cpp)
add_dependencies(env_server_node ${catkin_EXPORTED_TARGETS})
target_include_directories(env_server_node PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(env_server_node mujoco_env_core ${catkin_LIBRARIES})

add_executable(env_server src/node/env_server_main.cpp)
target_include_directories(env_server PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(env_server env_server_node ${catkin_LIBRARIES})

cemsac_require_target(cemsac_in_process "the env server nodelet" cemsac_common)
add_library(mujoco_env_server_nodelet src/node/env_server_nodelet.cpp)
target_include_directories(mujoco_env_server_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(mujoco_env_server_nodelet env_server_node cemsac_in_process ${catkin_LIBRARIES})

## Replay of recorded states in rviz (replay.launch view:=true)
add_executable(state_view src/node/state_view_main.cpp)
add_dependencies(state_view ${catkin_EXPORTED_TARGETS})
target_include_directories(state_view PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(state_view env_server_node ${catkin_LIBRARIES})

## Benchmark (a command, not a test): rosrun mujoco_env_server bench_env
add_executable(bench_env src/bench/bench_env.cpp)
add_dependencies(bench_env ${catkin_EXPORTED_TARGETS})
target_include_directories(bench_env PRIVATE ${catkin_INCLUDE_DIRS})
# process helpers shared with cemsac_ros's bench_train (cemsac_common; not installed)
cemsac_require_target(cemsac_bench_support "bench_env" cemsac_common)
target_link_libraries(bench_env mujoco_env_core cemsac_bench_support ${catkin_LIBRARIES})

## The returns of the zero action and of random actions on every task (issue 19's table; a
## command, not a test): rosrun mujoco_env_server task_baselines
add_executable(task_baselines src/bench/task_baselines.cpp)
add_dependencies(task_baselines ${catkin_EXPORTED_TARGETS})
target_include_directories(task_baselines PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(task_baselines mujoco_env_core)

## Install
install(TARGETS mujoco_env_core env_server_node mujoco_env_server_nodelet env_server state_view bench_env
                task_baselines
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY models launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/random_episodes
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

## Tests
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The conformance test reads the reference models from ../shared beside the workspace
  # (CI has it; a user's clone may not, and then the test skips with a message).
  get_filename_component(CEMSAC_SHARED_DIR ${CMAKE_SOURCE_DIR}/../../shared ABSOLUTE)

  # plain gtests of the core: no master, no ROS; catkin links gtest but not its main
  function(core_gtest name)
    catkin_add_gtest(${name} test/${name}.cpp)
    target_link_libraries(${name} mujoco_env_core gtest_main)
  endfunction()
  core_gtest(test_tasks)
  core_gtest(test_env_slot)
  core_gtest(test_env_pool)
  core_gtest(test_model_conformance)
  core_gtest(test_scene)
  core_gtest(test_task_file)
  core_gtest(test_task_registry)
  target_compile_definitions(test_task_file PRIVATE MUJOCO_ENV_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test"
    MUJOCO_ENV_MODEL_DIR="${MODEL_DIR_SOURCE}")
  target_compile_definitions(test_model_conformance PRIVATE
    MUJOCO_ENV_MODEL_DIR="${MODEL_DIR_SOURCE}" CEMSAC_SHARED_DIR="${CEMSAC_SHARED_DIR}")

  # the nodelet's in-process handle gate: threads and message types only, no master
  catkin_add_gtest(test_handle_gate test/test_handle_gate.cpp)
  add_dependencies(test_handle_gate ${catkin_EXPORTED_TARGETS})
  target_include_directories(test_handle_gate PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_handle_gate gtest_main ${catkin_LIBRARIES} Threads::Threads)

  add_rostest_gtest(test_env_server_node test/env_server.test test/test_env_server_node.cpp)
  add_dependencies(test_env_server_node env_server ${catkin_EXPORTED_TARGETS})
  target_include_directories(test_env_server_node PRIVATE include ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_env_server_node ${catkin_LIBRARIES})
  add_rostest(test/env_server_bad_env.test DEPENDENCIES env_server)

  # the rviz view: TF of a known qpos against MuJoCo, markers against the model's geoms, off by
  # default, strict parameters
  add_rostest_gtest(test_view_publisher test/view.test test/test_view_publisher.cpp)
  find_package(tf2_ros REQUIRED)
  add_dependencies(test_view_publisher env_server ${catkin_EXPORTED_TARGETS})
  target_include_directories(test_view_publisher PRIVATE ${catkin_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS})
  target_link_libraries(test_view_publisher mujoco_env_core ${catkin_LIBRARIES} ${tf2_ros_LIBRARIES})
  add_rostest(test/view_bad_param.test DEPENDENCIES env_server)
endif()
