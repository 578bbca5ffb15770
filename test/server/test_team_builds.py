"""Team builds through the server: several robots' bags make one map, a batch refines a served
version, every version records its lineage, and bad requests change nothing (issue 12)."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.io.trajectory import read_team_trajectory
from davinci.server.building import build_map_files
from davinci.server.core import DavinciServer, MapDefaults, RequestError, ServerConfig
from davinci.sim import simulate
from davinci.store import open_store
from davinci.team.split import split_stream

QUICK = MapDefaults(particles=10, resolution=0.05, seed=0)


@pytest.fixture(scope="module")
def robot_bags(tmp_path_factory) -> dict[str, Path]:
    """robot1 and robot2: the first 240 Intel scans as two robots (unrelated odometry frames);
    robot3: a warehouse that is not Intel."""
    folder = tmp_path_factory.mktemp("robots")
    bags = {}
    for robot in split_stream(open_scan_stream(INTEL_LOG)[:240], 2, seed=1):
        bags[robot.robot] = folder / f"{robot.robot}.bag"
        write_bag(bags[robot.robot], robot)
    bags["robot3"] = folder / "robot3.bag"
    write_bag(bags["robot3"], simulate("warehouse", seed=2, route_fraction=0.3).stream, "robot3")
    return bags


def finish(job, timeout: float = 600):
    deadline = time.monotonic() + timeout
    while not job.finished:
        assert time.monotonic() < deadline, f"job still {job.state}: {job.message}"
        time.sleep(0.2)
    return job


@pytest.fixture(scope="module")
def server(tmp_path_factory, robot_bags) -> DavinciServer:
    """A server with the three robots' bags and map ``intel`` version 1 built from robot1's."""
    folder = tmp_path_factory.mktemp("server")
    store = open_store("local", root=folder / "store")
    for robot, bag in robot_bags.items():
        store.put(robot, bag)
    config = ServerConfig(state_dir=folder / "state", robots=sorted(robot_bags), defaults=QUICK)
    server = DavinciServer(config, store, build_map_files)
    assert finish(server.build_map(robots=["robot1"], map_name="intel")).state == "succeeded"
    return server


def test_two_robots_make_one_map(server) -> None:
    job = finish(server.build_map(robots=["robot1", "robot2"], map_name="team"))
    assert job.state == "succeeded", job.message
    team = server.maps.get("team", 1)
    assert team.robots == ("robot1", "robot2") and team.base == ""
    assert len(team.bag_ids) == 2
    paths = read_team_trajectory(server.maps.directory(team) / "trajectory.txt")
    assert sorted(paths) == ["robot1", "robot2"]
    report = json.loads((server.maps.directory(team) / "report.json").read_text())
    assert len(report["team"]["batches"][1]["placement"]["matches"]) >= 2


def test_a_batch_refines_a_served_version_and_records_its_lineage(server) -> None:
    first = server.maps.get("intel", 1)
    before = (server.maps.directory(first) / "map.pgm").read_bytes()
    job = finish(server.build_map(robots=["robot2"], base_map="intel@1"))
    assert job.state == "succeeded", job.message
    refined = server.maps.get("intel", job.map_version)
    assert refined.base == "intel@1" and refined.robots == ("robot2",)
    assert refined.bag_ids == tuple(r.bag_id for r in server.store.list(robot="robot2"))
    assert (server.maps.directory(first) / "map.pgm").read_bytes() == before
    assert [v.base for v in server.list_maps("intel")][:2] == ["", "intel@1"]


@pytest.mark.parametrize(
    ("base_map", "message"),
    [
        ("nomap", r"no map named 'nomap'"),
        ("intel@7", r"map 'intel' has no version 7"),
        ("intel@x", r"invalid map version in 'intel@x': use NAME@N"),
    ],
)
def test_a_missing_base_map_is_refused_before_any_work(server, base_map, message) -> None:
    jobs = len(server.jobs.jobs())
    with pytest.raises(RequestError, match=message):
        server.build_map(robots=["robot1"], base_map=base_map)
    assert len(server.jobs.jobs()) == jobs


def test_a_batch_that_cannot_be_placed_fails_the_job_and_publishes_nothing(server) -> None:
    versions = [v.version for v in server.list_maps("intel")]
    job = finish(server.build_map(robots=["robot3"], base_map="intel@1"))
    assert job.state == "failed"
    assert "robot3" in job.message and "could not be placed" in job.message
    assert [v.version for v in server.list_maps("intel")] == versions
