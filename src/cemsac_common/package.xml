<?xml version="1.0"?>
<package format="3">
  <name>cemsac_common</name>
  <version>0.1.0</version>
  <description>What both cemsac_ros and mujoco_env_server build on without depending on each
    other: the explicit, reproducible random number streams and the strict reader of the nodes'
    ROS parameters (header-only, no ROS, no MuJoCo), the registry that nodelets in one process
    share (env servers by name, running trainers), and, for the benchmark commands of both
    packages only, process helpers (not installed).</description>
  <maintainer email="dev@cemsac.example.org">cemsac developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <test_depend>gtest</test_depend>
  <test_depend>xmlrpcpp</test_depend>
</package>
