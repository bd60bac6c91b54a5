<?xml version="1.0"?>
<!-- Makes the clone a ROS 1 package named omniguide, so roslaunch finds omniguide_ros and
     omniguide_sim_ros in its build tree (ros/launch/*.launch; docs/robot.md): put the clone on
     ROS_PACKAGE_PATH. The build is CMake's, not catkin's. -->
<package format="2">
  <name>omniguide</name>
  <version>0.1.0</version>
  <description>A robot guide dog with a two-mirror omni-camera and a sonar ring.</description>
  <maintainer email="omniguide@example.org">omniguide</maintainer>
  <license>unspecified</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>rosbag_storage</depend>
</package>
