"""The server's limits: oversize requests refused before any work, bad data failing its job
with the reason; and a restarted server's scratch space swept."""

from __future__ import annotations

import time

import numpy as np
import pytest
from test_core import finish
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.io.stream import ScanStream
from davinci.server.building import build_map_files
from davinci.server.core import DavinciServer, MapDefaults, RequestError, ServerConfig
from davinci.server.limits import Limits

QUICK = MapDefaults(particles=4, tasks=1, resolution=0.1, seed=3)


def make_server(tmp_path, store, limits: Limits | None = None) -> DavinciServer:
    config = ServerConfig(
        state_dir=tmp_path / "state",
        robots=["robot1"],
        defaults=QUICK,
        limits=limits or Limits(),
    )
    return DavinciServer(config, store, build_map_files)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"robots": [f"r{k}" for k in range(300_000)]}, "300000 robots exceed the limit of 16"),
        ({"bag_ids": ["0" * 16] * 5000}, "5000 bag ids exceed the limit of 2000"),
        ({"particles": 4294967295}, "particles exceed the limit of 500 (max_particles)"),
        ({"passes": 4294967295}, "(max_passes)"),
        ({"tasks": 100_000}, "(max_tasks)"),
    ],
)
def test_oversize_requests_are_refused_before_any_work(tmp_path, store, fields, message):
    server = make_server(tmp_path, store)
    started = time.monotonic()
    with pytest.raises(RequestError) as caught:
        server.build_map(**fields)
    assert message in str(caught.value)
    assert server.jobs.jobs() == []
    # Refused on the request's own sizes: 300 000 robot names are never looked up in the store.
    assert time.monotonic() - started < 5.0


def test_more_bags_than_the_limit_are_refused(tmp_path, store, intel_slices):
    for path in intel_slices:
        store.put("robot1", path)
    server = make_server(tmp_path, store, Limits(max_bags_per_job=2))
    with pytest.raises(RequestError, match=r"3 bags exceed the limit of 2 \(max_bags_per_job\)"):
        server.build_map(robots=["robot1"])


def bag_of(tmp_path, name: str, scans: list, like: ScanStream):
    path = tmp_path / f"{name}.bag"
    stream = ScanStream(like.source, like.max_range, like.laser_offset, scans, "robot1")
    write_bag(path, stream, robot="robot1")
    return path


@pytest.fixture(scope="module")
def intel() -> ScanStream:
    return open_scan_stream(INTEL_LOG)[:30]


def jumping(intel: ScanStream, metres: float) -> list:
    return [
        scan._replace(odom_pose=scan.odom_pose + np.array([metres * k, 0.0, 0.0]))
        for k, scan in enumerate(intel.scans)
    ]


@pytest.mark.parametrize(
    ("make_scans", "message"),
    [
        (lambda s: [x._replace(odom_pose=np.array([np.nan] * 3)) for x in s.scans], "NaN"),
        (lambda s: jumping(s, 10_000.0), "max_odometry_jump_m"),
        (lambda s: s.scans[:1], "no usable scans"),
        (lambda s: [x._replace(ranges=x.ranges * np.nan) for x in s.scans], "no usable scans"),
    ],
    ids=["nan-odometry", "10-km-jumps", "one-scan", "all-nan-ranges"],
)
def test_a_job_on_unusable_data_fails_with_the_reason(tmp_path, store, intel, make_scans, message):
    store.put("robot1", bag_of(tmp_path, "bad", make_scans(intel), intel))
    server = make_server(tmp_path, store)
    job = finish(server, server.build_map(robots=["robot1"]))
    assert job.state == "failed"
    assert message in job.message


def test_a_map_beyond_max_map_cells_fails_before_allocating(tmp_path, store, intel):
    # 3 m per scan stays under the jump limit but spans ~90 m: over 1 M cells at 0.1 m.
    store.put("robot1", bag_of(tmp_path, "long", jumping(intel, 3.0), intel))
    server = make_server(tmp_path, store, Limits(max_map_cells=1_000_000))
    job = finish(server, server.build_map())
    assert job.state == "failed"
    assert "exceeds the limit of 1000000 cells (max_map_cells)" in job.message


def test_a_restarted_server_removes_the_scratch_space_of_the_one_that_died(tmp_path, store):
    work = tmp_path / "state" / "job-work" / "0123abcd-left-by-a-kill"
    work.mkdir(parents=True)
    (work / "fetched.bag").write_bytes(b"\0" * 1024)
    server = make_server(tmp_path, store)
    assert list(server.work_dir.iterdir()) == []
