<launch>
  <!-- Replay a run bag on ROS topics and plot it live; or (view:=true) replay the robot of a bag of
       env states (evaluate.launch's bag, or any recording of an env server's ~state) in rviz.

       roslaunch cemsac_ros replay.launch bag:=$PWD/run.bag rate:=50

       rosbag play re-publishes the run topics of the bag (/cemsac/config, /cemsac/fitness,
       /cemsac/learning_curve, /cemsac/status, /cemsac/episode, /cemsac/run_end), so that
       `rostopic echo` and other tools see the run again. live_plot subscribes to all six,
       and the player waits until every topic it plays has a subscriber (wait-for-subscribers),
       so no message is published before live_plot listens. live_plot re-renders the PNG
       `output` as messages arrive and once more when the replay ends; the launch stops when
       the bag has been played (the player is required).

       roslaunch cemsac_ros replay.launch bag:=$HOME/.ros/cemsac/RUN_eval_mean.bag view:=true

       view:=true: rosbag play publishes the bag's /env/state with its clock (use_sim_time), state_view
       places the task's model at each recorded qpos (forward kinematics, no stepping) and publishes
       TF and markers, and rviz shows them (view.launch); the launch stays up on the last pose after the
       bag (keep_alive:=false ends it with the bag). Timing is rosbag play's: rate:=0.5 plays at
       half speed, play_args:='-s 5' starts 5 s in, play_args:='-l' loops, and
       `rosservice call /player/pause_playback true|false` pauses and resumes. The task is read from the bag (/cemsac/evaluated_run); give
       env:= for a bag without it. -->

  <arg name="bag" doc="the run bag to replay (required; give an absolute path: nodes run in ~/.ros)"/>
  <arg name="output" default="$(env HOME)/.ros/cemsac/replay.png"
       doc="the PNG that live_plot writes and keeps updating"/>
  <arg name="rate" default="1.0"
       doc="playback speed factor (rosbag play -r); the bag keeps the run's timing, so a 1e6-step run lasts hours at 1"/>
  <arg name="delay" default="0.2"
       doc="seconds rosbag play sleeps after advertising, for subscribers other than live_plot (rosbag play -d)"/>
  <arg name="period" default="2.0" doc="seconds between re-renders of the PNG"/>
  <arg name="fitness" default="true" doc="scatter every individual's fitness (/cemsac/fitness) behind the curve"/>
  <arg name="topics" default="/cemsac/config /cemsac/fitness /cemsac/learning_curve /cemsac/status /cemsac/episode /cemsac/run_end"
       doc="topics to play (rosbag play --topics); keep each one subscribed by live_plot, or the player waits for a subscriber forever"/>
  <arg name="play_args" default=""
       doc="further rosbag play options, for example '-s 60' (start 60 s in) or '-q' (no progress line)"/>
  <arg name="view" default="false" doc="replay the robot of a bag of env states (/env/state) in rviz instead of plotting a run"/>
  <arg name="env" default="" doc="view:=true: the task of the bag; empty: read from the bag"/>
  <arg name="slot" default="0" doc="view:=true: the env slot to show"/>
  <arg name="rviz" default="true" doc="view:=true: start rviz (false: only publish TF and markers)"/>
  <arg name="keep_alive" default="true" doc="view:=true: stay up after the bag ended, showing its last pose (Ctrl-C ends); false: end with the bag"/>
  <arg name="_keep" value="-k" if="$(arg keep_alive)"/>
  <arg name="_keep" value="" unless="$(arg keep_alive)"/>

  <group unless="$(arg view)">
    <node pkg="rosbag" type="play" name="player" required="true" output="screen"
          args="--wait-for-subscribers -r $(arg rate) -d $(arg delay) $(arg play_args) $(arg bag) --topics $(arg topics)"/>

    <!-- required too: if live_plot dies, the player would wait for its subscriptions forever -->
    <node pkg="cemsac_ros" type="live_plot" name="live_plot" required="true" output="screen">
      <param name="output" value="$(arg output)"/>
      <param name="period" value="$(arg period)"/>
      <param name="fitness" value="$(arg fitness)"/>
    </node>
  </group>

  <group if="$(arg view)">
    <!-- the bag's clock: rviz resets its TF buffer when a seek or a loop jumps back in time -->
    <param name="use_sim_time" value="true"/>
    <node pkg="rosbag" type="play" name="player" required="true" output="screen"
          args="--clock --wait-for-subscribers $(arg _keep) -r $(arg rate) -d $(arg delay) $(arg play_args) $(arg bag) --topics /env/state"/>
    <node pkg="mujoco_env_server" type="state_view" name="state_view" required="true" output="screen">
      <param name="bag" value="$(arg bag)"/>
      <param name="env" value="$(arg env)"/>
      <param name="slot" value="$(arg slot)"/>
      <param name="state_topic" value="/env/state"/>
    </node>
    <include file="$(find cemsac_ros)/launch/view.launch" if="$(arg rviz)">
      <arg name="env" value="$(arg env)"/>
      <arg name="markers" value="/state_view/view_markers"/>
    </include>
  </group>
</launch>
