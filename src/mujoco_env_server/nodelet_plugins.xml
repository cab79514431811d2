<library path="lib/libmujoco_env_server_nodelet">
  <class name="mujoco_env_server/EnvServer" type="cemsac::env::EnvServerNodelet" base_class_type="nodelet::Nodelet">
    <description>The env server (the same node as the env_server executable, same parameters, services and
      topics) as a nodelet; a trainer nodelet in the same manager calls it in-process.</description>
  </class>
</library>
