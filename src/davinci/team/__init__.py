"""The team map: several robots' FastSLAM runs registered into one frame and refined together.

Each robot batch is mapped on its own, in its own odometry frame (an ordinary FastSLAM map task);
the reduce places every batch in one global map (global scan-to-map registration of local
submaps, :mod:`davinci.team.alignment`), optimises all robots' poses jointly in one pose graph
(:mod:`davinci.team.posegraph`, GTSAM) and renders the map from the optimised poses
(:mod:`davinci.team.fusion`). A base map (an earlier version) is one more, fixed, member of the
team: new batches refine it. No ROS, no Hadoop here.
"""
