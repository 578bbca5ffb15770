"""The fault and load suite: clients mixing uploads, map reads and builds against server.launch
on HDFS while the gateway, the server, a recorder, the NameNode and the DataNode are each
killed with SIGKILL at a random moment (and restarted: by roslaunch, the collector, or here).

``make test`` runs a short bounded round; ``DAVINCI_LONG=1`` (``make bench``) a longer one with
more clients. Figures go to DAVINCI_FIGURES when it is set (docs/reliability.md).
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import time
from pathlib import Path

import pytest
from gateway.http_client import api
from testpaths import INTEL_LOG

from davinci.hadoop.cluster import ClusterConfig, free_loopback_ports
from davinci.hadoop.daemons import DAEMONS, running_pid, start_daemon
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.lifecycle import format_cluster, start_cluster, stop_cluster, wait_until_ready
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.store import open_store
from reliability.faults import kill_recorder, run_faults
from reliability.launched import launch_server

LONG = os.environ.get("DAVINCI_LONG") == "1"
CLIENTS, DURATION_S, BAGS = (8, 300.0, 120) if LONG else (3, 60.0, 18)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A cluster of its own. Free ports are picked before the daemons bind them, and other runs
    on this machine may take one meanwhile: then it starts again on fresh ports."""
    for attempt in range(3):
        config = ClusterConfig(
            tmp_path_factory.mktemp("faults-hadoop"), ports=free_loopback_ports()
        )
        format_cluster(config)
        try:
            start_cluster(config)
            break
        except HadoopError as error:
            if "Address already in use" not in str(error) or attempt == 2:
                raise
    yield config
    stop_cluster(config)


def unique_bags(folder: Path, count: int) -> list[tuple[str, bytes, str]]:
    """``count`` bags of distinct content (slices of Intel), robot1's and robot2's."""
    stream = open_scan_stream(INTEL_LOG)
    size = min(15, len(stream) // count)  # Intel's 910 scans: 120 bags of 7
    bags = []
    for k in range(count):
        robot = ("robot1", "robot2")[k % 2]
        path = folder / f"bag-{k}.bag"
        write_bag(path, stream[size * k : size * (k + 1)], robot=robot)
        body = path.read_bytes()
        bags.append((robot, body, hashlib.sha256(body).hexdigest()))
    return bags


def restart_daemon(cluster: ClusterConfig, name: str) -> None:
    daemon = next(d for d in DAEMONS if d.name == name)
    os.kill(running_pid(cluster, daemon), signal.SIGKILL)
    time.sleep(2.0)
    start_daemon(cluster, daemon)
    wait_until_ready(cluster, [d for d in DAEMONS if not d.optional], timeout=180)


def debris(state: Path, store) -> list[str]:
    """What a crash may leave and a restart must have removed (the launch is stopped)."""
    left = [str(p) for p in (state / "gateway-uploads").rglob("*") if p.is_file()]
    left += [str(p) for p in (state / "job-work").glob("*")]
    area = store.area
    for robot in area.list_dir("bags"):
        for day in area.list_dir(f"bags/{robot}") if robot != "_by_id" else []:
            ages = area.ages(f"bags/{robot}/{day}")
            left += [f"bags/{robot}/{day}/{name}" for name in ages if name.startswith(".")]
            left += [
                f"bags/{robot}/{day}/{name}"
                for name in ages
                if name.endswith(".bag") and name.removesuffix(".bag") + ".json" not in ages
            ]
    left += [
        f"bags/_by_id/{bag_id}" for bag_id in area.ages("bags/_by_id") if store.get(bag_id) is None
    ]
    return left


def test_every_acknowledged_upload_survives_random_kills(tmp_path, tokens, cluster, intel_bag_60):
    env = cluster.client_env()
    os.environ.update({key: env[key] for key in ("HADOOP_CONF_DIR", "LIBHDFS_OPTS", "PATH")})
    running = launch_server(
        tmp_path,
        tokens,
        robots="robot1,robot2",
        store="hdfs",
        hdfs_uri=cluster.namenode_uri,
        particles=3,
        resolution=0.2,
        upload_idle_timeout_s=5,
        rate_per_s=10_000,
        rate_burst=10_000,
    )
    try:
        first = api(running.gateway, "POST", "/bags?robot=robot1&build=1", body=intel_bag_60)
        assert first.status == 201, first.body
        deadline = time.monotonic() + 300
        while api(running.gateway, "GET", "/maps").json()["maps"] == []:
            assert time.monotonic() < deadline, "the first map was never built"
            time.sleep(0.5)
        faults = {
            "gateway": lambda: running.kill("/http_gateway"),
            "server": lambda: running.kill("/davinci_server"),
            "recorder": lambda: kill_recorder(running),
            "namenode": lambda: restart_daemon(cluster, "namenode"),
            "datanode": lambda: restart_daemon(cluster, "datanode"),
        }
        bags = unique_bags(tmp_path, BAGS)
        outcome = run_faults(running, bags, faults, clients=CLIENTS, duration_s=DURATION_S, seed=7)
        running.wait_for_server()
        jobs = {}
        deadline = time.monotonic() + 900
        for job_id in outcome.jobs:
            while True:
                answer = api(running.gateway, "GET", f"/jobs/{job_id}")
                if answer.status == 200 and answer.json()["state_name"] in ("succeeded", "failed"):
                    jobs[job_id] = answer.json()
                    break
                assert time.monotonic() < deadline, f"job {job_id} never finished: {answer.body}"
                time.sleep(1.0)
    finally:
        running.launch.stop()
    store = open_store("hdfs", uri=cluster.namenode_uri)
    records = [r for r in store.list() if not r.uploader.startswith("collector:")]
    by_sha: dict[str, int] = {}
    for record in records:
        by_sha[record.sha256] = by_sha.get(record.sha256, 0) + 1
    figures = outcome.figures()
    figures["jobs_failed"] = sum(job["state_name"] == "failed" for job in jobs.values())
    figures.update(clients=CLIENTS, duration_s=DURATION_S, bags=BAGS)
    print(f"faults: {figures}")
    if os.environ.get("DAVINCI_FIGURES"):
        with open(os.environ["DAVINCI_FIGURES"], "a") as out:
            out.write(json.dumps({"faults": figures}) + "\n")
    assert outcome.unexpected == []
    assert sorted(name for _, name in outcome.kills) == sorted(faults)
    assert len(outcome.acknowledged) + len(outcome.abandoned) == BAGS
    for sha, bag_id in outcome.acknowledged.items():
        assert by_sha.get(sha) == 1, f"acknowledged bag {bag_id} stored {by_sha.get(sha, 0)} times"
        assert store.get(bag_id) is not None
    assert not outcome.abandoned & set(by_sha), "a half-sent upload became visible"
    assert jobs, "no build was queued during the run"
    for job in jobs.values():
        assert job["state_name"] == "succeeded" or job["message"], job
    assert debris(running.state_dir, store) == []
