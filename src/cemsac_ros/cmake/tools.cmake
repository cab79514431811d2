## Tools: the rospy analysis tools (plot_runs, summarize_runs, run_generations, live_plot,
## make_test_bag), the sweep tools (sweep, run_one, run_outcome; src/cemsac_sweep), the replay
## launch file, the Python env server example (examples/point_reach_env; src/cemsac_env), and
## their tests. Included by CMakeLists.txt after catkin_package();
## the Python library src/cemsac_analysis is installed by catkin_python_setup() (setup.py).

## Executables: wrappers with Debian's interpreter in devel and install space
catkin_install_python(PROGRAMS
  scripts/plot_runs
  scripts/summarize_runs
  scripts/run_generations
  scripts/live_plot
  scripts/make_test_bag
  scripts/check_launch_args
  scripts/sweep
  scripts/run_one
  scripts/run_outcome
  scripts/drive_env
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

## The example of docs/env_contract.md: an env server in pure Python (PointReach-v0) on the
## cemsac_env library (src/cemsac_env, installed by setup.py): rosrun cemsac_ros point_reach_env
catkin_install_python(PROGRAMS examples/point_reach_env DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# replay.launch is installed with the whole launch/ folder (trainer.cmake)

## Tests (need the devel space: cemsac_msgs' Python messages write the test bags)
##   pyunit-tools_<name>: the tools on generated bags (unittest; results as JUnit XML)
##   rostest replay.test: rosbag play of a generated bag through replay.launch and live_plot
if(CATKIN_ENABLE_TESTING)
  set(_tools_test_dir ${PROJECT_SOURCE_DIR}/test/tools)
  foreach(_tools_test summarize plot bad_input curves live_render generations)
    set(_tools_xml "pyunit-tools_${_tools_test}.xml")
    catkin_run_tests_target("pyunit" "tools_${_tools_test}" "${_tools_xml}"
      COMMAND "${PYTHON_EXECUTABLE} ${_tools_test_dir}/run_unittest.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_tools_xml} ${_tools_test_dir}/test_${_tools_test}.py"
      WORKING_DIRECTORY ${_tools_test_dir}
    )
  endforeach()

  add_rostest(test/tools/replay.test)

  ## the sweep tools (test/sweep): each run starts its own private ROS master (what these tests
  ## check), so they are plain unittest files, not rostests
  ##   pyunit-sweep_spec: spec validation, the shipped specs, arm labels in the analysis tools
  ##   pyunit-sweep_run_outcome: run_outcome / run_one report the trainer's real outcome
  ##   pyunit-sweep_local: the local engine, SIGKILLed mid-way and rerun, a changed spec refused,
  ##     --only and --finished-from
  ##   pyunit-sweep_slurm: the slurm engine on a throwaway single-node Slurm cluster (root)
  set(_sweep_test_dir ${PROJECT_SOURCE_DIR}/test/sweep)
  foreach(_sweep_test spec run_outcome sweep_local sweep_slurm)
    string(REPLACE "sweep_" "" _sweep_name "${_sweep_test}")
    set(_sweep_xml "pyunit-sweep_${_sweep_name}.xml")
    catkin_run_tests_target("pyunit" "sweep_${_sweep_name}" "${_sweep_xml}"
      COMMAND "${PYTHON_EXECUTABLE} ${_tools_test_dir}/run_unittest.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_sweep_xml} ${_sweep_test_dir}/test_${_sweep_test}.py"
      WORKING_DIRECTORY ${_sweep_test_dir}
      DEPENDENCIES cemsac_trainer env_server
    )
  endforeach()
endif()
