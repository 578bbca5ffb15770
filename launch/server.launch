<launch>
  <!-- The DAvinCi server: roslaunch starts the ROS master (roscore) if none runs, then the
       map-building server and one data collector (a rosbag recorder) per configured robot. -->
  <arg name="store" default="local" doc="local | hdfs: where bags and map versions are kept"/>
  <arg name="backend" default="local" doc="local | hadoop: where FastSLAM map tasks run"/>
  <arg name="robots" default="robot1" doc="comma-separated robot names (topic namespaces)"/>
  <arg name="state_dir" default="$(env HOME)/.davinci" doc="jobs, map cache, spool, local store"/>
  <arg name="hdfs_uri" default="hdfs://127.0.0.1:9000" doc="HDFS for store:=hdfs"/>
  <arg name="hadoop_state_dir" default="" doc="backend:=hadoop: cluster state dir (default: davinci hadoop's)"/>
  <arg name="default_map" default="building"/>
  <arg name="max_concurrent_jobs" default="1"/>
  <arg name="rebuild_after_min" default="0" doc="periodic rebuilds (0 = only on request)"/>
  <arg name="particles" default="30"/>
  <arg name="mode" default="rbpf"/>
  <arg name="tasks" default="1" doc="map tasks (particle islands) per pass: 1 keeps all particles resampling together (the local backend threads it over the cores); more spread a run over a cluster"/>
  <arg name="passes" default="1"/>
  <arg name="resolution" default="" doc="map resolution, m/cell; empty: the engine's default (0.05)"/>
  <arg name="odometry_noise" default="" doc="motion model variances alpha1..alpha4 (Probabilistic Robotics Table 5.6), e.g. '0.01 0.0025 0.0025 0.01'; empty: the engine's default"/>
  <arg name="robot_radius" default="0.2" doc="footprint radius (m) global plans inflate obstacles by"/>
  <arg name="robot_radii" default="" doc="per-robot footprint radii overriding robot_radius, e.g. 'roomba1:0.17,rovio1:0.15'"/>
  <arg name="split_duration" default="60" doc="seconds per recorded bag"/>
  <arg name="split_size_mb" default="256"/>
  <arg name="idle_close" default="10" doc="close an open bag idle this many seconds"/>
  <arg name="http_port" default="8080" doc="HTTP gateway port"/>
  <arg name="http_bind" default="127.0.0.1" doc="HTTP gateway address (0.0.0.0: every interface)"/>
  <arg name="tokens_file" default="" doc="bearer tokens (davinci token create); empty: no gateway"/>
  <arg name="tls_cert" default="" doc="PEM certificate: the gateway serves HTTPS"/>
  <arg name="tls_key" default="" doc="PEM private key of tls_cert"/>

  <node pkg="davinci" type="davinci_server" name="davinci_server" output="screen" required="true">
    <param name="store" value="$(arg store)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="state_dir" value="$(arg state_dir)"/>
    <param name="hdfs_uri" value="$(arg hdfs_uri)"/>
    <param name="hadoop_state_dir" value="$(arg hadoop_state_dir)"/>
    <param name="default_map" value="$(arg default_map)"/>
    <param name="max_concurrent_jobs" value="$(arg max_concurrent_jobs)"/>
    <param name="rebuild_after_min" value="$(arg rebuild_after_min)"/>
    <param name="particles" value="$(arg particles)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="tasks" value="$(arg tasks)"/>
    <param name="passes" value="$(arg passes)"/>
    <param name="resolution" value="$(arg resolution)"/>
    <param name="odometry_noise" value="$(arg odometry_noise)"/>
    <param name="robot_radius" value="$(arg robot_radius)"/>
    <param name="robot_radii" value="$(arg robot_radii)"/>
  </node>

  <node pkg="davinci" type="data_collector" name="data_collector" output="screen" respawn="true">
    <param name="store" value="$(arg store)"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="state_dir" value="$(arg state_dir)"/>
    <param name="hdfs_uri" value="$(arg hdfs_uri)"/>
    <param name="split_duration" value="$(arg split_duration)"/>
    <param name="split_size_mb" value="$(arg split_size_mb)"/>
    <param name="idle_close" value="$(arg idle_close)"/>
  </node>

  <node pkg="davinci" type="http_gateway" name="http_gateway" output="screen" respawn="true"
        unless="$(eval tokens_file == '')">
    <param name="store" value="$(arg store)"/>
    <param name="state_dir" value="$(arg state_dir)"/>
    <param name="hdfs_uri" value="$(arg hdfs_uri)"/>
    <param name="http_port" value="$(arg http_port)"/>
    <param name="http_bind" value="$(arg http_bind)"/>
    <param name="tokens_file" value="$(arg tokens_file)"/>
    <param name="tls_cert" value="$(arg tls_cert)"/>
    <param name="tls_key" value="$(arg tls_key)"/>
  </node>
</launch>
