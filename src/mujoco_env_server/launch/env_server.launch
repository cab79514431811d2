<launch>
  <!-- One env server: serves ~get_spec, ~reset, ~step, ~step_batch, ~get_state, ~set_state and
       publishes ~state and ~episode under /$(arg name)/. -->
  <arg name="env" doc="task id (the list: rosrun mujoco_env_server env_server --list-tasks) or the absolute path of a task file, *.yaml (docs/task_files.md)"/>
  <arg name="name" default="env" doc="node name, hence the namespace of its services and topics"/>
  <arg name="num_envs" default="1" doc="number of env slots (parallel episodes for ~step_batch)"/>
  <arg name="seed" default="0" doc="root seed of the slots' reset-noise streams (>= 0)"/>
  <arg name="contact_forces" default="benchmark" doc="benchmark (cfrc_ext zero, as published) or computed (mj_rnePostConstraint)"/>
  <arg name="publish_state" default="true" doc="publish ~state once per env step"/>
  <arg name="required" default="false" doc="end the launch when the server exits"/>
  <node pkg="mujoco_env_server" type="env_server" name="$(arg name)" output="screen" required="$(arg required)">
    <param name="env" value="$(arg env)"/>
    <param name="num_envs" value="$(arg num_envs)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="contact_forces" value="$(arg contact_forces)"/>
    <param name="publish_state" value="$(arg publish_state)"/>
  </node>
</launch>
