<!-- A real Pioneer 3-DX (docs/robot.md says how to bring it up and what to check
     first): RosAria for the base and its sonar ring, a camera driver publishing the
     omni-camera's frames on /camera/image_raw, and omniguide_ros on their topics.

       export ROS_PACKAGE_PATH=$PWD:$ROS_PACKAGE_PATH
       roslaunch ros/launch/pioneer.launch mode:=teach map:=$HOME/route.json
       roslaunch ros/launch/pioneer.launch mode:=guide map:=$HOME/route.json

     RosAria (https://github.com/amor-ros-pkg/rosaria) and the camera driver are not Debian
     packages: build them in a catkin workspace and source it first. Any driver that publishes
     sensor_msgs/Image (bgr8, rgb8 or mono8) works; set camera_driver / camera_type. -->
<launch>
  <arg name="mode" default="teach"/>
  <arg name="map"/>
  <arg name="camera" default="$(find omniguide)/config/thesis_camera.yaml"/>
  <arg name="calibration" default=""/>
  <arg name="port" default="/dev/ttyUSB0"/>
  <arg name="camera_driver" default="cv_camera"/>
  <arg name="camera_type" default="cv_camera_node"/>
  <arg name="start_curb_distance" default="1.0"/>
  <arg name="sidewalk_width" default="3.0"/>
  <arg name="record" default="false"/>

  <node pkg="rosaria" type="RosAria" name="RosAria" output="screen" required="true">
    <param name="port" value="$(arg port)"/>
  </node>

  <node pkg="$(arg camera_driver)" type="$(arg camera_type)" name="camera" output="screen">
    <remap from="~image_raw" to="/camera/image_raw"/>
    <param name="image_width" value="1600"/>
    <param name="image_height" value="1200"/>
  </node>

  <node pkg="omniguide" type="omniguide_ros" name="omniguide" output="screen" required="true">
    <param name="mode" value="$(arg mode)"/>
    <param name="map" value="$(arg map)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="calibration" value="$(arg calibration)"/>
    <param name="start_curb_distance" value="$(arg start_curb_distance)"/>
    <param name="sidewalk_width" value="$(arg sidewalk_width)"/>
    <param name="summary" value="$(arg map).$(arg mode).summary.json"/>
    <param name="wait_for_recorder" value="$(arg record)"/>
  </node>

  <!-- What `omniguide replay` needs: the camera topic and the node's inputs. -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="recorder" output="screen"
        args="--buffsize=2048 -o $(arg map).$(arg mode) /camera/image_raw /omniguide/inputs"/>
</launch>
