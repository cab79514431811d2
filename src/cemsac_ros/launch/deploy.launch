<launch>
  <!-- Deployment without a trainer: a trained policy (policy_node, from a run's checkpoint)
       drives an env server's episodes through drive_env, as a robot's controller would drive a
       robot: observation -> policy_node -> action -> ~step. Prints each episode's return, length
       and seed; with the seeds cemsac_evaluate printed, the returns are evaluate.launch's.
       roslaunch cemsac_ros deploy.launch checkpoint:=$HOME/.ros/cemsac/RUN.ckpt env:=Hopper-v3
       On a robot of your own, start policy_node alone (docs/deploy.md). -->
  <arg name="checkpoint" doc="the run's checkpoint (.ckpt, beside its bag)"/>
  <arg name="env" doc="the task the run trained on: a task id, or its task file (*.yaml; relative: to the directory roslaunch was started in)"/>
  <arg name="policy" default="auto" doc="mean, elite or actor; auto: actor for SAC, mean otherwise"/>
  <arg name="episodes" default="3" doc="number of episodes"/>
  <arg name="seeds" default="[]" doc="the episodes' reset seeds, one per episode (&quot;[3, 17]&quot;, as cemsac_evaluate prints them); []: 0, 1, 2, ..."/>
  <arg name="mode" default="topic" doc="topic (policy_node's ~observation and ~action) or service (its ~act)"/>
  <arg name="contact_forces" default="benchmark" doc="benchmark or computed (see env_server.launch)"/>
  <arg name="view" default="false" doc="show the episodes in rviz, in real time (view.launch)"/>

  <param name="/cemsac/launch_arguments"
         command="$(find cemsac_ros)/check_launch_args deploy.launch --env-server $(find mujoco_env_server)/env_server 'env:=$(arg env)' --cwd '$(optenv PWD .)'"/>

  <node pkg="mujoco_env_server" type="env_server" name="env" output="log">
    <!-- a task id, or a task file as an absolute path (see evaluate.launch) -->
    <param name="env" value="$(arg env)" unless="$(eval arg('env').endswith(('.yaml', '.yml')))"/>
    <param name="task_file" value="$(eval ((arg('env') if arg('env').startswith('/') else optenv('PWD', '.') + '/' + arg('env')) if arg('env').endswith(('.yaml', '.yml')) else arg('env')))" if="$(eval arg('env').endswith(('.yaml', '.yml')))"/>
    <param name="num_envs" value="1"/>
    <param name="seed" value="0"/>
    <param name="contact_forces" value="$(arg contact_forces)"/>
    <param name="publish_state" value="true"/>
    <param name="view_slot" value="0" if="$(arg view)"/>
    <param name="view_slot" value="-1" unless="$(arg view)"/>
  </node>
  <include file="$(find cemsac_ros)/launch/view.launch" if="$(arg view)"><arg name="env" value="$(arg env)"/></include>
  <node pkg="cemsac_ros" type="policy_node" name="policy" output="screen" required="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="policy" value="$(eval '' if arg('policy') == 'auto' else arg('policy'))"/>
    <param name="env_server" value=""/>
  </node>
  <node pkg="cemsac_ros" type="drive_env" name="drive_env" output="screen" required="true">
    <param name="env_server" value="/env"/>
    <param name="policy" value="/policy"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <!-- text: a seed has up to 63 bits, the parameter server's integers 32 -->
    <param name="seeds" type="str" value="$(arg seeds)"/>
  </node>
</launch>
