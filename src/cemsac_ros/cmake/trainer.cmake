## Trainer: the ROS-free algorithms (added to cemsac_core), the cemsac_trainer node, its tests
## and the training benchmark.

## Core: the algorithms, the Env interface and its fake and in-process implementations
target_sources(cemsac_core PRIVATE
  ${CEMSAC_PKG_DIR}/src/core/env/env.cpp
  ${CEMSAC_PKG_DIR}/src/core/env/fake_env.cpp
  ${CEMSAC_PKG_DIR}/src/core/env/mujoco_env.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/config.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/algorithm.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/collector.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/trainer.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/cem_sac_trainer.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/sac_trainer.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/sac_updater.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/cem_trainer.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/cem_td3_trainer.cpp
  ${CEMSAC_PKG_DIR}/src/core/algo/make_trainer.cpp
)
# the in-process env (env/mujoco_env.hpp): the env server's core library (no ROS), as its
# target, which carries its own include directory and nothing else (catkin's
# ${mujoco_env_server_INCLUDE_DIRS} would bring every ROS include directory along)
cemsac_require_target(mujoco_env_core "cemsac_ros" mujoco_env_server)
target_link_libraries(cemsac_core PUBLIC mujoco_env_core)

## Node: the ROS side (env client, parameters, bag, checkpoints) in one library, the executables
## around it a few lines each
add_library(cemsac_node STATIC
  src/node/ros_env.cpp
  src/node/param_loader.cpp
  src/node/bag_recorder.cpp
  src/node/checkpoint_file.cpp
  src/node/run_files.cpp
  src/node/trainer_node.cpp
  src/node/evaluate_node.cpp
  src/node/policy_node.cpp
)
add_dependencies(cemsac_node ${catkin_EXPORTED_TARGETS})
target_include_directories(cemsac_node PRIVATE ${catkin_INCLUDE_DIRS})
# position-independent: the trainer nodelet is a shared library around it
set_target_properties(cemsac_node PROPERTIES POSITION_INDEPENDENT_CODE ON)
# the in-process registry of env server nodelets (ros_env.hpp's in-process transport)
cemsac_require_target(cemsac_in_process "cemsac_ros" cemsac_common)
target_link_libraries(cemsac_node cemsac_core cemsac_in_process ${catkin_LIBRARIES})

