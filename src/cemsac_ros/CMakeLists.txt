cmake_minimum_required(VERSION 3.10)
project(cemsac_ros)

## Dependencies (the compile options come with cemsac_common: its cmake/cemsac_compile_options.cmake)
find_package(catkin REQUIRED COMPONENTS roscpp rosbag std_msgs cemsac_msgs cemsac_common mujoco_env_server nodelet
             pluginlib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# The rospy analysis library (src/cemsac_analysis), used by the scripts in scripts/.
catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES cemsac_core
  CATKIN_DEPENDS roscpp rosbag std_msgs cemsac_msgs cemsac_common mujoco_env_server nodelet pluginlib
)

# Include directories are per target: the learning core (cemsac_core, its gtests and benchmarks)
# sees its own headers, Eigen, OpenBLAS, oneDNN and mujoco_env_server's ROS-free core, never
# catkin's include directories; the nodes and rostests add ${catkin_INCLUDE_DIRS} themselves.
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
endif()

## The sections of this package, one file each:
##   core:    the ROS-free learning library (nn, rl, es) with its tests and bench_update
##   trainer: the ROS-free algorithms (CEM-SAC, SAC, CEM, CEM-TD3), the cemsac_trainer node,
##            launch/config, rostests and the training benchmark
##   tools:   the rospy analysis tools (plot_runs, summarize_runs, live plot) and their tests
##   render:  seeing the robot: videos of policies and bags (render_policy, render_bag), rviz
##            (view.launch) and their tests
include(cmake/core.cmake)
include(cmake/trainer.cmake)
include(cmake/tools.cmake)
include(cmake/render.cmake)
