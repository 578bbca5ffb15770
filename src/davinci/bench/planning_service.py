"""The planning service as robots reach it: a real server (roslaunch) with the Intel map served,
and a batch of plans in one /davinci/make_plans call over ROS."""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped

from davinci.maps import OccupancyMap, write_map_server
from davinci.ros.convert import pose_from_xy_yaw
from davinci.ros.launch import ServerLaunch, free_port
from davinci.server.maps import MapRegistry
from davinci.srv import MakePlans


def seed_map(state_dir: Path, name: str, occ_map: OccupancyMap) -> None:
    """Put ``occ_map`` in the server's map registry as version 1 of ``name``."""
    with tempfile.TemporaryDirectory() as tmp:
        write_map_server(tmp, occ_map)
        MapRegistry(Path(state_dir) / "maps").publish(name, Path(tmp), "seeded", ["robot1"])


def pose_stamped(x: float, y: float, yaw: float = 0.0) -> PoseStamped:
    message = PoseStamped(pose=pose_from_xy_yaw(x, y, yaw))
    message.header.frame_id = "map"
    return message


@contextlib.contextmanager
def served(occ_map: OccupancyMap, name: str = "intel") -> Iterator[ServerLaunch]:
    """The server launched with ``occ_map`` served as ``name`` (its own ROS master if none)."""
    with tempfile.TemporaryDirectory() as state:
        seed_map(Path(state), name, occ_map)
        if "ROS_MASTER_URI" not in os.environ:
            os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{free_port()}/"
        server = ServerLaunch(
            {"state_dir": state, "default_map": name, "robot_radii": "robot1:0.2,wide:0.45"},
            Path(state) / "launch.log",
        )
        try:
            yield server
        finally:
            server.stop()


def call_batch(pairs: np.ndarray, map_name: str = "intel"):
    """/davinci/make_plans for (N, 2, 2) start/goal pairs; (response, seconds)."""
    proxy = rospy.ServiceProxy("/davinci/make_plans", MakePlans)
    began = time.perf_counter()
    response = proxy(
        map_name=map_name,
        robots=["robot1"] * len(pairs),
        starts=[pose_stamped(*start) for start, _ in pairs],
        goals=[pose_stamped(*goal) for _, goal in pairs],
    )
    return response, time.perf_counter() - began


def batch_seconds(
    occ_map: OccupancyMap, pairs: np.ndarray, repeats: int = 5
) -> tuple[float, list[float], int]:
    """Seconds of a first batch call (it inflates the costmap), of ``repeats`` more, and the
    number planned."""
    with served(occ_map):
        if not rospy.core.is_initialized():
            rospy.init_node("planning_bench", anonymous=True, disable_signals=True)
        _, first = call_batch(pairs)
        timed = [call_batch(pairs) for _ in range(repeats)]
    return first, [seconds for _, seconds in timed], sum(timed[-1][0].planned)
