<launch>
  <!-- The env server and a client that runs a few random-action episodes through its services
       and prints their returns; the launch ends when the client is done. -->
  <arg name="env" default="Hopper-v3" doc="task id (see env_server.launch)"/>
  <arg name="episodes" default="3" doc="number of random episodes"/>
  <arg name="seed" default="0" doc="seed of the resets and of the random actions"/>
  <include file="$(find mujoco_env_server)/launch/env_server.launch">
    <arg name="env" value="$(arg env)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <node pkg="mujoco_env_server" type="random_episodes" name="random_episodes" output="screen" required="true">
    <param name="server" value="/env"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