add_executable(cemsac_trainer src/node/trainer_main.cpp)
target_include_directories(cemsac_trainer PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(cemsac_trainer cemsac_node)

# the trainer and the evaluation as nodelets (cemsac_ros/Trainer, cemsac_ros/Evaluate,
# nodelet_plugins.xml), and the nodelet manager that exits with their status (transport:=nodelet)
add_library(cemsac_ros_nodelets SHARED src/node/run_nodelets.cpp)
target_include_directories(cemsac_ros_nodelets PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(cemsac_ros_nodelets cemsac_node)
add_executable(cemsac_nodelet_manager src/node/nodelet_manager_main.cpp)
target_include_directories(cemsac_nodelet_manager PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(cemsac_nodelet_manager cemsac_in_process ${catkin_LIBRARIES})

# policy replay: evaluate.launch runs a trained policy from a checkpoint in the env server
add_executable(cemsac_evaluate src/node/evaluate_main.cpp)
target_include_directories(cemsac_evaluate PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(cemsac_evaluate cemsac_node)

# a trained policy as a node (policy_node.hpp): deploy.launch, a robot's controller
add_executable(policy_node src/node/policy_main.cpp)
target_include_directories(policy_node PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(policy_node cemsac_node)

## Training benchmark (a command, not a test): rosrun cemsac_ros bench_train
add_executable(bench_train bench/bench_train.cpp)
target_include_directories(bench_train PRIVATE ${catkin_INCLUDE_DIRS})
# process helpers shared with mujoco_env_server's bench_env (cemsac_common; not installed)
target_link_libraries(bench_train cemsac_node cemsac_bench_support)

## policy_node's latency in-process, over ~act and over its topics (a command)
add_executable(bench_policy bench/bench_policy.cpp)
target_include_directories(bench_policy PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(bench_policy cemsac_node cemsac_bench_support)
add_dependencies(bench_policy policy_node)

## Checkpoint cost with a full replay buffer, before and after the replay log (a command)
add_executable(bench_checkpoint bench/bench_checkpoint.cpp)
target_include_directories(bench_checkpoint PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
target_link_libraries(bench_checkpoint cemsac_core)

## Same runs across builds (a command): rosrun cemsac_ros run_fingerprint
add_executable(run_fingerprint bench/run_fingerprint.cpp)
target_include_directories(run_fingerprint PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
target_link_libraries(run_fingerprint cemsac_core)

install(TARGETS cemsac_trainer cemsac_nodelet_manager cemsac_evaluate policy_node bench_train bench_policy bench_checkpoint run_fingerprint RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS cemsac_ros_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # fast trainer logic on the fake env, and the config
  catkin_add_gtest(test_cemsac_algo
    test/algo/test_config.cpp
    test/algo/test_algorithm.cpp
    test/algo/test_collector.cpp
    test/env/test_fake_env.cpp
    test/env/test_mujoco_env.cpp
    test/algo/test_trainers.cpp
    test/algo/test_sac_schedule.cpp
    test/algo/test_sac_updater.cpp
    test/algo/test_trainer_networks.cpp
    test/nn/test_gemm_registry.cpp
  )
  target_include_directories(test_cemsac_algo PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
  target_link_libraries(test_cemsac_algo cemsac_core gtest_main)
  # it really learns: SAC and CEM-SAC on InvertedPendulum-v2, in-process (a minute or two each)
  catkin_add_gtest(test_cemsac_learning test/algo/test_learning.cpp TIMEOUT 1200)
  target_include_directories(test_cemsac_learning PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
  target_link_libraries(test_cemsac_learning cemsac_core gtest_main)
  set_tests_properties(_ctest_cemsac_ros_gtest_test_cemsac_learning PROPERTIES LABELS "learning")

  # The CPU-dependent paths once more with oneDNN limited to AVX2 (ONEDNN_MAX_CPU_ISA, which the
  # project's own checks honour, util/cpu.hpp): on an AVX-512 machine this runs what an AVX2-only
  # CPU runs (auto's choice, the generic Adam and rounding loops, bf16 refused and its tests
  # skipped with the reason); on an AVX2-only machine it repeats the plain runs. Seconds each.
  foreach(isa_test test_cemsac_core test_cemsac_core_no_alloc test_cemsac_algo)
    add_test(NAME ${isa_test}_isa_avx2 COMMAND ${isa_test})
    set_tests_properties(${isa_test}_isa_avx2 PROPERTIES ENVIRONMENT "ONEDNN_MAX_CPU_ISA=AVX2")
  endforeach()
  add_test(NAME test_cemsac_learning_bf16_isa_avx2 COMMAND test_cemsac_learning --gtest_filter=*Bf16*)
  set_tests_properties(test_cemsac_learning_bf16_isa_avx2 PROPERTIES ENVIRONMENT "ONEDNN_MAX_CPU_ISA=AVX2")

  # where a run's files are and which checkpoint resume:=true picks; the checkpoint file's
  # header across formats (no master)
  catkin_add_gtest(test_run_files test/node/test_run_files.cpp test/node/test_checkpoint_file.cpp)
  target_include_directories(test_run_files PRIVATE src/node)
  target_link_libraries(test_run_files cemsac_node gtest_main)

  # the env client against a real env server: it decides on the services' status codes
  add_rostest_gtest(test_ros_env test/node/ros_env.test test/node/test_ros_env.cpp)
  add_dependencies(test_ros_env env_server)
  target_include_directories(test_ros_env PRIVATE src/node ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_ros_env cemsac_node)

  # the node through train.launch: topics, bag, exit status; kill and resume; env server death
  add_rostest(test/node/train_launch.test DEPENDENCIES cemsac_trainer env_server)
  add_rostest(test/node/resume.test DEPENDENCIES cemsac_trainer env_server)
  add_rostest(test/node/env_death.test DEPENDENCIES cemsac_trainer env_server)
  add_rostest(test/node/bad_config.test DEPENDENCIES cemsac_trainer env_server)
  add_rostest(test/node/evaluate.test DEPENDENCIES cemsac_trainer cemsac_evaluate env_server)
  # a full disk under the bag and checkpoint, a damaged checkpoint, console output while running
  add_rostest(test/node/disk_full.test DEPENDENCIES cemsac_trainer env_server)
  # a run's files are its own: no fresh run over an earlier one, no two trainers on one run,
  # SIGINT while waiting for the env server and before the first checkpoint
  add_rostest(test/node/run_ownership.test DEPENDENCIES cemsac_trainer env_server)
  # an env server of our own in Python (examples/point_reach_env, cemsac_env.EnvServer): its
  # contract answers, and SAC and CEM-SAC learn its task with nothing of the MuJoCo task list
  add_rostest(test/node/python_env.test DEPENDENCIES cemsac_trainer)
  # a robot of one's own from a task file (mujoco_env_server's models/examples/): CEM-SAC learns
  # it through train.launch env:=FILE (the README's example on a CI budget, about 30 s) and
  # evaluate.launch replays it
  add_rostest(test/node/task_file.test DEPENDENCIES cemsac_trainer cemsac_evaluate cemsac_ros_nodelets
              cemsac_nodelet_manager env_server mujoco_env_server_nodelet)
  set_tests_properties(_ctest_cemsac_ros_rostest_test_node_task_file.test PROPERTIES LABELS "learning")
  # train.launch transport:=nodelet against transport:=service: the same runs, bit for bit, for
  # the four algorithms; the nodelet manager's exit status; SIGINT
  add_rostest(test/node/transport.test DEPENDENCIES cemsac_trainer cemsac_ros_nodelets cemsac_nodelet_manager
              env_server mujoco_env_server_nodelet)
  # a trained policy as a node: deploy.launch gives evaluate.launch's returns on the same seeds;
  # bad observations refused; a checkpoint without its action box; no replay buffer loaded
  add_rostest(test/node/deploy.test DEPENDENCIES cemsac_trainer cemsac_evaluate policy_node env_server
              make_test_checkpoint)
  # train.launch / evaluate.launch arguments: a typo stops roslaunch naming the argument and
  # the valid values; --ros-args lists the defaulted ones as optional (no master needed)
  catkin_run_tests_target("pyunit" "launch_args" "pyunit-launch_args.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/tools/run_unittest.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-launch_args.xml ${PROJECT_SOURCE_DIR}/test/node/test_launch_args.py"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test/node
    DEPENDENCIES cemsac_trainer
  )
endif()
