<launch>
  <!-- Train an agent: the MuJoCo env server and the cemsac_trainer node. The launch ends (exit 0)
       when the trainer reaches its budget; Ctrl-C stops it cleanly (bag closed, checkpoint of the
       last generation kept; resume:=true continues).
       roslaunch cemsac_ros train.launch env:=Ant-v3
       rostopic echo /cemsac/fitness -->
  <arg name="env" default="InvertedPendulum-v2"
       doc="task id (the list: rosrun mujoco_env_server env_server --list-tasks; the default, InvertedPendulum-v2, trains to its maximum return in a few minutes) or a task file, *.yaml, absolute or relative to the current directory (your robot: docs/task_files.md)"/>
  <arg name="algo" default="cem_sac" doc="cem_sac (the method), or a baseline: sac, cem, cem_td3"/>
  <arg name="profile" default="reference_code" doc="reference_code (the published code's defaults, budget rule and update switch; the default; not known to be what produced Table III, see docs/deviations.md) or paper (the paper's text and Table II)"/>
  <arg name="seed" default="0" doc="root seed of the run (>= 0)"/>
  <!-- (not empty defaults: roslaunch lists an arg with an empty default as required) -->
  <arg name="budget" default="config" doc="interaction steps; config: the configuration's (1e6, or config/tasks/ENV.yaml's)"/>
  <arg name="bag" default="auto" doc="run bag path; auto: ~/.ros/cemsac/ENV_ALGO_sSEED_TIME.bag (its checkpoint .ckpt sits beside it)"/>
  <arg name="record" default="true" doc="record the run bag"/>
  <arg name="resume" default="false" doc="continue from the checkpoint of bag:= (or of the newest run of env, algo and seed)"/>
  <arg name="overwrite" default="false" doc="a fresh run (resume:=false) may replace an earlier run's bag, checkpoint and replay log at its bag:= (otherwise it refuses, naming them)"/>
  <arg name="keep_checkpoint_every" default="0" doc="keep the checkpoint at every multiple of this many counted steps in RUN.policies/ (policies to evaluate along the run; 0: keep only the latest)"/>
  <arg name="num_envs" default="5" doc="env server slots: the population is evaluated concurrently over them"/>
  <arg name="threads" default="1" doc="threads per gradient update (2 on a 2-core machine, if the env server is idle meanwhile)"/>
  <arg name="contact_forces" default="benchmark" doc="benchmark (cfrc_ext zero, as published) or computed (mj_rnePostConstraint)"/>
  <arg name="config" default="$(find cemsac_ros)/config/empty.yaml" doc="a YAML file of hyperparameter overrides, loaded last"/>
  <arg name="env_timeout" default="60" doc="seconds the trainer waits for a vanished env server"/>
  <arg name="transport" default="nodelet" doc="nodelet (the env server and the trainer in one process, cemsac_nodelet_manager: env steps are in-process calls, no service round trip; the default) or service (two processes over the env server's services); same runs, bit for bit (docs/transport.md)"/>
  <arg name="view" default="false" doc="show env slot 0 in rviz while training (view.launch; TF and markers at the task's real-time rate)"/>

  <!-- env:= as the nodes take it: a task id, or a task file as an absolute path (the nodes run in
       ~/.ros, so a relative path is taken relative to the directory roslaunch was started in) -->
  <arg name="_task_file" value="$(eval arg('env').endswith(('.yaml', '.yml')))"/>
  <arg name="_env" value="$(eval (arg('env') if arg('env').startswith('/') else optenv('PWD', '.') + '/' + arg('env')) if arg('_task_file') else arg('env'))"/>

  <!-- Before anything uses them: a typo in algo, profile or env stops roslaunch here with a message
       naming the argument and the valid values (not later as a missing YAML file). -->
  <param name="/cemsac/launch_arguments"
         command="$(find cemsac_ros)/check_launch_args train.launch --env-server $(find mujoco_env_server)/env_server --trainer $(find cemsac_ros)/cemsac_trainer 'algo:=$(arg algo)' 'profile:=$(arg profile)' 'env:=$(arg env)' --cwd '$(optenv PWD .)' 'transport:=$(arg transport)'"/>

  <!-- transport:=nodelet: one process (the manager) holds both nodelets; the two <node> tags below
       then are `nodelet load` clients, whose parameters are the nodelets' own. The manager ends
       with the trainer's exit status (required: its end ends the launch). -->
  <arg name="_nodelet" value="$(eval arg('transport') == 'nodelet')"/>
  <node if="$(arg _nodelet)" pkg="cemsac_ros" type="cemsac_nodelet_manager" name="cemsac_manager" output="screen"
        required="true"/>

  <node pkg="$(eval 'nodelet' if arg('_nodelet') else 'mujoco_env_server')"
        type="$(eval 'nodelet' if arg('_nodelet') else 'env_server')"
        args="$(eval 'load mujoco_env_server/EnvServer cemsac_manager' if arg('_nodelet') else '')"
        name="env" output="log" respawn="false">
    <param name="env" value="$(arg env)" unless="$(arg _task_file)"/>
    <param name="task_file" value="$(arg _env)" if="$(arg _task_file)"/>
    <param name="num_envs" value="$(arg num_envs)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="contact_forces" value="$(arg contact_forces)"/>
    <param name="publish_state" value="true"/>
    <param name="view_slot" value="0" if="$(arg view)"/>
    <param name="view_slot" value="-1" unless="$(arg view)"/>
  </node>
  <include file="$(find cemsac_ros)/launch/view.launch" if="$(arg view)"><arg name="env" value="$(arg env)"/></include>

  <node pkg="$(eval 'nodelet' if arg('_nodelet') else 'cemsac_ros')"
        type="$(eval 'nodelet' if arg('_nodelet') else 'cemsac_trainer')"
        args="$(eval 'load cemsac_ros/Trainer cemsac_manager' if arg('_nodelet') else '')"
        name="cemsac_trainer" output="screen" required="true">
    <rosparam command="load" file="$(find cemsac_ros)/config/$(arg algo)_$(arg profile).yaml"/>
    <!-- the per-task overrides of a built-in task; a task file's task has none (use config:=) -->
    <rosparam command="load" file="$(find cemsac_ros)/config/tasks/$(arg env).yaml" unless="$(arg _task_file)"/>
    <rosparam command="load" file="$(arg config)"/>
    <param name="algo" value="$(arg algo)"/>
    <param name="profile" value="$(arg profile)"/>
    <!-- the server's task (a task file names its own id, which the trainer takes from the server) -->
    <param name="env" value="$(eval '' if arg('_task_file') else arg('env'))"/>
    <param name="env_server" value="/env"/>
    <param name="transport" value="$(eval 'in_process' if arg('_nodelet') else 'service')"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="budget" value="$(arg budget)" type="int" unless="$(eval arg('budget') in ('', 'config'))"/>
    <param name="bag" value="$(eval '' if arg('bag') in ('', 'auto') else arg('bag'))"/>
    <param name="record" value="$(arg record)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="overwrite" value="$(arg overwrite)"/>
    <param name="keep_checkpoint_every" value="$(arg keep_checkpoint_every)" type="int"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="env_timeout" value="$(arg env_timeout)"/>
  </node>
</launch>
