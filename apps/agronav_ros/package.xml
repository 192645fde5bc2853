<?xml version="1.0"?>
<!-- Makes the installed node a ROS package for roslaunch and rosrun
     (ROS_PACKAGE_PATH=<prefix>/share: README, "ROS"). -->
<package format="2">
  <name>agronav</name>
  <version>0.1.0</version>
  <description>Crop-row navigation from one RGB camera: the agronav navigator as a ROS 1 node.</description>
  <maintainer email="agronav@localhost">agronav</maintainer>
  <license>unspecified</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>cv_bridge</depend>
</package>
