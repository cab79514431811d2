## Core: the ROS-free learning library (nn, rl, es, util), its gtests and bench_update.
##
## Plain CMake plus catkin_add_gtest, with every path relative to the package directory, so the
## same file builds inside catkin (included from ../CMakeLists.txt) and in a standalone developer
## build that provides a catkin_add_gtest shim and CATKIN_* destinations. Expects the including
## scope to have set C++17/Release/-Wall -Wextra, found Eigen3 and Threads, and made
## the cemsac_rng target (cemsac_common's header-only RNG streams) available.
##
## ROS-free by construction: no target here gets catkin's include directories, and every target
## of the core gets cmake/ros_free_include first on its include path, whose ros/ros.h (and the
## other ROS entry headers) stop the compile with an error naming the rule. (Debian installs
## ROS's headers in /usr/include, where the compiler finds them without any -I.)

set(CEMSAC_PKG_DIR "${CMAKE_CURRENT_LIST_DIR}/..")
set(CEMSAC_ROS_FREE_INCLUDE_DIR "${CEMSAC_PKG_DIR}/cmake/ros_free_include")

# OpenBLAS (Debian libopenblas-dev, pthread variant): the networks call cblas_sgemm/dgemm on
# their flat buffers. Only src/core/util/blas.cpp includes <cblas.h>.
find_path(CEMSAC_CBLAS_INCLUDE_DIR cblas.h
  HINTS /usr/include/x86_64-linux-gnu/openblas-pthread /usr/include/openblas)
find_library(CEMSAC_OPENBLAS_LIBRARY NAMES openblas)
if(NOT CEMSAC_CBLAS_INCLUDE_DIR OR NOT CEMSAC_OPENBLAS_LIBRARY)
  message(FATAL_ERROR "cemsac_core needs OpenBLAS: apt-get install libopenblas-dev")
endif()

# oneDNN (Debian libdnnl-dev 2.6, OpenMP runtime): the second GEMM backend (nn/gemm/backend.hpp).
# libgomp is linked for omp_set_num_threads (each calling thread runs oneDNN on one OpenMP thread).
find_path(CEMSAC_DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp)
find_library(CEMSAC_DNNL_LIBRARY NAMES dnnl)
find_library(CEMSAC_GOMP_LIBRARY NAMES gomp libgomp.so.1 HINTS /usr/lib/gcc/x86_64-linux-gnu/12)
if(NOT CEMSAC_DNNL_INCLUDE_DIR OR NOT CEMSAC_DNNL_LIBRARY OR NOT CEMSAC_GOMP_LIBRARY)
  message(FATAL_ERROR "cemsac_core needs oneDNN and libgomp: apt-get install libdnnl-dev")
endif()

