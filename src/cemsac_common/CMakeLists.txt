cmake_minimum_required(VERSION 3.10)
project(cemsac_common)

## What both other packages use: the RNG streams (the learning core, the tasks' reset noise), the
## strict reader of every node's ROS parameters (param_reader.hpp; its ROS source,
## ros_param_source.hpp, is a template the nodes instantiate), and the benchmark commands'
## process helpers, and the registry that nodelets in one process share (in_process.hpp: the env
## servers loaded there, the trainers running there). No ROS and no MuJoCo here, so neither
## package's core has to include the other's headers to share them.
include(cmake/cemsac_compile_options.cmake)

find_package(catkin REQUIRED)

# catkin_lint counts the INTERFACE targets below as libraries too, but they have no file to
# export (LIBRARIES would make dependents link one that does not exist); the one real library is
# the in-process registry.
#catkin_lint: ignore missing_export_lib
catkin_package(INCLUDE_DIRS include LIBRARIES cemsac_in_process
               CFG_EXTRAS cemsac_compile_options.cmake cemsac_require_target.cmake)

# Targets for the packages of this workspace (linked by target, so they bring this include
# directory and nothing else). cemsac_rng is the public RNG and the parameter reader (one include
# directory, so one target); cemsac_bench_support is for the
# benchmark commands (bench_env, bench_train) only: it is neither exported nor installed.
add_library(cemsac_rng INTERFACE)
target_include_directories(cemsac_rng INTERFACE include)
add_library(cemsac_bench_support INTERFACE)
target_include_directories(cemsac_bench_support INTERFACE bench_include)

# The in-process registry of the nodelets (env servers by name, running trainers): a shared
# library, so that every nodelet library loaded into one manager process shares one instance.
add_library(cemsac_in_process SHARED src/in_process.cpp)
target_include_directories(cemsac_in_process PUBLIC include)
find_package(Threads REQUIRED)
target_link_libraries(cemsac_in_process Threads::Threads)

install(TARGETS cemsac_in_process
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_rng test/test_rng.cpp)
  target_link_libraries(test_rng cemsac_rng gtest_main)
  catkin_add_gtest(test_in_process test/test_in_process.cpp)
  target_link_libraries(test_in_process cemsac_in_process gtest_main)
  catkin_add_gtest(test_param_reader test/test_param_reader.cpp)
  target_link_libraries(test_param_reader cemsac_rng gtest_main)
  # the ROS source with XmlRpc's real value type (the library only, no master)
  find_package(xmlrpcpp REQUIRED)
  catkin_add_gtest(test_ros_param_source test/test_ros_param_source.cpp)
  target_include_directories(test_ros_param_source PRIVATE ${xmlrpcpp_INCLUDE_DIRS})
  target_link_libraries(test_ros_param_source cemsac_rng ${xmlrpcpp_LIBRARIES} gtest_main)
endif()
