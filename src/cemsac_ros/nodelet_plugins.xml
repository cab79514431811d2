<library path="lib/libcemsac_ros_nodelets">
  <class name="cemsac_ros/Trainer" type="cemsac::node::TrainerNodelet" base_class_type="nodelet::Nodelet">
    <description>cemsac_trainer (the same node as the executable: parameters, topics, bag, checkpoints) as a
      nodelet; beside an env server nodelet in the same manager it steps the env in-process.</description>
  </class>
  <class name="cemsac_ros/Evaluate" type="cemsac::node::EvaluateNodelet" base_class_type="nodelet::Nodelet">
    <description>cemsac_evaluate (a trained policy from a checkpoint, its episodes recorded in a bag) as a
      nodelet; beside an env server nodelet in the same manager it steps the env in-process.</description>
  </class>
  <class name="cemsac_ros/Policy" type="cemsac::node::PolicyNodelet" base_class_type="nodelet::Nodelet">
    <description>policy_node (a trained policy from a checkpoint on ~act and ~observation to ~action) as a
      nodelet; beside a robot driver nodelet in the same manager, observations and actions pass without a copy.</description>
  </class>
</library>
