"""Localization as a service, end to end: the real server (roslaunch server.launch) on a real
roscore serving the Intel map, /davinci/localize called with real LaserScan messages, and
robot.launch localize:=true publishing map -> odom from a robot's first scan.

The map is rendered at intel-reference.txt's poses without the held-out scans (test/conftest.py),
so a held-out scan's reference pose is the answer (issue 12: within 0.10 m / 2 deg).
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
import rospy
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header
from synthetic_maps import ANGLES, CORRIDOR_POSES, CORRIDOR_WALLS, corridor_ranges, room_map
from testpaths import FR079_LOG
from tf2_msgs.msg import TFMessage

from davinci.io import open_scan_stream
from davinci.maps import write_map_server
from davinci.ros.convert import pose_from_xy_yaw, ros_time, yaw_of
from davinci.ros.launch import ServerLaunch
from davinci.server.maps import MapRegistry
from davinci.srv import Localize

TOLERANCE_M, TOLERANCE_RAD = 0.10, math.radians(2.0)


def laser_scan(scan, max_range: float, stamp: rospy.Time | None = None) -> LaserScan:
    return LaserScan(
        header=Header(stamp=stamp or ros_time(scan.stamp), frame_id="laser"),
        angle_min=float(scan.angles[0]),
        angle_max=float(scan.angles[-1]),
        angle_increment=float(scan.angles[1] - scan.angles[0]),
        range_min=0.0,
        range_max=max_range,
        ranges=[float(r) for r in scan.ranges],
    )


def pose_error(pose, truth) -> tuple[float, float]:
    yaw = yaw_of(pose.orientation)
    turn = (yaw - truth[2] + math.pi) % (2 * math.pi) - math.pi
    return math.hypot(pose.position.x - truth[0], pose.position.y - truth[1]), abs(turn)


@pytest.fixture(scope="module")
def intel_server(ros_test_node, intel_reference_map, tmp_path_factory):
    """server.launch with the Intel reference map published as map ``intel`` version 1, and a
    featureless corridor (test/synthetic_maps.py) as map ``corridor``."""
    state = tmp_path_factory.mktemp("localize-state")
    registry = MapRegistry(state / "maps")
    registry.publish("intel", intel_reference_map.directory, "test", ["robot1"])
    corridor = tmp_path_factory.mktemp("corridor-map")
    write_map_server(corridor, room_map(CORRIDOR_WALLS, CORRIDOR_POSES)[0])
    registry.publish("corridor", corridor, "test", ["robot1"])
    server = ServerLaunch(
        {"state_dir": state, "robots": "robot1", "default_map": "intel"}, state / "launch.log"
    )
    rospy.wait_for_service("/davinci/localize", timeout=60)  # offered after build_map
    yield server
    server.stop()


def localize(**fields):
    return rospy.ServiceProxy("/davinci/localize", Localize)(**fields)


def test_localize_finds_held_out_scans_without_a_hint(intel_server, intel_reference_map):
    stream = intel_reference_map.stream
    queries = intel_reference_map.held_out[3::12]  # 8 scans over the log
    found = 0
    for scan, truth in queries:
        answer = localize(scan=laser_scan(scan, stream.max_range), map="intel")
        if not answer.success:
            assert answer.message.startswith("not localized"), answer.message
            continue
        distance, turn = pose_error(answer.pose.pose.pose, truth)
        assert distance <= TOLERANCE_M and turn <= TOLERANCE_RAD, answer.message
        assert answer.pose.header.frame_id == "map"
        assert answer.pose.header.stamp == ros_time(scan.stamp)
        covariance = np.array(answer.pose.pose.covariance).reshape(6, 6)
        assert covariance[0, 0] > 0 and covariance[1, 1] > 0 and covariance[5, 5] > 0
        assert 0.6 <= answer.score <= 1.0
        assert (answer.map_name, answer.map_version) == ("intel", 1)
        found += 1
    assert found >= len(queries) - 1


def test_localize_with_a_hint_and_a_named_version(intel_server, intel_reference_map):
    scan, truth = intel_reference_map.held_out[40]
    message = laser_scan(scan, intel_reference_map.stream.max_range)
    answer = localize(
        scan=message,
        map="intel@1",
        use_hint=True,
        hint=Pose2D(truth[0] + 0.3, truth[1] - 0.3, truth[2] + 0.1),
        linear_window=0.6,
        angular_window=0.3,
    )
    assert answer.success, answer.message
    distance, turn = pose_error(answer.pose.pose.pose, truth)
    assert distance <= TOLERANCE_M and turn <= TOLERANCE_RAD
    # The default map is the server's (intel).
    assert localize(scan=message).success


def test_bad_requests_get_a_reason_and_the_server_keeps_serving(intel_server, intel_reference_map):
    scan, _ = intel_reference_map.held_out[0]
    message = laser_scan(scan, intel_reference_map.stream.max_range)
    cases = {
        "no map named 'office'": dict(map="office"),
        "has no version 7": dict(map="intel@7"),
        "invalid map version": dict(map="intel@latest"),
        "linear_window must be": dict(use_hint=True, linear_window=500.0),
    }
    for reason, fields in cases.items():
        answer = localize(scan=message, **fields)
        assert not answer.success and reason in answer.message, answer.message
    huge = LaserScan(range_max=30.0, angle_increment=0.001, ranges=[1.0] * 9000)
    answer = localize(scan=huge)
    assert not answer.success and "1 to 8192 beams" in answer.message
    freiburg = open_scan_stream(FR079_LOG)
    answer = localize(scan=laser_scan(freiburg[1200], freiburg.max_range))
    assert not answer.success and answer.message.startswith("not localized"), answer.message
    assert localize(scan=message).success


def test_an_ambiguous_scan_is_refused_and_its_uncertainty_reported(intel_server):
    truth = np.array([20.0, 1.0, 0.05])
    reach = 8.0  # the corridor's ends are out of sight
    ranges = np.minimum(corridor_ranges(CORRIDOR_WALLS, truth, reach), reach)
    scan = LaserScan(
        header=Header(stamp=rospy.Time(5), frame_id="laser"),
        angle_min=float(ANGLES[0]),
        angle_max=float(ANGLES[-1]),
        angle_increment=float(ANGLES[1] - ANGLES[0]),
        range_max=reach,
        ranges=ranges.tolist(),
    )
    anywhere = localize(scan=scan, map="corridor")
    assert not anywhere.success and anywhere.message.startswith("not localized")
    assert "ambiguous" in anywhere.message, anywhere.message
    near = localize(
        scan=scan,
        map="corridor",
        use_hint=True,
        hint=Pose2D(20.1, 1.05, 0.07),
        linear_window=0.3,
        angular_window=0.2,
    )
    assert not near.success and "position standard deviation" in near.message, near.message
    # The pose it would have given, with a covariance long along the corridor (x), thin across.
    covariance = np.array(near.pose.pose.covariance).reshape(6, 6)
    assert math.sqrt(covariance[0, 0]) > 0.1 and math.sqrt(covariance[1, 1]) < 0.03
    assert math.sqrt(covariance[5, 5]) < math.radians(1.0)
    position = near.pose.pose.pose.position
    assert abs(position.y - truth[1]) < 0.05 and abs(position.x - truth[0]) < 0.5
    assert near.pose.header.frame_id == "map" and 0.6 <= near.score <= 1.0


class FakeRobot:
    """A robot's /scout/odom and /scout/scan: one held-out Intel scan, standing still at its raw
    odometry pose (which has drifted far from where the map has it)."""

    def __init__(self, scan, max_range: float) -> None:
        self.odom = rospy.Publisher("/scout/odom", Odometry, queue_size=10)
        self.scans = rospy.Publisher("/scout/scan", LaserScan, queue_size=10)
        self.scan, self.max_range = scan, max_range
        self.stopped = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        tick = 0
        while not self.stopped.wait(0.05):
            now = rospy.Time.now()
            odometry = Odometry(header=Header(stamp=now, frame_id="scout/odom"))
            odometry.child_frame_id = "scout/base_link"
            odometry.pose.pose = pose_from_xy_yaw(*self.scan.odom_pose)
            self.odom.publish(odometry)
            tick += 1
            if tick % 10 == 5:
                self.scans.publish(laser_scan(self.scan, self.max_range, now))

    def stop(self) -> None:
        self.stopped.set()
        self.thread.join()


def test_robot_launch_localize_publishes_map_to_odom(intel_server, intel_reference_map, tmp_path):
    scan, truth = intel_reference_map.held_out[60]
    transforms: list = []
    subscriber = rospy.Subscriber(
        "/tf_static",
        TFMessage,
        lambda message: transforms.extend(
            t for t in message.transforms if t.child_frame_id == "scout/odom"
        ),
    )
    robot = FakeRobot(scan, intel_reference_map.stream.max_range)
    log = tmp_path / "robot.log"
    launch = subprocess.Popen(
        ["roslaunch", "davinci", "robot.launch", "robot:=scout", "localize:=true"],
        stdout=log.open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while not transforms:
            assert time.monotonic() < deadline, log.read_text()[-3000:]
            assert launch.poll() is None or transforms, log.read_text()[-3000:]
            time.sleep(0.2)
    finally:
        robot.stop()
        subscriber.unregister()
        os.killpg(launch.pid, signal.SIGINT)
        launch.wait(timeout=30)
    transform = transforms[0]
    assert transform.header.frame_id == "map"
    t = transform.transform
    odom = np.array([t.translation.x, t.translation.y, yaw_of(t.rotation)])
    # map -> odom (+) odom -> base_link is where the map has the robot.
    x, y, theta = scan.odom_pose
    cos, sin = math.cos(odom[2]), math.sin(odom[2])
    base = pose_from_xy_yaw(
        odom[0] + cos * x - sin * y, odom[1] + sin * x + cos * y, odom[2] + theta
    )
    distance, turn = pose_error(base, truth)
    assert distance <= TOLERANCE_M and turn <= TOLERANCE_RAD
    assert "published" in log.read_text()
