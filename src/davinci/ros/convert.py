"""Conversion between DAvinCi records and ROS messages, in one place for every node.

``OccupancyMap`` has nav_msgs/OccupancyGrid's layout already (row 0 at the origin, row-major), so
conversion is a reshape; the rest are field-by-field copies. The server's records (jobs, map
versions, bags) and the proxies' decoded robot state come in as plain values or duck-typed
objects, so that this module needs neither davinci.server nor davinci.proxies (both use it).

Frames and topics of the proxies follow the data collectors' robot-namespace convention
(davinci.io.bag): ``<robot>/odom`` and ``<robot>/base_link`` frames, ``/<robot>/...`` topics,
``/tf`` for odom -> base_link.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import genpy
import numpy as np
from geometry_msgs.msg import (
    Point,
    Pose,
    Pose2D,
    PoseStamped,
    PoseWithCovariance,
    PoseWithCovarianceStamped,
    Quaternion,
    TransformStamped,
)
from nav_msgs.msg import MapMetaData, OccupancyGrid, Odometry, Path
from sensor_msgs.msg import BatteryState, CompressedImage
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

from davinci.io.ros_fields import quaternion_to_yaw, seconds_to_stamp, yaw_to_quaternion
from davinci.maps import OccupancyMap
from davinci.msg import BagInfo, JobStatus, MapInfo, RoombaSensors, RovioNorthStar

# Dead reckoning covariance (diagonal): rough, but honest that odometry drifts.
POSE_VARIANCE = (0.01, 0.01, 1e6, 1e6, 1e6, 0.03)
TWIST_VARIANCE = (0.01, 1e6, 1e6, 1e6, 1e6, 0.03)

# Roomba Open Interface packet 21 (charging state) -> BatteryState power supply status.
_CHARGING_STATUS = {
    0: BatteryState.POWER_SUPPLY_STATUS_DISCHARGING,
    1: BatteryState.POWER_SUPPLY_STATUS_CHARGING,  # reconditioning charging
    2: BatteryState.POWER_SUPPLY_STATUS_CHARGING,  # full charging
    3: BatteryState.POWER_SUPPLY_STATUS_CHARGING,  # trickle charging
    4: BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING,  # waiting
    5: BatteryState.POWER_SUPPLY_STATUS_NOT_CHARGING,  # charging fault condition
}
CHARGING_FAULT = 5


# ---- times and poses ---------------------------------------------------------------------------


def ros_time(seconds: float) -> genpy.Time:
    return genpy.Time(*seconds_to_stamp(seconds))


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(*yaw_to_quaternion(yaw))


def pose_from_xy_yaw(x: float, y: float, yaw: float) -> Pose:
    return Pose(Point(x, y, 0.0), yaw_quaternion(yaw))


def yaw_of(quaternion: Quaternion) -> float:
    q = quaternion
    return quaternion_to_yaw(q.x, q.y, q.z, q.w)


# ---- localization ------------------------------------------------------------------------------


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


# ---- maps --------------------------------------------------------------------------------------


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


def trajectory_path(poses: np.ndarray, frame_id: str = "map") -> Path:
    """nav_msgs/Path of an (N, 4) ``timestamp x y theta`` trajectory (davinci.io.trajectory)."""
    stamped = [
        PoseStamped(
            header=Header(stamp=ros_time(stamp), frame_id=frame_id),
            pose=pose_from_xy_yaw(x, y, theta),
        )
        for stamp, x, y, theta in np.asarray(poses, dtype=np.float64)
    ]
    stamp = ros_time(float(poses[-1][0])) if len(poses) else genpy.Time()
    return Path(header=Header(stamp=stamp, frame_id=frame_id), poses=stamped)


def path_message(points: np.ndarray, final_yaw: float, stamp: float, frame_id: str = "map") -> Path:
    """nav_msgs/Path through (N, 2) points, each pose facing the next one, the last ``final_yaw``
    (the goal's heading, as navfn keeps it): a global plan."""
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


def path_trajectory(path: Path) -> np.ndarray:
    """The (N, 4) ``timestamp x y theta`` trajectory of a nav_msgs/Path."""
    rows = [
        (
            stamped.header.stamp.to_sec(),
            stamped.pose.position.x,
            stamped.pose.position.y,
            yaw_of(stamped.pose.orientation),
        )
        for stamped in path.poses
    ]
    return np.array(rows, dtype=np.float64).reshape(-1, 4)


# ---- the server's records (davinci.server.jobs.Job, .maps.MapVersion, davinci.store records) ---


def job_status_message(job: Any) -> JobStatus:
    """davinci/JobStatus of a job; its state names are the message's constants in lower case."""
    return JobStatus(
        job_id=job.job_id,
        state=getattr(JobStatus, job.state.upper()),
        state_name=job.state,
        progress=job.progress,
        message=job.message,
        map_name=job.map_name,
        map_version=job.map_version,
        created=ros_time(job.created),
        updated=ros_time(job.updated),
    )


def map_info_message(version: Any) -> MapInfo:
    return MapInfo(
        name=version.name,
        version=version.version,
        created=ros_time(version.created),
        resolution=version.resolution,
        width=version.width,
        height=version.height,
        origin=pose_from_xy_yaw(*version.origin),
        job_id=version.job_id,
        robots=list(version.robots),
        base_map=version.base,
        bag_ids=list(version.bag_ids),
    )


def bag_info_message(record: Any) -> BagInfo:
    return BagInfo(
        bag_id=record.bag_id,
        robot=record.robot,
        path=record.path,
        sha256=record.sha256,
        size=record.size,
        start=ros_time(record.start),
        end=ros_time(record.end),
        topics=list(record.topics),
        message_counts=[record.topics[topic] for topic in record.topics],
        uploader=record.uploader,
    )


# ---- the robot proxies' messages ---------------------------------------------------------------


def frame_names(robot: str) -> tuple[str, str]:
    """(odom frame, base frame) of a robot."""
    return f"{robot}/odom", f"{robot}/base_link"


def topic(robot: str, name: str) -> str:
    return f"/{robot}/{name}"


def _diagonal(variances: tuple[float, ...]) -> list[float]:
    matrix = [0.0] * 36
    for i, variance in enumerate(variances):
        matrix[7 * i] = variance
    return matrix


def odometry_message(
    robot: str, stamp: genpy.Time, pose: tuple[float, float, float], velocity: tuple[float, float]
) -> Odometry:
    """Odometry of base_link in the odom frame; velocity is (forward m/s, yaw rate rad/s)."""
    odom_frame, base_frame = frame_names(robot)
    message = Odometry()
    message.header.stamp = stamp
    message.header.frame_id = odom_frame
    message.child_frame_id = base_frame
    message.pose.pose.position.x, message.pose.pose.position.y = pose[0], pose[1]
    message.pose.pose.orientation = yaw_quaternion(pose[2])
    message.pose.covariance = _diagonal(POSE_VARIANCE)
    message.twist.twist.linear.x, message.twist.twist.angular.z = velocity
    message.twist.covariance = _diagonal(TWIST_VARIANCE)
    return message


def odometry_transform(odometry: Odometry) -> TFMessage:
    """The odom -> base_link transform that goes with an odometry message."""
    transform = TransformStamped()
    transform.header = odometry.header
    transform.child_frame_id = odometry.child_frame_id
    position = odometry.pose.pose.position
    transform.transform.translation.x, transform.transform.translation.y = position.x, position.y
    transform.transform.rotation = odometry.pose.pose.orientation
    return TFMessage(transforms=[transform])


def roomba_sensors_message(
    robot: str,
    stamp: genpy.Time,
    bumps_wheel_drops: int,
    cliffs: Sequence[int],
    oi_mode: int,
    bad_frames: int,
) -> RoombaSensors:
    """Bumps and wheel drops (OI packet 7's bits), cliffs left, front left, front right, right
    (packets 9-12) and the OI mode (packet 35)."""
    bits = bumps_wheel_drops
    message = RoombaSensors()
    message.header.stamp = stamp
    message.header.frame_id = frame_names(robot)[1]
    message.bump_right, message.bump_left = bool(bits & 1), bool(bits & 2)
    message.wheel_drop_right, message.wheel_drop_left = bool(bits & 4), bool(bits & 8)
    message.wheel_drop_caster = bool(bits & 16)
    (
        message.cliff_left,
        message.cliff_front_left,
        message.cliff_front_right,
        message.cliff_right,
    ) = (bool(cliff) for cliff in cliffs)
    message.oi_mode = oi_mode
    message.bad_frames = bad_frames
    return message


def roomba_battery_message(
    robot: str,
    stamp: genpy.Time,
    charging_state: int,
    voltage_mv: int,
    current_ma: int,
    charge_mah: int,
    capacity_mah: int,
) -> BatteryState:
    """OI packets 21-26: charging state, voltage (mV), current (mA), charge and capacity (mAh)."""
    message = BatteryState()
    message.header.stamp = stamp
    message.header.frame_id = frame_names(robot)[1]
    message.voltage = voltage_mv / 1000.0
    message.current = current_ma / 1000.0
    message.charge = charge_mah / 1000.0
    message.capacity = message.design_capacity = capacity_mah / 1000.0
    message.percentage = charge_mah / capacity_mah if capacity_mah else math.nan
    message.power_supply_status = _CHARGING_STATUS.get(
        charging_state, BatteryState.POWER_SUPPLY_STATUS_UNKNOWN
    )
    message.power_supply_health = (
        BatteryState.POWER_SUPPLY_HEALTH_UNSPEC_FAILURE
        if charging_state == CHARGING_FAULT
        else BatteryState.POWER_SUPPLY_HEALTH_UNKNOWN
    )
    message.power_supply_technology = BatteryState.POWER_SUPPLY_TECHNOLOGY_NIMH
    message.present = True
    message.temperature = math.nan
    return message


def rovio_battery_message(robot: str, stamp: genpy.Time, report: Any) -> BatteryState:
    """A Rovio GetReport's battery level (``battery_fraction``) and ``charging`` flag as a
    BatteryState; ``report`` is a davinci.proxies.rovio_protocol.RovioReport."""
    message = BatteryState()
    message.header.stamp = stamp
    message.header.frame_id = frame_names(robot)[1]
    message.voltage = message.current = message.charge = message.temperature = math.nan
    message.capacity = message.design_capacity = math.nan
    message.percentage = report.battery_fraction
    message.power_supply_status = (
        BatteryState.POWER_SUPPLY_STATUS_CHARGING
        if report.charging
        else BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
    )
    message.power_supply_technology = BatteryState.POWER_SUPPLY_TECHNOLOGY_NIMH
    message.present = True
    return message


def northstar_message(
    robot: str, stamp: genpy.Time, report: Any, units_per_metre: float
) -> RovioNorthStar:
    """The NorthStar fields of a Rovio GetReport (x, y, theta, room, signal_strength, state)."""
    message = RovioNorthStar()
    message.header.stamp = stamp
    message.header.frame_id = f"{robot}/northstar"
    message.pose = Pose2D(
        x=report.x / units_per_metre, y=report.y / units_per_metre, theta=report.theta
    )
    message.raw_x, message.raw_y = report.x, report.y
    message.room = report.room
    message.signal_strength = report.signal_strength
    message.navigation_state = report.state
    return message


def camera_message(robot: str, stamp: genpy.Time, jpeg: bytes) -> CompressedImage:
    message = CompressedImage()
    message.header.stamp = stamp
    message.header.frame_id = f"{robot}/camera"
    message.format = "jpeg"
    message.data = jpeg
    return message
