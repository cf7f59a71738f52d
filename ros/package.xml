<?xml version="1.0"?>
<package format="2">
  <name>finst_ros</name>
  <version>0.1.0</version>
  <description>
    finst in a ROS 1 graph: finst_node reads sensor_msgs/PointCloud2 frames and publishes each point's
    object ID (a labelled PointCloud2 and a 32SC1 label image), a MarkerArray of the objects and their list
    as JSON. Built with plain CMake as part of finst (FINST_BUILD_ROS); see docs/ros.md.
  </description>
  <maintainer email="finst@example.org">the finst authors</maintainer>
  <license>BSD-3-Clause</license>

  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>visualization_msgs</depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
