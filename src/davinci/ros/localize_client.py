"""The ``davinci_localize`` node (robot.launch localize:=true): where am I on the team's map?

At start-up it takes the robot's first laser scan, asks the server's ``/davinci/localize`` where
that scan fits the map (no hint: the robot may be anywhere), and publishes ``map -> <robot>/odom``
on the latched ``/tf_static``: the localized pose composed with the inverse of the odometry pose at
that scan's stamp, so that ``map -> odom -> base_link`` puts the robot where the scan says.
A scan that does not localize is logged with the server's reason and the next scan is tried, a
bounded number of times.

Parameters: ``~robot`` (topics ``/<robot>/scan``, ``/<robot>/odom``, frames ``<robot>/odom``),
``~map_name`` (NAME or NAME@VERSION; empty: the server's default), ``~laser_offset`` (``x y
theta`` of the laser on base_link), ``~attempts``, ``~retry_delay`` (s), ``~map_frame``.
"""

from __future__ import annotations

import collections
import threading

import numpy as np
import rospy
from geometry_msgs.msg import Pose2D, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

from davinci.io.stream import interpolate_poses
from davinci.ros.convert import frame_names, topic, yaw_of, yaw_quaternion
from davinci.ros.params import float_list
from davinci.srv import Localize, LocalizeRequest
from davinci.team.se2 import compose, inverse

ODOMETRY_KEPT = 2000
"""Odometry messages buffered to look up the pose at a scan's stamp (tens of seconds)."""
WAIT_S = 30.0
"""How long to wait for a scan, for the service, or for odometry around a scan's stamp."""


def odom_in_map(base_in_map: np.ndarray, base_in_odom: np.ndarray) -> np.ndarray:
    """The odom frame's pose in the map frame: ``map_T_base (+) (odom_T_base)^-1``."""
    return compose(base_in_map, inverse(base_in_odom))


class Odometry2D:
    """Recent odometry poses of base_link in the odom frame, looked up by stamp."""

    def __init__(self, name: str) -> None:
        self._poses: collections.deque = collections.deque(maxlen=ODOMETRY_KEPT)
        self._lock = threading.Lock()
        self._subscriber = rospy.Subscriber(name, Odometry, self._received, queue_size=100)

    def _received(self, message: Odometry) -> None:
        pose = message.pose.pose
        row = (
            message.header.stamp.to_sec(),
            pose.position.x,
            pose.position.y,
            yaw_of(pose.orientation),
        )
        with self._lock:
            self._poses.append(row)

    def at(self, stamp: float) -> np.ndarray | None:
        """The pose at ``stamp``, interpolated; None until odometry on both sides arrived."""
        with self._lock:
            rows = np.array(self._poses).reshape(-1, 4)
        rows = rows[np.argsort(rows[:, 0], kind="stable")]
        if len(rows) == 0 or not rows[0, 0] <= stamp <= rows[-1, 0]:
            return None
        return interpolate_poses(np.array([stamp]), rows[:, 0], rows[:, 1:])[0]


class LocalizeClient:
    def __init__(self) -> None:
        self.robot = rospy.get_param("~robot")
        self.map_name = rospy.get_param("~map_name", "")
        self.map_frame = rospy.get_param("~map_frame", "map")
        self.attempts = int(rospy.get_param("~attempts", 5))
        self.retry_delay = float(rospy.get_param("~retry_delay", 2.0))
        self.laser_offset = float_list(rospy.get_param("~laser_offset", "0 0 0"), 3, "laser_offset")
        self.odometry = Odometry2D(topic(self.robot, "odom"))
        self.tf_static = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)

    def run(self) -> bool:
        """Localize once; True once ``map -> odom`` is published."""
        rospy.wait_for_service("/davinci/localize", timeout=WAIT_S)
        localize = rospy.ServiceProxy("/davinci/localize", Localize)
        for attempt in range(1, self.attempts + 1):
            scan = rospy.wait_for_message(topic(self.robot, "scan"), LaserScan, timeout=WAIT_S)
            request = LocalizeRequest(
                scan=scan, laser_offset=Pose2D(*self.laser_offset), map=self.map_name
            )
            answer = localize(request)
            if answer.success:
                return self._publish(scan, answer)
            rospy.logwarn(
                f"localize {self.robot}: attempt {attempt} of {self.attempts} failed: "
                f"{answer.message}"
            )
            rospy.sleep(self.retry_delay)
        rospy.logerr(
            f"localize {self.robot}: not localized on map {self.map_name or '(default)'} after "
            f"{self.attempts} scans; no map -> {frame_names(self.robot)[0]} published"
        )
        return False

    def _publish(self, scan: LaserScan, answer) -> bool:
        stamp = scan.header.stamp.to_sec()
        deadline = rospy.get_time() + WAIT_S
        base_in_odom = self.odometry.at(stamp)
        while base_in_odom is None and rospy.get_time() < deadline:
            rospy.sleep(0.05)
            base_in_odom = self.odometry.at(stamp)
        if base_in_odom is None:
            rospy.logerr(f"localize {self.robot}: no odometry around the scan at {stamp:.3f}")
            return False
        pose = answer.pose.pose.pose
        base_in_map = np.array([pose.position.x, pose.position.y, yaw_of(pose.orientation)])
        x, y, theta = odom_in_map(base_in_map, base_in_odom)
        transform = TransformStamped()
        transform.header.stamp = scan.header.stamp
        transform.header.frame_id = self.map_frame
        transform.child_frame_id = frame_names(self.robot)[0]
        transform.transform.translation.x, transform.transform.translation.y = x, y
        transform.transform.rotation = yaw_quaternion(theta)
        self.tf_static.publish(TFMessage(transforms=[transform]))
        rospy.loginfo(
            f"localize {self.robot}: at ({base_in_map[0]:.3f}, {base_in_map[1]:.3f}, "
            f"{base_in_map[2]:.3f}) on map {answer.map_name} version {answer.map_version} "
            f"(score {answer.score:.3f}); {self.map_frame} -> {transform.child_frame_id} published"
        )
        return True


def main() -> int:
    rospy.init_node("davinci_localize")
    try:
        client = LocalizeClient()
    except (KeyError, ValueError) as error:
        rospy.logfatal(f"davinci_localize: {error}")
        return 2
    try:
        localized = client.run()
    except rospy.ROSException as error:  # no scan, or no server, within WAIT_S
        rospy.logerr(f"localize {client.robot}: {error}")
        localized = False
    if localized:
        rospy.spin()  # keep the latched transform published
    return 0 if localized else 1
