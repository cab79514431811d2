## Core: the ROS-free learning library (filled in by the learning-core work).
