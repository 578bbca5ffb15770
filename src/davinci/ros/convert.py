"""Conversion between DAvinCi records and ROS messages, in one place for every node.

``OccupancyMap`` has nav_msgs/OccupancyGrid's layout already (row 0 at the origin, row-major), so
conversion is a reshape; the rest are field-by-field copies.
"""

from __future__ import annotations

import math
from typing import Any

import genpy
import numpy as np
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid, Path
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


def path_message(points: np.ndarray, final_yaw: float, stamp: float, frame_id: str = "map") -> Path:
    """nav_msgs/Path through (N, 2) points, each pose facing the next one, the last ``final_yaw``
    (the goal's heading, as navfn keeps it)."""
    header = Header(stamp=ros_time(stamp), frame_id=frame_id)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    steps = np.diff(points, axis=0)
    yaws = np.append(np.arctan2(steps[:, 1], steps[:, 0]), final_yaw)[: len(points)]
    # Positional message constructors: a plan has one pose per cell, thousands in a batch.
    poses = [
        PoseStamped(header, Pose(Point(x, y, 0.0), Quaternion(0.0, 0.0, qz, qw)))
        for (x, y), qz, qw in zip(
            points.tolist(), np.sin(yaws / 2).tolist(), np.cos(yaws / 2).tolist(), strict=True
        )
    ]
    return Path(header=header, poses=poses)


def path_points(path: Path) -> np.ndarray:
    """(N, 2) x, y of a nav_msgs/Path's poses."""
    return np.array(
        [(pose.pose.position.x, pose.pose.position.y) for pose in path.poses], dtype=np.float64
    ).reshape(-1, 2)


def fill_message(message: Any, values: dict[str, Any]) -> Any:
    """Set the fields of ``message`` that appear in ``values`` (times as float seconds)."""
    for name, value in values.items():
        current = getattr(message, name)
        setattr(message, name, ros_time(value) if isinstance(current, genpy.Time) else value)
    return message
