<?xml version="1.0"?>
<package format="3">
  <name>cemsac_ros</name>
  <version>0.1.0</version>
  <description>CEM-SAC (cross-entropy method + soft actor-critic) and its baselines SAC, CEM and
    CEM-TD3: a ROS-free learning core on Eigen/OpenBLAS, the cemsac_trainer node that trains
    through the MuJoCo env server, launch files, configuration, and rospy analysis tools.</description>
  <maintainer email="dev@cemsac.example.org">cemsac developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>cemsac_msgs</depend>
  <depend>mujoco_env_server</depend>
  <depend>cemsac_common</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <build_depend>eigen</build_depend>
  <build_depend>libopenblas-dev</build_depend>
  <exec_depend>python3-rospy</exec_depend>
  <exec_depend>python3-rosbag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <!-- seeing the robot: rviz (view.launch), MuJoCo's renderer off-screen and ffmpeg (videos) -->
  <!-- the view's messages: rviz shows them, test_bag_replay.py reads TF; no C++ here uses them -->
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-tf2-ros</exec_depend>
  <exec_depend>ffmpeg</exec_depend>
  <build_depend>libosmesa6-dev</build_depend>
  <exec_depend>libosmesa6</exec_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>x11-utils</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
