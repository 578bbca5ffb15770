<?xml version="1.0"?>
<!--
  What runs for one robot. A robot that runs ROS itself needs nothing here (proxy:=none). For a
  robot that cannot run ROS, the server starts its proxy node, which publishes and subscribes in
  the robot's namespace (/<robot>/odom, /<robot>/cmd_vel, ...) like any ROS robot:

    roslaunch davinci robot.launch robot:=roomba1 proxy:=roomba port:=/dev/rfcomm0
    roslaunch davinci robot.launch robot:=rovio1 proxy:=rovio host:=192.168.10.18 user:=admin password:=...

  `port` is the serial device for a Roomba and the TCP port for a Rovio. See docs/proxies.md.

  With map:=NAME the robot also gets the team's global map from the server (davinci_map_client):
  latched on /<robot>/map for its own navigation stack, refreshed on every new version.

  With localize:=true the robot finds itself on the map once at start-up (davinci_localize): its
  first scan goes to the server's /davinci/localize, with no hint, and map -> <robot>/odom is
  published on the latched /tf_static. localize_map names the map (default: the server's).
-->
<launch>
  <arg name="robot" doc="robot name: the namespace of its topics and tf frames"/>
  <arg name="proxy" default="none" doc="none | roomba | rovio"/>
  <arg name="port" default="" doc="roomba: serial device (/dev/ttyUSB0); rovio: HTTP port (80)"/>
  <!-- Roomba / Create over the Open Interface -->
  <arg name="baud" default="115200" doc="115200 for a Roomba 500, 57600 for a Create"/>
  <arg name="mode" default="safe" doc="safe | full"/>
  <arg name="drive" default="drive" doc="drive (opcode 137) | drive_direct (145)"/>
  <arg name="odometry" default="encoders" doc="encoders (packets 43/44) | distance_angle (19/20)"/>
  <!-- Rovio over its HTTP API -->
  <arg name="host" default="192.168.10.18"/>
  <arg name="user" default=""/>
  <arg name="password" default=""/>
  <arg name="camera_rate" default="5.0" doc="camera frames per second, 0 for none"/>
  <!-- The global map from the DAvinCi server -->
  <arg name="map" default="" doc="map name to fetch from the server; empty: none"/>
  <arg name="map_center_x" default="0"/>
  <arg name="map_center_y" default="0"/>
  <arg name="map_radius" default="0" doc="metres around the centre; 0: the whole map"/>
  <!-- Localization on the global map at start-up -->
  <arg name="localize" default="false" doc="true: localize once and publish map -> odom"/>
  <arg name="localize_map" default="$(arg map)" doc="NAME or NAME@VERSION; empty: the server's default"/>
  <arg name="laser_offset" default="0 0 0" doc="x y theta of the laser on base_link"/>
  <arg name="localize_attempts" default="5" doc="scans tried before giving up"/>

  <node if="$(eval proxy == 'roomba')" pkg="davinci" type="roomba_proxy"
        name="$(arg robot)_proxy" output="screen" respawn="true" respawn_delay="2">
    <param name="robot" value="$(arg robot)"/>
    <param if="$(eval port != '')" name="port" value="$(arg port)"/>
    <param name="baud" value="$(arg baud)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="drive" value="$(arg drive)"/>
    <param name="odometry" value="$(arg odometry)"/>
  </node>

  <node if="$(eval proxy == 'rovio')" pkg="davinci" type="rovio_proxy"
        name="$(arg robot)_proxy" output="screen" respawn="true" respawn_delay="2">
    <param name="robot" value="$(arg robot)"/>
    <param name="host" value="$(arg host)"/>
    <param if="$(eval port != '')" name="port" value="$(arg port)"/>
    <param name="user" value="$(arg user)"/>
    <param name="password" value="$(arg password)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
  </node>

  <group if="$(eval map != '')" ns="$(arg robot)">
    <node pkg="davinci" type="davinci_map_client" name="map_client" output="screen">
      <param name="map_name" value="$(arg map)"/>
      <param name="center_x" value="$(arg map_center_x)"/>
      <param name="center_y" value="$(arg map_center_y)"/>
      <param name="radius" value="$(arg map_radius)"/>
      <param name="frame_id" value="map"/>
    </node>
  </group>

  <node if="$(arg localize)" pkg="davinci" type="davinci_localize" name="$(arg robot)_localize"
        output="screen">
    <param name="robot" value="$(arg robot)"/>
    <param name="map_name" value="$(arg localize_map)"/>
    <param name="laser_offset" value="$(arg laser_offset)"/>
    <param name="attempts" value="$(arg localize_attempts)"/>
  </node>
</launch>
