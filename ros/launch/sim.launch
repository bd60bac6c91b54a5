<!-- The simulator pair: omniguide_sim_ros as the robot, omniguide_ros running a
     mission on its topics, in sim time. From the clone, after building (docs/robot.md):

       export ROS_PACKAGE_PATH=$PWD:$ROS_PACKAGE_PATH
       roslaunch ros/launch/sim.launch mode:=teach map:=/tmp/route.json
       roslaunch ros/launch/sim.launch mode:=guide map:=/tmp/route.json

     Topic names are RosAria's and a camera driver's, as on the real robot (pioneer.launch). -->
<launch>
  <arg name="mode" default="teach"/>
  <arg name="map" default="/tmp/omniguide_route.json"/>
  <arg name="world" default="$(find omniguide)/config/worlds/straight_short.yaml"/>
  <arg name="camera" default="$(find omniguide)/config/thesis_camera.yaml"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="1.0"/>
  <!-- Sim time runs only as far as omniguide_ros asks: the run does not depend on the load. -->
  <arg name="lockstep" default="true"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="omniguide" type="omniguide_sim_ros" name="sim" output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="phase" value="$(arg mode)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
  </node>

  <node pkg="omniguide" type="omniguide_ros" name="omniguide" output="screen" required="true">
    <param name="mode" value="$(arg mode)"/>
    <param name="map" value="$(arg map)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="summary" value="$(arg map).$(arg mode).summary.json"/>
  </node>
</launch>
