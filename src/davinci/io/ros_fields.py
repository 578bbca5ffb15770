"""Planar poses and times as ROS message fields hold them, for both ROS message libraries.

rospy's generated classes (davinci.ros.convert) and rosbags' (davinci.io.bag) build the same
geometry_msgs/Quaternion and time fields; the arithmetic lives here once, free of either library.
"""

from __future__ import annotations

import math


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation by ``yaw`` radians about the z axis."""
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """The rotation about z of a unit quaternion (its yaw in the z-y-x Euler convention)."""
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def seconds_to_stamp(seconds: float) -> tuple[int, int]:
    """(seconds, nanoseconds) of a ROS time, rounded to the nearest nanosecond."""
    nanoseconds = round(seconds * 1e9)
    return nanoseconds // 10**9, nanoseconds % 10**9
