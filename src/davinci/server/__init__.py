"""The DAvinCi server: the job queue, map versions and builds (core), and its ROS node."""
