<!-- finst_node on a camera's registered point cloud (docs/ros.md).
     roslaunch finst_ros finst.launch [input:=<topic>] [method:=proposed|location|feature]
       [segmentation:=convex|euclidean] [config:=<JSON file or JSON text>] [sequence:=<folder>]
       [queue_size:=1] [lazy:=false] [jump_back_reset:=1.0] [rviz:=false] [fixed_frame:=<frame of the clouds>] -->
<launch>
  <arg name="input" default="/camera/depth_registered/points"/>
  <arg name="method" default=""/>
  <arg name="segmentation" default=""/>
  <arg name="config" default=""/>
  <arg name="sequence" default=""/>
  <arg name="queue_size" default="1"/>
  <arg name="lazy" default="false"/>
  <arg name="jump_back_reset" default="1.0"/>
  <arg name="rviz" default="false"/>
  <arg name="fixed_frame" default="camera_rgb_optical_frame"/>

  <node pkg="finst_ros" type="finst_node" name="finst" output="screen" required="true">
    <remap from="~input" to="$(arg input)"/>
    <param name="method" type="str" value="$(arg method)"/>
    <param name="segmentation" type="str" value="$(arg segmentation)"/>
    <param name="config" type="str" value="$(arg config)"/>
    <param name="sequence" type="str" value="$(arg sequence)"/>
    <param name="queue_size" type="int" value="$(arg queue_size)"/>
    <param name="lazy" type="bool" value="$(arg lazy)"/>
    <param name="jump_back_reset" type="double" value="$(arg jump_back_reset)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="finst_rviz"
        args="-d $(find finst_ros)/rviz/finst.rviz -f $(arg fixed_frame)"/>
</launch>
