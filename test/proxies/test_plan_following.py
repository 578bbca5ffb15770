"""roomba_proxy and rovio_proxy driving a 20 m plan on the Intel map by pure pursuit on their
odometry, against the OI emulator on a real pty and the Rovio emulator over real HTTP: the
emulated robot's true end pose is near the goal, and it stops when the emulator raises a bump (the
Rovio: its IR obstacle flag) or the link is lost."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import rospy
from nav_msgs.msg import Path
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.bench.reference_map import cached_map_at_poses
from davinci.emulators.roomba_oi import RoombaSimulation
from davinci.emulators.roomba_pty import RoombaPtyEmulator
from davinci.emulators.rovio_http import RovioEmulator
from davinci.emulators.rovio_sim import RovioSimulation
from davinci.maps import read_map_server
from davinci.msg import PlanProgress
from davinci.planning import inflate, make_plan
from davinci.proxies.pure_pursuit import PursuitSettings
from davinci.ros.convert import POSE_VARIANCE, path_message

from .conftest import wait_until

START, GOAL = (12.7, -8.5), (3.5, -20.8)
SPEEDS = {"roomba": 0.45, "rovio": 0.3}


@pytest.fixture(scope="module")
def intel_plan(tmp_path_factory) -> np.ndarray:
    occ_map = read_map_server(
        cached_map_at_poses(tmp_path_factory.mktemp("intel"), INTEL_LOG, INTEL_REFERENCE)
    )
    plan = make_plan(inflate(occ_map, 0.2), START, GOAL)
    assert 19.0 < plan.length < 21.0
    return plan.points


class EmulatedRoomba:
    def __init__(self, tmp_path, pose) -> None:
        self.emulator = RoombaPtyEmulator(
            tmp_path / "roomba", RoombaSimulation(x=pose[0], y=pose[1], theta=pose[2])
        )
        self.emulator.plug_in()
        self.robot = self.emulator.robot

    def proxy_params(self) -> dict:
        return {"port": str(self.emulator.link)}

    def ready(self) -> bool:
        return any(c[0] == 148 for c in self.emulator.commands())

    def halted(self) -> bool:
        with self.emulator.lock:
            return self.robot.right_mm_s == self.robot.left_mm_s == 0

    def set_bump(self, on: bool) -> None:
        with self.emulator.lock:
            self.robot.bump_left = on

    def pull_link(self) -> None:
        self.emulator.unplug()

    close = pull_link
    bump_words, link_words = "left bump", "link"


class EmulatedRovio:
    def __init__(self, tmp_path, pose) -> None:
        self.robot = RovioSimulation(x=pose[0], y=pose[1], theta=pose[2])
        self.emulator = RovioEmulator(user="admin", password="pw", robot=self.robot)
        self.emulator.start()

    def proxy_params(self) -> dict:
        port = self.emulator.port
        rates = {"report_rate": 10.0, "drive_rate": 10.0, "camera_rate": 0}
        return {"host": "127.0.0.1", "port": port, "user": "admin", "password": "pw", **rates}

    def ready(self) -> bool:
        return any("action=20" in r for r in self.emulator.requests)

    def halted(self) -> bool:
        """No motion over half a second (a Rovio command moves it for 0.4 s)."""
        before = true_position(self)
        time.sleep(0.5)
        return bool(np.array_equal(before, true_position(self)))

    def set_bump(self, on: bool) -> None:
        with self.emulator.lock:
            self.robot.obstacle = on

    def pull_link(self) -> None:
        self.emulator.stop()

    close = pull_link
    bump_words, link_words = "obstacle", "unreachable"


ROBOTS = {"roomba": ("roomba_proxy", EmulatedRoomba), "rovio": ("rovio_proxy", EmulatedRovio)}


def start_following(start_proxy, tmp_path, kind: str, name: str, points: np.ndarray, topic_log):
    heading = math.atan2(*(points[min(10, len(points) - 1)] - points[0])[::-1])
    script, emulated = ROBOTS[kind]
    robot = emulated(tmp_path, (points[0][0], points[0][1], heading))
    proxy = start_proxy(
        script,
        robot=name,
        initial_pose=f"{points[0][0]} {points[0][1]} {heading}",
        follow_speed=SPEEDS[kind],
        **robot.proxy_params(),
    )
    wait_until(robot.ready, "the proxy to talk to the robot", log=proxy.log)
    progress = topic_log(f"/{name}/plan_progress", PlanProgress)
    publisher = rospy.Publisher(f"/{name}/plan", Path, queue_size=1, latch=True)
    wait_until(lambda: publisher.get_num_connections() > 0, "the proxy to subscribe the plan")
    publisher.publish(path_message(points, 0.0, time.time()))
    wait_until(
        lambda: (p := progress.latest()) and p.state == PlanProgress.FOLLOWING,
        "following",
        log=proxy.log,
    )
    return robot, proxy, progress, publisher


def true_position(robot) -> np.ndarray:
    with robot.emulator.lock:
        if isinstance(robot.robot, RovioSimulation):
            robot.robot.advance(time.monotonic())  # the HTTP emulator moves it on requests only
        return np.array([robot.robot.x, robot.robot.y])


@pytest.mark.parametrize("kind", ["roomba", "rovio"])
def test_drives_a_20_m_plan_to_the_goal(start_proxy, tmp_path, topic_log, intel_plan, kind):
    robot, proxy, progress, _ = start_following(
        start_proxy, tmp_path, kind, f"{kind}_follow", intel_plan, topic_log
    )
    worst_off_path = 0.0
    try:
        deadline = time.monotonic() + 3 * 20.0 / SPEEDS[kind] + 60
        while (latest := progress.latest()).state == PlanProgress.FOLLOWING:
            assert time.monotonic() < deadline, proxy.log()
            off = np.min(np.hypot(*(intel_plan - true_position(robot)).T))
            worst_off_path = max(worst_off_path, float(off))
            time.sleep(0.1)
        assert latest.state == PlanProgress.REACHED, latest.message
        wait_until(robot.halted, "the robot to stop")
        end = true_position(robot)
    finally:
        robot.close()
    # The emulators' wheels do not slip, so the proxy's odometry stays within the error it
    # states (POSE_VARIANCE), and the follower stops within its goal tolerance of the goal.
    bound = PursuitSettings().goal_tolerance + math.sqrt(POSE_VARIANCE[0])
    error = float(np.hypot(*(end - intel_plan[-1])))
    print(f"{kind}: true end {error:.3f} m from the goal, at most {worst_off_path:.3f} m off path")
    assert error <= bound
    assert worst_off_path < 0.2  # the plan keeps 0.2 m (the radius) from walls
    assert latest.progress == 1.0


@pytest.mark.parametrize("kind", ["roomba", "rovio"])
def test_stops_on_a_bump_and_on_a_lost_link(start_proxy, tmp_path, topic_log, intel_plan, kind):
    robot, _, progress, publisher = start_following(
        start_proxy, tmp_path, kind, f"{kind}_bump", intel_plan, topic_log
    )
    try:
        wait_until(lambda: np.hypot(*(true_position(robot) - START)) > 0.3, "moving")
        robot.set_bump(True)
        stopped = wait_until(
            lambda: (p := progress.latest()).state == PlanProgress.STOPPED and p, "a stop"
        )
        assert robot.bump_words in stopped.message and 0 < stopped.progress < 0.5
        wait_until(robot.halted, "the robot to halt")
        here = true_position(robot)
        time.sleep(0.6)
        assert np.array_equal(true_position(robot), here)
        robot.set_bump(False)
        # A new plan once the bump is cleared is followed again, until the link is lost.
        publisher.publish(path_message(intel_plan, 0.0, time.time()))
        wait_until(lambda: progress.latest().state == PlanProgress.FOLLOWING, "following again")
        robot.pull_link()
        lost = wait_until(
            lambda: (p := progress.latest()).state == PlanProgress.STOPPED and p, "a stop"
        )
        assert robot.link_words in lost.message
    finally:
        robot.close()
