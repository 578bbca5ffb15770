"""roomba_proxy driving a 20 m plan on the Intel map by pure pursuit on its odometry, against
the OI emulator on a real pty: the emulated robot's true end pose is near the goal, and it stops
when the emulator raises a bump or the serial link is pulled."""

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
from davinci.maps import read_map_server
from davinci.msg import PlanProgress
from davinci.planning import inflate, make_plan
from davinci.proxies.pure_pursuit import PursuitSettings
from davinci.proxies.ros_messages import POSE_VARIANCE
from davinci.ros.convert import path_message

from .conftest import wait_until

START, GOAL = (12.7, -8.5), (3.5, -20.8)
SPEED = 0.45


@pytest.fixture(scope="module")
def intel_plan(tmp_path_factory) -> np.ndarray:
    occ_map = read_map_server(
        cached_map_at_poses(tmp_path_factory.mktemp("intel"), INTEL_LOG, INTEL_REFERENCE)
    )
    plan = make_plan(inflate(occ_map, 0.2), START, GOAL)
    assert 19.0 < plan.length < 21.0
    return plan.points


def start_following(start_proxy, tmp_path, robot: str, points: np.ndarray, topic_log):
    heading = math.atan2(*(points[min(10, len(points) - 1)] - points[0])[::-1])
    emulator = RoombaPtyEmulator(
        tmp_path / robot, RoombaSimulation(x=points[0][0], y=points[0][1], theta=heading)
    )
    emulator.plug_in()
    proxy = start_proxy(
        "roomba_proxy",
        robot=robot,
        port=str(emulator.link),
        initial_pose=f"{points[0][0]} {points[0][1]} {heading}",
        follow_speed=SPEED,
    )
    wait_until(lambda: any(c[0] == 148 for c in emulator.commands()), "the stream", log=proxy.log)
    progress = topic_log(f"/{robot}/plan_progress", PlanProgress)
    publisher = rospy.Publisher(f"/{robot}/plan", Path, queue_size=1, latch=True)
    wait_until(lambda: publisher.get_num_connections() > 0, "the proxy to subscribe the plan")
    publisher.publish(path_message(points, 0.0, time.time()))
    wait_until(
        lambda: (p := progress.latest()) and p.state == PlanProgress.FOLLOWING,
        "following",
        log=proxy.log,
    )
    return emulator, proxy, progress


def true_pose(emulator: RoombaPtyEmulator) -> tuple[float, float, float]:
    with emulator.lock:
        return emulator.robot.x, emulator.robot.y, emulator.robot.theta


def test_drives_a_20_m_plan_to_the_goal(start_proxy, tmp_path, topic_log, intel_plan) -> None:
    emulator, proxy, progress = start_following(
        start_proxy, tmp_path, "roomba_follow", intel_plan, topic_log
    )
    worst_off_path = 0.0
    try:
        deadline = time.monotonic() + 3 * 20.0 / SPEED + 60
        while (latest := progress.latest()).state == PlanProgress.FOLLOWING:
            assert time.monotonic() < deadline, proxy.log()
            x, y, _ = true_pose(emulator)
            worst_off_path = max(worst_off_path, float(np.min(np.hypot(*(intel_plan - (x, y)).T))))
            time.sleep(0.1)
        assert latest.state == PlanProgress.REACHED, latest.message
        wait_until(lambda: emulator.robot.right_mm_s == emulator.robot.left_mm_s == 0, "a stop")
        x, y, _ = true_pose(emulator)
    finally:
        emulator.unplug()
    # The emulator's wheels do not slip, so the proxy's odometry stays within the error it
    # states (POSE_VARIANCE), and the follower stops within its goal tolerance of the goal.
    bound = PursuitSettings().goal_tolerance + math.sqrt(POSE_VARIANCE[0])
    error = math.hypot(x - intel_plan[-1][0], y - intel_plan[-1][1])
    print(f"true end pose {error:.3f} m from the goal, at most {worst_off_path:.3f} m off the path")
    assert error <= bound
    assert worst_off_path < 0.2  # the plan keeps 0.2 m (the radius) from walls
    assert latest.progress == 1.0


def test_stops_on_a_bump_and_on_a_lost_link(start_proxy, tmp_path, topic_log, intel_plan):
    emulator, _proxy, progress = start_following(
        start_proxy, tmp_path, "roomba_bump", intel_plan, topic_log
    )
    try:
        wait_until(lambda: math.hypot(*(np.array(true_pose(emulator)[:2]) - START)) > 0.3, "moving")
        with emulator.lock:
            emulator.robot.bump_left = True
        stopped = wait_until(
            lambda: (p := progress.latest()).state == PlanProgress.STOPPED and p, "a stop"
        )
        assert "left bump" in stopped.message and 0 < stopped.progress < 0.5
        wait_until(lambda: emulator.robot.right_mm_s == emulator.robot.left_mm_s == 0, "halted")
        here = true_pose(emulator)
        time.sleep(0.5)
        assert true_pose(emulator) == here
        with emulator.lock:
            emulator.robot.bump_left = False
        # A new plan after the bump is cleared: followed again until the link is pulled.
        publisher = rospy.Publisher("/roomba_bump/plan", Path, queue_size=1, latch=True)
        publisher.publish(path_message(intel_plan, 0.0, time.time()))
        wait_until(lambda: progress.latest().state == PlanProgress.FOLLOWING, "following again")
        emulator.unplug()
        lost = wait_until(
            lambda: (p := progress.latest()).state == PlanProgress.STOPPED and p, "a stop"
        )
        assert "link" in lost.message
    finally:
        emulator.unplug()
