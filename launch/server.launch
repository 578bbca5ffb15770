<launch>
  <!-- The DAvinCi server: roslaunch starts the ROS master (roscore) if none runs, then the
       map-building server and one data collector (a rosbag recorder) per configured robot. -->
  <arg name="store" default="local" doc="local | hdfs: where bags and map versions are kept"/>
  <arg name="backend" default="local" doc="local | hadoop: where FastSLAM map tasks run"/>
  <arg name="robots" default="robot1" doc="comma-separated robot names (topic namespaces)"/>
  <arg name="state_dir" default="$(env HOME)/.davinci" doc="jobs, map cache, spool, local store"/>
  <arg name="hdfs_uri" default="" doc="HDFS for store:=hdfs, hdfs://HOST:PORT; empty: the NameNode of the cluster in hadoop_state_dir"/>
  <arg name="hadoop_state_dir" default="" doc="store:=hdfs, backend:=hadoop: cluster state dir (default: davinci hadoop's, $DAVINCI_HADOOP_STATE or ~/.davinci/hadoop)"/>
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
  <!-- Limits (docs/server.md): checked before any work; a request beyond one is refused naming it. -->
  <arg name="max_robots_per_job" default="16"/>
  <arg name="max_bags_per_job" default="2000"/>
  <arg name="max_particles" default="500"/>
  <arg name="max_passes" default="10"/>
  <arg name="max_tasks" default="64"/>
  <arg name="max_map_cells" default="64000000" doc="cells of a job's map (odometry extent + laser range)"/>
  <arg name="max_odometry_jump_m" default="5.0" doc="odometry step between two scans; bags beyond are refused"/>
  <arg name="max_region_cells" default="16000000" doc="cells of one map-region request"/>
  <arg name="max_json_depth" default="32" doc="nesting of a JSON request body"/>
  <arg name="max_number_digits" default="40" doc="digits of a number in a JSON request body"/>
  <arg name="ros_timeout_s" default="30" doc="gateway: longest wait for one ROS call (then 504)"/>
  <arg name="upload_idle_timeout_s" default="30" doc="gateway: drop an upload silent this long"/>
  <arg name="rate_per_s" default="50" doc="gateway: requests per second per token, sustained"/>
  <arg name="rate_burst" default="200" doc="gateway: requests a token may send at once"/>

  <!-- respawned when it dies (even of SIGKILL): it re-queues the jobs it had not finished -->
  <node pkg="davinci" type="davinci_server" name="davinci_server" output="screen" respawn="true"
        respawn_delay="1">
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
    <param name="max_robots_per_job" value="$(arg max_robots_per_job)"/>
    <param name="max_bags_per_job" value="$(arg max_bags_per_job)"/>
    <param name="max_particles" value="$(arg max_particles)"/>
    <param name="max_passes" value="$(arg max_passes)"/>
    <param name="max_tasks" value="$(arg max_tasks)"/>
    <param name="max_map_cells" value="$(arg max_map_cells)"/>
    <param name="max_odometry_jump_m" value="$(arg max_odometry_jump_m)"/>
    <param name="max_region_cells" value="$(arg max_region_cells)"/>
    <param name="max_json_depth" value="$(arg max_json_depth)"/>
    <param name="max_number_digits" value="$(arg max_number_digits)"/>
    <param name="robot_radius" value="$(arg robot_radius)"/>
    <param name="robot_radii" value="$(arg robot_radii)"/>
  </node>

  <node pkg="davinci" type="data_collector" name="data_collector" output="screen" respawn="true">
    <param name="store" value="$(arg store)"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="state_dir" value="$(arg state_dir)"/>
    <param name="hdfs_uri" value="$(arg hdfs_uri)"/>
    <param name="hadoop_state_dir" value="$(arg hadoop_state_dir)"/>
    <param name="split_duration" value="$(arg split_duration)"/>
    <param name="split_size_mb" value="$(arg split_size_mb)"/>
    <param name="idle_close" value="$(arg idle_close)"/>
  </node>

  <node pkg="davinci" type="http_gateway" name="http_gateway" output="screen" respawn="true"
        unless="$(eval tokens_file == '')">
    <param name="store" value="$(arg store)"/>
    <param name="state_dir" value="$(arg state_dir)"/>
    <param name="hdfs_uri" value="$(arg hdfs_uri)"/>
    <param name="hadoop_state_dir" value="$(arg hadoop_state_dir)"/>
    <param name="http_port" value="$(arg http_port)"/>
    <param name="http_bind" value="$(arg http_bind)"/>
    <param name="tokens_file" value="$(arg tokens_file)"/>
    <param name="tls_cert" value="$(arg tls_cert)"/>
    <param name="tls_key" value="$(arg tls_key)"/>
    <param name="default_map" value="$(arg default_map)"/>
    <param name="ros_timeout_s" value="$(arg ros_timeout_s)"/>
    <param name="upload_idle_timeout_s" value="$(arg upload_idle_timeout_s)"/>
    <param name="rate_per_s" value="$(arg rate_per_s)"/>
    <param name="rate_burst" value="$(arg rate_burst)"/>
    <param name="max_robots_per_job" value="$(arg max_robots_per_job)"/>
    <param name="max_bags_per_job" value="$(arg max_bags_per_job)"/>
    <param name="max_particles" value="$(arg max_particles)"/>
    <param name="max_passes" value="$(arg max_passes)"/>
    <param name="max_tasks" value="$(arg max_tasks)"/>
    <param name="max_map_cells" value="$(arg max_map_cells)"/>
    <param name="max_odometry_jump_m" value="$(arg max_odometry_jump_m)"/>
    <param name="max_region_cells" value="$(arg max_region_cells)"/>
    <param name="max_json_depth" value="$(arg max_json_depth)"/>
    <param name="max_number_digits" value="$(arg max_number_digits)"/>
  </node>
</launch>
