"""The server's logic with a real store and real FastSLAM: requests, versions, restarts."""

from __future__ import annotations

import dataclasses
import json
import time

import pytest

from davinci.server.building import build_map_files
from davinci.server.core import DavinciServer, MapDefaults, RequestError, ServerConfig

QUICK = MapDefaults(particles=4, tasks=2, resolution=0.1, seed=3)


def make_server(tmp_path, store, **overrides) -> DavinciServer:
    config = ServerConfig(
        state_dir=tmp_path / "state", robots=["robot1", "robot2"], defaults=QUICK, **overrides
    )
    return DavinciServer(config, store, build_map_files)


def finish(server: DavinciServer, job, timeout: float = 300):
    deadline = time.monotonic() + timeout
    while not job.finished:
        assert time.monotonic() < deadline, f"job still {job.state}: {job.message}"
        time.sleep(0.1)
    return job


@pytest.mark.parametrize(
    ("request_fields", "message"),
    [
        ({"robots": ["robot9"]}, "unknown robot 'robot9' (robots: robot1, robot2)"),
        ({"robots": ["../etc"]}, "invalid robot name '../etc'"),
        ({"map_name": "a/b"}, "invalid map name 'a/b'"),
        ({"mode": "magic"}, "unknown mode 'magic': use rbpf or faithful"),
        ({"robots": ["robot2"]}, "no bags of robot2 in the store: nothing to build from"),
        ({"bag_ids": ["0123456789abcdef"]}, "unknown bag id '0123456789abcdef'"),
        ({"robots": ["robot1"], "start": 1e9, "end": 1.1e9}, "no bags of robot1 between"),
    ],
)
def test_bad_build_requests_say_why(tmp_path, store, intel_slices, request_fields, message):
    store.put("robot1", intel_slices[0])
    server = make_server(tmp_path, store)
    with pytest.raises(RequestError) as caught:
        server.build_map(**request_fields)
    assert message in str(caught.value)
    assert server.jobs.jobs() == []


def test_the_servers_odometry_noise_reaches_the_filter(tmp_path, store, intel_slices):
    store.put("robot1", intel_slices[0])
    noisy = dataclasses.replace(QUICK, odometry_noise=(0.02, 0.005, 0.005, 0.02))
    server = DavinciServer(
        ServerConfig(state_dir=tmp_path / "state", robots=["robot1"], defaults=noisy),
        store,
        build_map_files,
    )
    job = finish(server, server.build_map(robots=["robot1"]))
    assert job.state == "succeeded", job.message
    assert job.request["settings"]["alphas"] == [0.02, 0.005, 0.005, 0.02]
    version = server.maps.get(job.map_name)
    report = json.loads((server.maps.directory(version) / "report.json").read_text())
    assert report["config"]["alphas"] == [0.02, 0.005, 0.005, 0.02]


def test_a_job_builds_a_served_version_and_a_restart_reloads_it(tmp_path, store, intel_slices):
    maps_seen = []
    store.put("robot1", intel_slices[0], uploader="test")
    server = DavinciServer(
        ServerConfig(state_dir=tmp_path / "state", robots=["robot1"], defaults=QUICK),
        store,
        build_map_files,
        on_map=maps_seen.append,
    )
    job = finish(server, server.build_map(robots=["robot1"], map_name="office"))
    assert job.state == "succeeded", job.message
    assert job.map_version == 1 and job.progress == 1.0
    assert [version.version for version in maps_seen] == [1]

    version, whole = server.map_section("office")
    assert (whole.width, whole.height) == (version.width, version.height)
    assert whole.resolution == pytest.approx(0.1)
    assert (whole.data == 100).any() and (whole.data == 0).any()
    x0, x1, y0, y1 = whole.extent()
    _, part = server.map_section("office", 1, x0 + 1, y0 + 1, 2.0, 3.0)
    assert (part.width, part.height) == (20, 30)
    with pytest.raises(RequestError, match="lies outside the map"):
        server.map_section("office", 0, x1 + 100, y1 + 100, 5, 5)
    with pytest.raises(RequestError, match="map 'office' has no version 7"):
        server.map_section("office", 7)
    with pytest.raises(RequestError, match="no map named 'lab'"):
        server.map_section("lab")

    # A robot surveys more: a second batch, a rebuild, a new version served.
    store.put("robot1", intel_slices[1], uploader="test")
    second = finish(server, server.build_map(map_name="office"))
    assert second.state == "succeeded" and second.map_version == 2
    assert len(second.request["bag_ids"]) == 2
    assert [v.version for v in server.list_maps("office")] == [1, 2]
    server.shutdown()

    # A restarted server (same state dir) serves the same versions.
    again = make_server(tmp_path, store)
    assert [v.version for v in again.list_maps()] == [1, 2]
    assert again.jobs.get(job.job_id).state == "succeeded"
    # A new server machine with an empty state dir reloads the versions from the store.
    fresh = DavinciServer(
        ServerConfig(state_dir=tmp_path / "elsewhere", robots=["robot1"]), store, build_map_files
    )
    assert (fresh.map_section("office")[1].data == again.map_section("office")[1].data).all()


def test_a_failed_job_keeps_the_served_version(tmp_path, store, intel_slices):
    store.put("robot1", intel_slices[0])
    server = make_server(tmp_path, store)
    assert finish(server, server.build_map(map_name="office")).state == "succeeded"
    # The bag disappears from under the store (a broken disk): the job fails, version 1 stays.
    record = store.list()[0]
    (store.area.root / record.path).write_bytes(b"not a bag any more")
    failed = finish(server, server.build_map(map_name="office"))
    assert failed.state == "failed" and "cannot read bag" in failed.message
    assert [v.version for v in server.list_maps("office")] == [1]


def test_periodic_rebuild_when_new_bags_arrived(tmp_path, store, intel_slices):
    store.put("robot1", intel_slices[0])
    server = make_server(tmp_path, store, rebuild_after_s=60.0, rebuild_maps={"office": ["robot1"]})
    first = server.rebuild_due(now=time.time())
    assert len(first) == 1  # never built: its bags are new
    finish(server, first[0])
    assert server.rebuild_due(now=time.time() + 120) == []  # nothing new since
    store.put("robot1", intel_slices[1])
    assert server.rebuild_due(now=time.time() + 10) == []  # new, but built too recently
    later = server.rebuild_due(now=time.time() + 120)
    assert [job.map_name for job in later] == ["office"]
    assert finish(server, later[0]).map_version == 2
