# The workspace's compile options, in one place: C++17, Release by default, warnings on, and
# never -ffast-math (the trainer's NaN checks and the env server's divergence checks depend on
# NaN semantics). cemsac_common includes it itself; as its catkin CFG_EXTRAS it reaches every
# package that finds cemsac_common (find_package(catkin COMPONENTS ... cemsac_common)), before
# that package defines any target.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
