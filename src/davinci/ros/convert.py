"""Conversion between DAvinCi records and ROS messages, in one place for every node.

``OccupancyMap`` has nav_msgs/OccupancyGrid's layout already (row 0 at the origin, row-major), so
conversion is a reshape; the rest are field-by-field copies.
"""

from __future__ import annotations

import math
from typing import Any

import genpy
import numpy as np
from geometry_msgs.msg import Point, Pose, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid
from std_msgs.msg import Header

from davinci.maps import OccupancyMap


def ros_time(seconds: float) -> genpy.Time:
    nanoseconds = round(seconds * 1e9)
    return genpy.Time(nanoseconds // 10**9, nanoseconds % 10**9)


def pose_from_xy_yaw(x: float, y: float, yaw: float) -> Pose:
    return Pose(Point(x, y, 0.0), Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))


def yaw_of(quaternion: Quaternion) -> float:
    q = quaternion
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def pose_with_covariance(
    pose: np.ndarray, covariance: np.ndarray, stamp: genpy.Time, frame_id: str = "map"
) -> PoseWithCovarianceStamped:
    """A planar pose (x, y, theta) and its (3, 3) covariance as the 6 x 6 (x y z roll pitch yaw)
    of geometry_msgs/PoseWithCovariance, z, roll and pitch left at zero."""
    full = np.zeros((6, 6))
    planar = [0, 1, 5]
    full[np.ix_(planar, planar)] = covariance
    return PoseWithCovarianceStamped(
        header=Header(stamp=stamp, frame_id=frame_id),
        pose=PoseWithCovariance(pose=pose_from_xy_yaw(*pose), covariance=full.ravel().tolist()),
    )


def laser_scan_arrays(scan: Any) -> tuple[np.ndarray, np.ndarray]:
    """(ranges, angles) of a sensor_msgs/LaserScan; readings below range_min are invalid (no
    return), so they become inf as readings beyond range_max are."""
    ranges = np.asarray(scan.ranges, dtype=np.float64)
    angles = scan.angle_min + scan.angle_increment * np.arange(len(ranges))
    return np.where(ranges < scan.range_min, np.inf, ranges), angles


def map_metadata(occ_map: OccupancyMap, stamp: float) -> MapMetaData:
    return MapMetaData(
        map_load_time=ros_time(stamp),
        resolution=occ_map.resolution,
        width=occ_map.width,
        height=occ_map.height,
        origin=pose_from_xy_yaw(*occ_map.origin),
    )


def occupancy_grid(occ_map: OccupancyMap, stamp: float, frame_id: str = "map") -> OccupancyGrid:
    """nav_msgs/OccupancyGrid of a map, stamped ``stamp`` (the map version's creation time)."""
    return OccupancyGrid(
        header=Header(stamp=ros_time(stamp), frame_id=frame_id),
        info=map_metadata(occ_map, stamp),
        data=occ_map.data.ravel().tolist(),
    )


def occupancy_map(grid: OccupancyGrid) -> OccupancyMap:
    """The OccupancyMap of a nav_msgs/OccupancyGrid."""
    info = grid.info
    data = np.asarray(grid.data, dtype=np.int8).reshape(info.height, info.width)
    origin = (info.origin.position.x, info.origin.position.y, yaw_of(info.origin.orientation))
    return OccupancyMap(data, info.resolution, origin)


def fill_message(message: Any, values: dict[str, Any]) -> Any:
    """Set the fields of ``message`` that appear in ``values`` (times as float seconds)."""
    for name, value in values.items():
        current = getattr(message, name)
        setattr(message, name, ros_time(value) if isinstance(current, genpy.Time) else value)
    return message
