"""Crashes of single parts of server.launch, each by SIGKILL: what comes back, what is cleaned."""

from __future__ import annotations

import os
import signal
import time

from gateway.http_client import api

from davinci.ros.launch import descendants
from reliability.launched import alive, launch_server, processes_with


def test_a_killed_server_is_respawned_and_finishes_its_queue(tmp_path, tokens, long_bag):
    running = launch_server(tmp_path, tokens, particles=30, robots="robot1")
    try:
        answer = api(
            running.gateway, "POST", "/bags?robot=robot1&build=1", body=long_bag.read_bytes()
        )
        assert answer.status == 201, answer.body
        job_id = answer.json()["job_id"]
        deadline = time.monotonic() + 120
        while api(running.gateway, "GET", f"/jobs/{job_id}").json()["state_name"] != "running":
            assert time.monotonic() < deadline
            time.sleep(0.2)
        time.sleep(1.0)  # into the job: its scratch copy of the bag is on disk
        killed = running.kill("/davinci_server")
        assert list((running.state_dir / "job-work").iterdir())  # what the kill left
        running.wait_for_node("/davinci_server", other_than=killed)
        deadline = time.monotonic() + 600
        while True:
            status = api(running.gateway, "GET", f"/jobs/{job_id}")
            if status.status == 200 and status.json()["state_name"] in ("succeeded", "failed"):
                break
            assert time.monotonic() < deadline, status.body
            time.sleep(0.5)
        assert status.json()["state_name"] == "succeeded", status.body
        assert list((running.state_dir / "job-work").iterdir()) == []
        assert api(running.gateway, "GET", "/maps/building.png").status == 200
    finally:
        running.launch.stop()


def test_recorders_die_with_their_collector_and_with_the_launch(tmp_path, tokens):
    running = launch_server(tmp_path, tokens, robots="robot1,robot2")
    spool = str(running.state_dir / "spool")
    try:
        collector = running.wait_for_node("/data_collector")
        deadline = time.monotonic() + 60
        while len(processes_with(f"-o {spool}")) < 2:  # rosbag record's wrappers, one a robot
            assert time.monotonic() < deadline, processes_with(spool)
            time.sleep(0.2)
        recorders = descendants(collector)  # leashes, rosbag wrappers, record binaries
        assert len(recorders) >= 6
        os.kill(collector, signal.SIGKILL)
        deadline = time.monotonic() + 60
        while left := [pid for pid in recorders if alive(pid)]:
            assert time.monotonic() < deadline, f"recorders outlived their collector: {left}"
            time.sleep(0.2)
        running.wait_for_node("/data_collector", other_than=collector)  # respawned
    finally:
        running.launch.stop()
    time.sleep(1.0)
    assert processes_with(spool) == []  # a clean shutdown leaves no recorder behind
