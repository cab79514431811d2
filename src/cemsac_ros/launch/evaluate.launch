<launch>
  <!-- Policy replay: run a trained policy from a run's checkpoint in the env server for N
       deterministic episodes, publishing states on /env/state and /env/episode (rostopic echo
       them), recording those topics in a bag, and printing the returns.
       roslaunch cemsac_ros evaluate.launch checkpoint:=$HOME/.ros/cemsac/RUN.ckpt env:=Hopper-v3 -->
  <arg name="checkpoint" doc="the run's checkpoint (.ckpt, beside its bag)"/>
  <arg name="env" doc="the task of the run (the checkpoint must be of it): a task id, or the run's task file (*.yaml)"/>
  <arg name="policy" default="mean" doc="mean (the CEM mean), elite (the last generation's best individual) or actor (the RL actor; SAC's only policy); actor_stochastic, mean_stochastic (SAC, CEM-SAC): actions sampled from the Gaussian actor"/>
  <arg name="episodes" default="10" doc="number of deterministic episodes"/>
  <!-- (not an empty default: roslaunch lists an arg with an empty default as required) -->
  <arg name="bag" default="auto" doc="output bag of the env server's topics; auto: CHECKPOINT_eval_POLICY.bag"/>
  <arg name="record" default="true" doc="record the bag"/>
  <arg name="contact_forces" default="benchmark" doc="benchmark or computed (see env_server.launch)"/>
  <arg name="num_envs" default="1" doc="env server slots: the episodes run concurrently over them"/>
  <arg name="transport" default="nodelet" doc="nodelet (the env server and the evaluation in one process, cemsac_nodelet_manager; the default) or service (two processes over the env server's services); the same episodes (docs/transport.md)"/>
  <arg name="view" default="false" doc="show the episodes (env slot 0) in rviz, played in real time (view.launch)"/>

  <!-- env:= as the nodes take it: a task id, or a task file as an absolute path (relative: to the
       directory roslaunch was started in). Written out where used rather than as <arg>s of
       their own, which roslaunch's ros-args listing would evaluate without env:= given. -->
  <!-- a typo in env stops roslaunch here with the valid task ids (a bad task file: its message) -->
  <param name="/cemsac/launch_arguments"
         command="$(find cemsac_ros)/check_launch_args evaluate.launch --env-server $(find mujoco_env_server)/env_server 'env:=$(arg env)' --cwd '$(optenv PWD .)' 'transport:=$(arg transport)'"/>

  <!-- transport:=nodelet: one process (the manager) holds both nodelets; the <node> tags below are
       then `nodelet load` clients. The manager ends with the evaluation's exit status. -->
  <arg name="_nodelet" value="$(eval arg('transport') == 'nodelet')"/>
  <node if="$(arg _nodelet)" pkg="cemsac_ros" type="cemsac_nodelet_manager" name="cemsac_manager" output="screen"
        required="true"/>

  <node pkg="$(eval 'nodelet' if arg('_nodelet') else 'mujoco_env_server')"
        type="$(eval 'nodelet' if arg('_nodelet') else 'env_server')"
        args="$(eval 'load mujoco_env_server/EnvServer cemsac_manager' if arg('_nodelet') else '')"
        name="env" output="log">
    <param name="env" value="$(arg env)" unless="$(eval arg('env').endswith(('.yaml', '.yml')))"/>
    <param name="task_file" value="$(eval ((arg('env') if arg('env').startswith('/') else optenv('PWD', '.') + '/' + arg('env')) if arg('env').endswith(('.yaml', '.yml')) else arg('env')))" if="$(eval arg('env').endswith(('.yaml', '.yml')))"/>
    <!-- every parameter set here, so that none is left over from an earlier launch on this master -->
    <param name="num_envs" value="$(arg num_envs)"/>
    <param name="seed" value="0"/>
    <param name="contact_forces" value="$(arg contact_forces)"/>
    <param name="publish_state" value="true"/>
    <param name="view_slot" value="0" if="$(arg view)"/>
    <param name="view_slot" value="-1" unless="$(arg view)"/>
  </node>
  <include file="$(find cemsac_ros)/launch/view.launch" if="$(arg view)"><arg name="env" value="$(arg env)"/></include>
  <node pkg="$(eval 'nodelet' if arg('_nodelet') else 'cemsac_ros')"
        type="$(eval 'nodelet' if arg('_nodelet') else 'cemsac_evaluate')"
        args="$(eval 'load cemsac_ros/Evaluate cemsac_manager' if arg('_nodelet') else '')"
        name="cemsac_evaluate" output="screen" required="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="env" value="$(eval '' if arg('env').endswith(('.yaml', '.yml')) else arg('env'))"/>
    <param name="env_server" value="/env"/>
    <param name="policy" value="$(arg policy)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="bag" value="$(eval '' if arg('bag') in ('', 'auto') else arg('bag'))"/>
    <param name="record" value="$(arg record)"/>
    <param name="realtime" value="$(arg view)"/>
    <param name="transport" value="$(eval 'in_process' if arg('_nodelet') else 'service')"/>
  </node>
</launch>
