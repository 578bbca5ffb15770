"""Grid-based FastSLAM: the models, the particle islands, and the map/reduce records (no ROS, no
Hadoop). See docs/slam.md."""