## Library (the trainer adds its sources with target_sources(cemsac_core PRIVATE ...))
add_library(cemsac_core
  ${CEMSAC_PKG_DIR}/src/core/util/blas.cpp
  ${CEMSAC_PKG_DIR}/src/core/util/binary_io.cpp
  ${CEMSAC_PKG_DIR}/src/core/util/checksum.cpp
  ${CEMSAC_PKG_DIR}/src/core/util/cpu.cpp
  ${CEMSAC_PKG_DIR}/src/core/util/thread_team.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/mlp.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/gemm/backend.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/gemm/openblas.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/gemm/onednn.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/gemm/bf16.cpp
  ${CEMSAC_PKG_DIR}/src/core/nn/adam.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/action_box.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/gaussian_actor.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/deterministic_actor.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/critic.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/critic_ensemble.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/temperature.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/sac.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/td3.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/replay_buffer.cpp
  ${CEMSAC_PKG_DIR}/src/core/rl/replay_log.cpp
  ${CEMSAC_PKG_DIR}/src/core/es/sep_cem.cpp
)
set_target_properties(cemsac_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# the RNG streams: cemsac_common's target, which carries its own include directory only
cemsac_require_target(cemsac_rng "cemsac_core" cemsac_common)
# -fno-math-errno (the core never reads errno) and -fno-trapping-math (it never enables FP
# traps) let sqrt inline and masked loops such as the ReLU backward vectorise. Neither is
# -ffast-math: results stay IEEE, NaNs and infinities propagate as before.
target_compile_options(cemsac_core PRIVATE -fno-math-errno -fno-trapping-math)
# Adam's pass has an AVX-512 build (target attribute), where g++ would otherwise fuse its
# multiply-adds and change the bits; no build of it fuses one, so both builds agree bit for bit.
set_source_files_properties(${CEMSAC_PKG_DIR}/src/core/nn/adam.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(cemsac_core PUBLIC ${CEMSAC_PKG_DIR}/include)
target_include_directories(cemsac_core PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR} ${CEMSAC_CBLAS_INCLUDE_DIR}
                           ${CEMSAC_DNNL_INCLUDE_DIR})
target_link_libraries(cemsac_core PUBLIC cemsac_rng Eigen3::Eigen Threads::Threads ${CEMSAC_OPENBLAS_LIBRARY} ${CEMSAC_DNNL_LIBRARY}
                      ${CEMSAC_GOMP_LIBRARY})

## Benchmark (a command, not a test): rosrun cemsac_ros bench_update [--torch]
add_executable(bench_update ${CEMSAC_PKG_DIR}/bench/bench_update.cpp)
target_include_directories(bench_update PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
target_link_libraries(bench_update cemsac_core)
# the PyTorch peer that --torch runs (override at run time with --torch-script or CEMSAC_TORCH_SCRIPT)
get_filename_component(CEMSAC_TORCH_SCRIPT "${CEMSAC_PKG_DIR}/../../../shared/bench/sac_torch/run.sh" ABSOLUTE)
target_compile_definitions(bench_update PRIVATE CEMSAC_DEFAULT_TORCH_SCRIPT="${CEMSAC_TORCH_SCRIPT}")

install(TARGETS cemsac_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
## Bit-identity check between builds (a command): rosrun cemsac_ros update_checksum [--onednn | --bf16]
add_executable(update_checksum ${CEMSAC_PKG_DIR}/bench/update_checksum.cpp)
target_include_directories(update_checksum PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
target_link_libraries(update_checksum cemsac_core)

install(TARGETS bench_update update_checksum RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# the headers are included as <cemsac/...> (catkin_package(INCLUDE_DIRS include))
install(DIRECTORY ${CEMSAC_PKG_DIR}/include/cemsac/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}/cemsac)
install(PROGRAMS ${CEMSAC_PKG_DIR}/bench/bench_update_vs_torch.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

## Tests: plain gtest, no ROS master; one file per header, one executable (links once).
## The allocation test replaces malloc for its whole process, so it gets its own executable.
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_cemsac_core
    ${CEMSAC_PKG_DIR}/test/util/test_blas.cpp
    ${CEMSAC_PKG_DIR}/test/util/test_binary_io.cpp
    ${CEMSAC_PKG_DIR}/test/util/test_checksum.cpp
    ${CEMSAC_PKG_DIR}/test/util/test_thread_team.cpp
    ${CEMSAC_PKG_DIR}/test/nn/test_mlp.cpp
    ${CEMSAC_PKG_DIR}/test/nn/test_gemm_backend.cpp
    ${CEMSAC_PKG_DIR}/test/nn/test_adam.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_action_box.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_gaussian_actor.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_deterministic_actor.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_critic.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_critic_ensemble.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_temperature.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_sac.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_td3.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_replay_buffer.cpp
    ${CEMSAC_PKG_DIR}/test/rl/test_replay_log.cpp
    ${CEMSAC_PKG_DIR}/test/es/test_sep_cem.cpp
  )
  if(TARGET test_cemsac_core)
    target_include_directories(test_cemsac_core PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
    target_link_libraries(test_cemsac_core cemsac_core gtest_main)
  endif()
  catkin_add_gtest(test_cemsac_core_no_alloc ${CEMSAC_PKG_DIR}/test/rl/test_no_alloc.cpp)
  if(TARGET test_cemsac_core_no_alloc)
    target_include_directories(test_cemsac_core_no_alloc PRIVATE ${CEMSAC_ROS_FREE_INCLUDE_DIR})
    target_link_libraries(test_cemsac_core_no_alloc cemsac_core gtest_main)
  endif()
endif()
