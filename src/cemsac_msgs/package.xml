<?xml version="1.0"?>
<package format="3">
  <name>cemsac_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services of cemsac: the env server's contract (spec, reset, step,
    batch step, state) and the trainer's topics (fitness, learning curve, status, run config).</description>
  <maintainer email="dev@cemsac.example.org">cemsac developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
