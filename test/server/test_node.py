"""The server as roslaunch starts it, with a real roscore: a robot's data in, a map out, restarts.

A slice of the Intel log is published into /robot1/scan and /robot1/odom; the collector records
and pushes it; /davinci/build_map runs a job; the map is served by /davinci/get_map_section,
/davinci/static_map and the latched /davinci/map, and davinci_map_client (robot.launch map:=office)
republishes it on the robot's map topic. Then the server is restarted while a bag is still open:
it still serves the map, and the collector loses no bag.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import rospy
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap
from std_srvs.srv import Trigger

from davinci.msg import JobStatus, MapInfo
from davinci.ros.launch import ServerLaunch
from davinci.ros.playback import collector_subscribers, play_when_recorded
from davinci.srv import (
    BuildMap,
    GetJobStatus,
    GetMapSection,
    GetMapTrajectory,
    ListBags,
    ListJobs,
    ListMaps,
)

SERVICE_TIMEOUT = 60


def launch(state_dir: Path, log: Path) -> ServerLaunch:
    args = {
        "state_dir": state_dir,
        "robots": "robot1,robot2",
        "default_map": "office",
        "particles": 4,
        "resolution": 0.1,
        "odometry_noise": "0.02 0.005 0.005 0.02",
        "idle_close": 300,
        "split_duration": 300,
    }
    return ServerLaunch(args, log)


def call(name: str, service_type, **fields):
    return rospy.ServiceProxy(name, service_type)(**fields)


def play(bag: Path) -> None:
    play_when_recorded(bag, collector_subscribers("robot1"))


def scans_in_store() -> int:
    bags = call("/davinci/list_bags", ListBags, robot="robot1").bags
    return sum(
        dict(zip(b.topics, b.message_counts, strict=True)).get("/robot1/scan", 0) for b in bags
    )


def wait_job(job_id: str, timeout: float = 300) -> JobStatus:
    deadline = time.monotonic() + timeout
    while True:
        status = call("/davinci/job_status", GetJobStatus, job_id=job_id).status
        if status.state_name in ("succeeded", "failed"):
            return status
        assert time.monotonic() < deadline, f"job {job_id} still {status.state_name}"
        time.sleep(0.5)


class Latest:
    def __init__(self, topic: str, message_type) -> None:
        self.messages = []
        self.subscriber = rospy.Subscriber(topic, message_type, self.messages.append)

    def wait(self, predicate=lambda message: True, timeout: float = 60):
        deadline = time.monotonic() + timeout
        while not any(predicate(m) for m in self.messages):
            assert time.monotonic() < deadline, f"no matching message on {self.subscriber.name}"
            time.sleep(0.1)
        return [m for m in self.messages if predicate(m)][-1]


@pytest.fixture
def map_client(ros_test_node, tmp_path):
    log = (tmp_path / "map_client.log").open("w")
    # What a robot runs: robot.launch with map:= starts davinci_map_client in its namespace.
    process = subprocess.Popen(
        ["roslaunch", "davinci", "robot.launch", "robot:=scout", "map:=office"],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    yield process
    os.killpg(process.pid, signal.SIGINT)
    process.wait(timeout=30)


def test_robot_data_in_map_out_and_restarts(ros_test_node, intel_slices, tmp_path, map_client):
    state, log = tmp_path / "state", tmp_path / "launch.log"
    jobs = Latest("/davinci/jobs", JobStatus)
    robot_map = Latest("/scout/map", OccupancyGrid)
    server = launch(state, log)
    try:
        play(intel_slices[0])
        assert call("/data_collector/close_bags", Trigger).success
        assert scans_in_store() == 40

        # Bad requests: a clear answer, and the node keeps serving.
        unknown = call("/davinci/build_map", BuildMap, robots=["robot9"])
        assert not unknown.success and "unknown robot 'robot9'" in unknown.message
        empty = call("/davinci/build_map", BuildMap, robots=["robot2"])
        assert not empty.success and "no bags of robot2 in the store" in empty.message
        no_map = call("/davinci/get_map_section", GetMapSection, map_name="office")
        assert not no_map.success and "no map named 'office'" in no_map.message

        reply = call("/davinci/build_map", BuildMap, robots=["robot1"], map_name="office")
        assert reply.success, reply.message
        status = wait_job(reply.job_id)
        assert status.state_name == "succeeded", status.message
        assert status.map_version == 1
        progress = [m.progress for m in jobs.messages if m.job_id == reply.job_id]
        assert 0 < max(p for p in progress if p < 1) < 1 and progress[-1] == 1.0

        whole = call("/davinci/get_map_section", GetMapSection, map_name="office")
        assert whole.success
        grid = whole.map
        assert grid.info.resolution == pytest.approx(0.1)
        assert len(grid.data) == grid.info.width * grid.info.height
        assert 100 in grid.data and 0 in grid.data and -1 in grid.data
        x, y = grid.info.origin.position.x, grid.info.origin.position.y
        part = call(
            "/davinci/get_map_section",
            GetMapSection,
            map_name="office",
            x=x + 1,
            y=y + 1,
            width=2,
            height=1.5,
        ).map
        assert (part.info.width, part.info.height) == (20, 15)
        outside = call(
            "/davinci/get_map_section",
            GetMapSection,
            map_name="office",
            x=x - 500,
            y=y - 500,
            width=2,
            height=2,
        )
        assert not outside.success and "lies outside the map" in outside.message

        static = call("/davinci/static_map", GetMap).map
        assert static.data == grid.data
        latched = Latest("/davinci/map", OccupancyGrid).wait()
        assert latched.data == grid.data
        assert robot_map.wait().data == grid.data  # davinci_map_client's /map

        maps = call("/davinci/list_maps", ListMaps).maps
        assert [(m.name, m.version) for m in maps] == [("office", 1)]

        # The robot surveys more; the server is restarted while that bag is still open. (A crash,
        # SIGKILL, also loses what the recorder had not yet written to disk: test_spool covers
        # recovering what it had.)
        play(intel_slices[1])
        server.stop(signal.SIGINT)
        server = launch(state, log)
        assert Latest("/davinci/map", OccupancyGrid).wait().data == grid.data
        assert call("/davinci/static_map", GetMap).map.data == grid.data
        # The restarted server lists the job of its earlier run (jobs.json) and serves the path
        # the map was built along.
        listed = call("/davinci/list_jobs", ListJobs).jobs
        assert [(job.job_id, job.state) for job in listed] == [(reply.job_id, JobStatus.SUCCEEDED)]
        path = call("/davinci/get_map_trajectory", GetMapTrajectory, map_name="office").path
        stamps = [pose.header.stamp.to_sec() for pose in path.poses]
        assert path.header.frame_id == "map" and len(stamps) > 10 and stamps == sorted(stamps)
        deadline = time.monotonic() + 60
        while scans_in_store() < 80:
            assert time.monotonic() < deadline, f"only {scans_in_store()} of 80 scans stored"
            time.sleep(0.5)
        assert scans_in_store() == 80  # every scan recorded, none twice

        # A rebuild from both batches replaces the served map, and the robot's /map follows.
        again = call("/davinci/build_map", BuildMap, robots=["robot1"], map_name="office")
        assert wait_job(again.job_id).map_version == 2
        updated = Latest("/davinci/map_updated", MapInfo).wait(lambda m: m.version == 2)
        assert updated.name == "office"
        new_map = call("/davinci/get_map_section", GetMapSection, map_name="office").map
        assert robot_map.wait(lambda m: m.data == new_map.data).header.stamp == updated.created

        # A crash (everything SIGKILLed) while a third batch is being recorded: what the recorder
        # had written is recovered and pushed after the restart; only its unwritten tail is lost.
        play(intel_slices[2])
        server.stop(signal.SIGKILL)
        server = launch(state, log)
        deadline = time.monotonic() + 60
        while scans_in_store() == 80:
            assert time.monotonic() < deadline, "nothing of the crashed recorder's bag was stored"
            time.sleep(0.5)
        assert 80 < scans_in_store() <= 120
    finally:
        server.stop()
