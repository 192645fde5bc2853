<!-- The agronav navigator on a camera's images:
       roslaunch apps/agronav_ros/launch/agronav.launch image:=/camera/image_raw
     Parameters mirror configs/run.yaml (README, "ROS"); cmd_vel only with
     publish_cmd_vel:=true and a calibrated camera in the config. -->
<launch>
  <arg name="image" default="image"/>
  <arg name="config" default=""/>
  <arg name="publish_cmd_vel" default="false"/>
  <arg name="speed_mps" default="0.5"/>
  <arg name="threads" default="0"/>
  <node pkg="agronav" type="agronav_ros" name="agronav" output="screen">
    <remap from="image" to="$(arg image)"/>
    <param name="config" value="$(arg config)" if="$(eval config != '')"/>
    <param name="publish_cmd_vel" value="$(arg publish_cmd_vel)"/>
    <param name="speed_mps" value="$(arg speed_mps)"/>
    <param name="threads" value="$(arg threads)"/>
  </node>
</launch>
