<launch>
  <!-- rviz on the MuJoCo robot: the body frames on /tf and the geoms as markers, from an env server
       started with view_slot:=N (train.launch / evaluate.launch view:=true do that) or from
       state_view replaying a bag (replay.launch view:=true).
       roslaunch cemsac_ros view.launch                 (beside a running env server with _view_slot:=0)
       roslaunch cemsac_ros view.launch env:=InvertedPendulum-v2
       The saved config (config/rviz/view.rviz) has the fixed frame "world", the markers, the TF
       display (off; tick it to see the frames) and a camera that follows the torso (the cart for
       the pendulums). -->
  <arg name="env" default="" doc="the task shown: picks the camera target (the cart for the pendulums, else the torso)"/>
  <arg name="config" default="$(eval find('cemsac_ros') + '/config/rviz/' + ('view_pendulum' if 'Pendulum' in arg('env') else 'view') + '.rviz')"
       doc="the rviz config file"/>
  <arg name="markers" default="/env/view_markers" doc="the MarkerArray topic of the robot (an env server's ~view_markers)"/>
  <arg name="required" default="false" doc="end the whole launch when rviz is closed"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" required="$(arg required)" output="log">
    <remap from="/env/view_markers" to="$(arg markers)"/>
  </node>
</launch>
