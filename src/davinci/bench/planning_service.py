"""The planning service as robots reach it: a real server (roslaunch) with the Intel map served,
and a batch of plans in one /davinci/make_plans call over ROS."""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped

from davinci.maps import OccupancyMap, write_map_server
from davinci.ros.convert import pose_from_xy_yaw
from davinci.ros.launch import ServerLaunch, descendants, free_port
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


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds a process has used (/proc/<pid>/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def server_pid(server: ServerLaunch) -> int:
    for pid in descendants(server.process.pid):
        with contextlib.suppress(OSError):
            if b"davinci_server" in Path(f"/proc/{pid}/cmdline").read_bytes():
                return pid
    raise RuntimeError("no davinci_server process below the launch")


@dataclass
class BatchTimes:
    first: float
    """Seconds of the first call (it inflates the costmap)."""
    wall: list[float]
    server_cpu: list[float]
    """CPU seconds the server process spent on each call: what a busy, shared machine does not
    inflate (wall time there waits for other work)."""
    planned: int


def batch_seconds(occ_map: OccupancyMap, pairs: np.ndarray, repeats: int = 5) -> BatchTimes:
    """Time a first batch call of ``pairs`` and ``repeats`` more."""
    with served(occ_map) as server:
        if not rospy.core.is_initialized():
            rospy.init_node("planning_bench", anonymous=True, disable_signals=True)
        pid = server_pid(server)
        _, first = call_batch(pairs)
        times = BatchTimes(first, [], [], 0)
        for _ in range(repeats):
            before = cpu_seconds(pid)
            response, seconds = call_batch(pairs)
            times.server_cpu.append(cpu_seconds(pid) - before)
            times.wall.append(seconds)
        times.planned = sum(response.planned)
    return times
