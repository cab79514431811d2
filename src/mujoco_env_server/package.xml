<?xml version="1.0"?>
<package format="3">
  <name>mujoco_env_server</name>
  <version>0.1.0</version>
  <description>The Gym MuJoCo benchmark tasks (Hopper-v3 ... HumanoidStandup-v2 and the inverted
    pendulums) on MuJoCo 2.2, as a ROS-free core library and an env server node that serves
    reset/step/batch-step/state services and publishes states and episode summaries, as a
    process of its own or as a nodelet.</description>
  <maintainer email="dev@cemsac.example.org">cemsac developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>cemsac_msgs</depend>
  <depend>cemsac_common</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosbag</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <build_depend>libmujoco-dev</build_depend>
  <build_depend>yaml-cpp</build_depend>
  <exec_depend>yaml-cpp</exec_depend>
  <exec_depend>libmujoco2.2.2</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>gtest</test_depend>
  <exec_depend>rosbash</exec_depend>
  <exec_depend>python3-rospy</exec_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
