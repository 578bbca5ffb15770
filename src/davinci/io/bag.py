"""ROS 1 bags through ``rosbags`` (no ROS needed), readable by the real ``rosbag`` tools.

Layout of a robot's bag, as the data collectors record it:

- ``/<robot>/scan``  ``sensor_msgs/LaserScan``, frame ``<robot>/laser``
- ``/<robot>/odom``  ``nav_msgs/Odometry``, frame ``<robot>/odom``, child ``<robot>/base_link``
- ``/tf``            ``tf2_msgs/TFMessage``: ``<robot>/odom -> <robot>/base_link``
- ``/tf_static``     ``tf2_msgs/TFMessage`` (latched): ``<robot>/base_link -> <robot>/laser``
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from davinci.io.errors import DataError
from davinci.io.ros_fields import quaternion_to_yaw, seconds_to_stamp, yaw_to_quaternion
from davinci.io.stream import Scan, ScanStream, interpolate_poses

TYPESTORE = get_typestore(Stores.ROS1_NOETIC)
# rosbags' Noetic store lacks tf2_msgs; its definition is one line (tf2_msgs/msg/TFMessage.msg).
TYPESTORE.register(
    get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
)
LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
_T = TYPESTORE.types


def ros_type_name(msgtype: str) -> str:
    """``sensor_msgs/msg/LaserScan`` -> ``sensor_msgs/LaserScan`` (the ROS 1 spelling)."""
    return msgtype.replace("/msg/", "/")


def _time(stamp: float):
    seconds, nanoseconds = seconds_to_stamp(stamp)
    return _T["builtin_interfaces/msg/Time"](sec=seconds, nanosec=nanoseconds)


def _header(stamp: float, frame: str, seq: int = 0):
    return _T["std_msgs/msg/Header"](seq=seq, stamp=_time(stamp), frame_id=frame)


def _quaternion(yaw: float):
    x, y, z, w = yaw_to_quaternion(yaw)
    return _T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)


def _yaw(q) -> float:
    return quaternion_to_yaw(q.x, q.y, q.z, q.w)


def _transform(stamp: float, parent: str, child: str, pose: np.ndarray):
    vector = _T["geometry_msgs/msg/Vector3"](x=float(pose[0]), y=float(pose[1]), z=0.0)
    transform = _T["geometry_msgs/msg/Transform"](translation=vector, rotation=_quaternion(pose[2]))
    return _T["geometry_msgs/msg/TransformStamped"](
        header=_header(stamp, parent), child_frame_id=child, transform=transform
    )


def _laser_scan(scan: Scan, seq: int, frame: str, max_range: float):
    increment = float(scan.angles[1] - scan.angles[0]) if len(scan.angles) > 1 else 0.0
    return _T[LASER_SCAN](
        header=_header(scan.stamp, frame, seq),
        angle_min=float(scan.angles[0]),
        angle_max=float(scan.angles[-1]),
        angle_increment=increment,
        time_increment=0.0,
        scan_time=0.0,
        range_min=0.0,
        range_max=float(max_range),
        ranges=np.asarray(scan.ranges, dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32),
    )


def _odometry(scan: Scan, seq: int, frame: str, child: str):
    x, y, theta = (float(value) for value in scan.odom_pose)
    point = _T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
    pose = _T["geometry_msgs/msg/Pose"](position=point, orientation=_quaternion(theta))
    zero = _T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    return _T[ODOMETRY](
        header=_header(scan.stamp, frame, seq),
        child_frame_id=child,
        pose=_T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=_T["geometry_msgs/msg/TwistWithCovariance"](
            twist=_T["geometry_msgs/msg/Twist"](linear=zero, angular=zero),
            covariance=np.zeros(36),
        ),
    )


def _message_definition(msgtype: str) -> tuple[str | None, str | None]:
    """The message definition and md5sum the real ROS tools expect, when ROS is installed.

    ``rosbag check`` compares the definition text stored in a bag with the system's, comments
    included, while rosbags generates it without comments (same md5sum). Where the ROS message
    classes are importable their text is used; elsewhere (e.g. inside a Hadoop task) rosbags' own.
    """
    try:
        from roslib.message import get_message_class
    except ImportError:
        return None, None
    message_class = get_message_class(ros_type_name(msgtype))
    if message_class is None:
        return None, None
    return message_class._full_text, message_class._md5sum


def write_bag(path: str | Path, stream: ScanStream, robot: str | None = None) -> None:
    """Write a scan stream as a robot's bag (layout in the module doc).

    The bag is written under a temporary name and renamed when complete, so a reader never sees a
    half-written bag at ``path``.
    """
    write_team_bag(path, {robot or stream.robot: stream})


def write_team_bag(path: str | Path, streams: dict[str, ScanStream]) -> None:
    """Write several robots' streams into one bag, each in its own namespace (robot -> stream),
    messages in time order; atomically, like :func:`write_bag`."""
    path = Path(path)
    if not streams or any(not stream.scans for stream in streams.values()):
        raise ValueError("cannot write a bag of an empty scan stream")
    partial = path.with_name(f".{path.name}.partial")
    partial.unlink(missing_ok=True)
    with Writer(partial) as writer:

        def connection(topic: str, msgtype: str, latching: int = 0):
            msgdef, md5sum = _message_definition(msgtype)
            return writer.add_connection(
                topic,
                msgtype,
                typestore=TYPESTORE,
                msgdef=msgdef,
                md5sum=md5sum,
                callerid="/davinci",
                latching=latching,
            )

        tf_topic = connection("/tf", TF_MESSAGE)
        tf_static_topic = connection("/tf_static", TF_MESSAGE, latching=1)
        messages = []  # (stamp, robot order, message order, topic, message, type)
        for number, (robot, stream) in enumerate(streams.items()):
            scan_topic = connection(f"/{robot}/scan", LASER_SCAN)
            odom_topic = connection(f"/{robot}/odom", ODOMETRY)
            odom_frame, base_frame, laser_frame = (
                f"{robot}/{name}" for name in ("odom", "base_link", "laser")
            )
            first = stream.scans[0].stamp
            mount = _transform(first, base_frame, laser_frame, stream.laser_offset)
            static = _T[TF_MESSAGE](transforms=[mount])
            messages.append((first, number, 0, tf_static_topic, static, TF_MESSAGE))
            for seq, scan in enumerate(stream):
                odom_to_base = _transform(scan.stamp, odom_frame, base_frame, scan.odom_pose)
                tf = _T[TF_MESSAGE](transforms=[odom_to_base])
                odometry = _odometry(scan, seq, odom_frame, base_frame)
                laser = _laser_scan(scan, seq, laser_frame, stream.max_range)
                messages += [
                    (scan.stamp, number, 3 * seq + 1, odom_topic, odometry, ODOMETRY),
                    (scan.stamp, number, 3 * seq + 2, tf_topic, tf, TF_MESSAGE),
                    (scan.stamp, number, 3 * seq + 3, scan_topic, laser, LASER_SCAN),
                ]
        messages.sort(key=lambda entry: entry[:3])
        for stamp, _, _, topic, message, msgtype in messages:
            writer.write(topic, round(stamp * 1e9), TYPESTORE.serialize_ros1(message, msgtype))
    os.replace(partial, path)


def bag_robots(path: str | Path) -> list[str]:
    """The robots whose laser scans a bag holds: the namespaces of its LaserScan topics."""
    path = Path(path)
    try:
        with AnyReader([path], default_typestore=TYPESTORE) as reader:
            topics = [c.topic for c in reader.connections if c.msgtype == LASER_SCAN]
    except Exception as error:  # rosbags raises several types for a damaged bag
        raise DataError(path, f"cannot read bag: {error}") from None
    return sorted({_robot_of(topic) for topic in topics})


def _robot_of(scan_topic: str) -> str:
    """The robot of ``/<robot>/scan`` (a bare ``/scan``: robot1)."""
    return scan_topic.strip("/").rsplit("/", 1)[0] or "robot1"


@dataclass(frozen=True)
class _Topics:
    scan: object
    odom: object | None
    tf: list
    tf_static: list


def _select_topics(path: Path, reader: AnyReader, robot: str | None) -> _Topics:
    by_topic = {connection.topic: connection for connection in reader.connections}
    lasers = [c for c in reader.connections if c.msgtype == LASER_SCAN]
    if robot is not None:
        wanted = f"/{robot}/scan"
        scan = by_topic.get(wanted)
        if scan is None:
            found = ", ".join(sorted(c.topic for c in lasers)) or "none"
            raise DataError(path, f"no topic {wanted} (laser scan topics in bag: {found})")
        if scan.msgtype != LASER_SCAN:
            raise DataError(
                path,
                f"topic {wanted} has type {ros_type_name(scan.msgtype)}, "
                f"expected {ros_type_name(LASER_SCAN)}",
            )
    elif len(lasers) == 1:
        scan = lasers[0]
    elif not lasers:
        raise DataError(path, "no sensor_msgs/LaserScan topic in bag")
    else:
        found = ", ".join(sorted(c.topic for c in lasers))
        raise DataError(path, f"several laser scan topics ({found}): name the robot")
    namespace = scan.topic.rsplit("/", 1)[0]
    odometry = [c for c in reader.connections if c.msgtype == ODOMETRY]
    odom = by_topic.get(f"{namespace}/odom")
    if odom is not None and odom.msgtype != ODOMETRY:
        raise DataError(
            path,
            f"topic {odom.topic} has type {ros_type_name(odom.msgtype)}, "
            f"expected {ros_type_name(ODOMETRY)}",
        )
    if odom is None and len(odometry) == 1:
        odom = odometry[0]
    tf = [c for c in reader.connections if c.msgtype == TF_MESSAGE and c.topic.endswith("/tf")]
    tf_static = [
        c for c in reader.connections if c.msgtype == TF_MESSAGE and "tf_static" in c.topic
    ]
    return _Topics(scan, odom, tf, tf_static)


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def read_bag_stream(path: str | Path, robot: str | None = None) -> ScanStream:
    """A robot's laser scans in a bag as a scan stream, each paired with interpolated odometry.

    Odometry comes from the robot's ``odom`` topic, or else from ``odom -> base_link`` on ``/tf``.
    Scans outside the time span of the odometry cannot be paired and are left out.
    """
    path = Path(path)
    try:
        with AnyReader([path], default_typestore=TYPESTORE) as reader:
            topics = _select_topics(path, reader, robot)
            return _read_stream(path, reader, topics)
    except DataError:
        raise
    except Exception as error:  # rosbags raises several types for a damaged bag
        raise DataError(path, f"cannot read bag: {error}") from None


def _read_stream(path: Path, reader: AnyReader, topics: _Topics) -> ScanStream:
    scans, max_range, laser_frame = [], None, None
    for connection, _, raw in reader.messages(connections=[topics.scan]):
        message = reader.deserialize(raw, connection.msgtype)
        ranges = np.asarray(message.ranges, dtype=np.float64)
        angles = message.angle_min + message.angle_increment * np.arange(len(ranges))
        scans.append((_stamp(message.header), ranges, angles))
        max_range = max_range or float(message.range_max)
        laser_frame = laser_frame or message.header.frame_id
    if not scans:
        raise DataError(path, f"topic {topics.scan.topic} has no messages")

    odom_stamps, odom_poses, base_frame = [], [], None
    if topics.odom is not None:
        for connection, _, raw in reader.messages(connections=[topics.odom]):
            message = reader.deserialize(raw, connection.msgtype)
            pose = message.pose.pose
            odom_stamps.append(_stamp(message.header))
            odom_poses.append((pose.position.x, pose.position.y, _yaw(pose.orientation)))
            base_frame = base_frame or message.child_frame_id
    elif topics.tf:  # (rosbags reads every topic when given no connections)
        for connection, _, raw in reader.messages(connections=topics.tf):
            for transform in reader.deserialize(raw, connection.msgtype).transforms:
                if transform.child_frame_id.endswith("base_link"):
                    t = transform.transform
                    odom_stamps.append(_stamp(transform.header))
                    odom_poses.append((t.translation.x, t.translation.y, _yaw(t.rotation)))
                    base_frame = base_frame or transform.child_frame_id
    if not odom_stamps:
        raise DataError(
            path,
            f"no odometry for {topics.scan.topic}: no nav_msgs/Odometry topic "
            "and no odom -> base_link transform on /tf",
        )

    order = np.argsort(odom_stamps, kind="stable")
    pose_stamps = np.asarray(odom_stamps)[order]
    poses = np.asarray(odom_poses)[order]
    stamps = np.array([stamp for stamp, _, _ in scans])
    inside = (stamps >= pose_stamps[0]) & (stamps <= pose_stamps[-1])
    if not inside.any():
        raise DataError(
            path, f"no scan on {topics.scan.topic} lies within the odometry's time span"
        )
    paired = interpolate_poses(stamps[inside], pose_stamps, poses)
    kept = [scan for scan, keep in zip(scans, inside, strict=True) if keep]
    stream_scans = [
        Scan(stamp, ranges, angles, pose)
        for (stamp, ranges, angles), pose in zip(kept, paired, strict=True)
    ]
    offset = _laser_offset(reader, topics, base_frame, laser_frame)
    return ScanStream(str(path), max_range, offset, stream_scans, _robot_of(topics.scan.topic))


def _laser_offset(
    reader: AnyReader, topics: _Topics, base_frame: str | None, laser_frame: str | None
) -> np.ndarray:
    """The laser's mounting pose in base_link, from /tf_static (zeros if the bag does not say)."""
    if not topics.tf_static:
        return np.zeros(3)
    for connection, _, raw in reader.messages(connections=topics.tf_static):
        for transform in reader.deserialize(raw, connection.msgtype).transforms:
            if transform.child_frame_id == laser_frame and (
                base_frame is None or transform.header.frame_id == base_frame
            ):
                t = transform.transform
                return np.array([t.translation.x, t.translation.y, _yaw(t.rotation)])
    return np.zeros(3)
