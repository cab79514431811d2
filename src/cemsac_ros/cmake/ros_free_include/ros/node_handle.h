// Stands in for <ros/node_handle.h> on the include path of the ROS-free learning core (cmake/core.cmake).
#error \
    "<ros/node_handle.h> in the learning core: cemsac_core, its tests and benchmarks stay ROS-free; put ROS code in src/node (cemsac_node) and pass plain data to the core"
