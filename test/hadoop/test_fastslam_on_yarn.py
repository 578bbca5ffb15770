"""FastSLAM as MapReduce jobs on the real cluster: same answer as local, retries, failures."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from davinci.backends.hadoop import HadoopBackend
from davinci.backends.local import LocalBackend
from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.lifecycle import format_cluster
from davinci.io import ScanStream, open_scan_stream
from davinci.io.bag import write_bag
from davinci.pipeline.single import MappingResult, run_mapping
from davinci.sim import simulate
from davinci.slam.config import SlamConfig
from davinci.slam.mapreduce import pass_windows

# 0.10 m cells keep these runs quick (the default is 0.05 m).
TWO_PASSES = SlamConfig(particles=8, tasks=2, passes=2, seed=3, resolution=0.1)
ONE_PASS = SlamConfig(particles=6, tasks=3, passes=1, seed=5, resolution=0.1)


@pytest.fixture(scope="module")
def simulated_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short simulated office run (117 scans) as a real bag on disk."""
    bag = tmp_path_factory.mktemp("sim") / "office.bag"
    write_bag(bag, simulate("office", seed=1, scan_period=2.0).stream, robot="robot1")
    return bag


@pytest.fixture(scope="module")
def stream(simulated_bag: Path) -> ScanStream:
    return open_scan_stream(simulated_bag)


def local_result(stream: ScanStream, config: SlamConfig) -> MappingResult:
    return run_mapping(stream, config, LocalBackend(workers=1))


def hdfs_names(backend: HadoopBackend, key: str) -> list[str]:
    return backend.area.list_dir(key)


def test_hadoop_and_local_backends_give_the_same_trajectory_and_map(
    hadoop_cluster: ClusterConfig, stream: ScanStream
) -> None:
    backend = HadoopBackend(hadoop_cluster.state_dir)
    applications, reports = [], []
    backend.on_application = applications.append
    on_yarn = run_mapping(stream, TWO_PASSES, backend, lambda n: reports.append((time.time(), n)))
    local = local_result(stream, TWO_PASSES)
    np.testing.assert_array_equal(on_yarn.trajectory, local.trajectory)
    np.testing.assert_array_equal(on_yarn.log_odds, local.log_odds)
    assert on_yarn.report["backend"] == "hadoop"
    # One job per pass, one map task per island, each really run by YARN.
    assert len(backend.pass_results) == 2
    assert [a.application_id for a in applications] == [
        r.application_id for r in backend.pass_results
    ]
    for result in backend.pass_results:
        assert result.application_id.startswith("application_")
        rm_proxy = hadoop_cluster.http_url("RM_HTTP_PORT", f"/proxy/{result.application_id}/")
        assert result.tracking_url == rm_proxy
        assert sorted(t["island"] for t in result.timings) == [0, 1]
        assert result.job_overhead > 0
        assert result.hdfs_bytes_read > 0
    # Progress came from the map tasks' counters while the jobs ran, not only at their ends.
    assert sum(n for _, n in reports) == len(stream) * TWO_PASSES.island_count
    first = backend.pass_results[0]
    start, stop = pass_windows(TWO_PASSES, len(stream))[0]
    during = [n for t, n in reports if t < first.finished]
    assert during, reports
    assert 0 < sum(during) <= (stop - start) * TWO_PASSES.island_count
    # The job files are gone once the run is over; the uploaded log stays for the next run.
    assert backend.run_id not in hdfs_names(backend, "jobs")
    assert hdfs_names(backend, "inputs")


def test_a_map_task_that_crashes_is_retried_and_the_result_is_unchanged(
    hadoop_cluster: ClusterConfig, stream: ScanStream
) -> None:
    backend = HadoopBackend(hadoop_cluster.state_dir, crash_islands="1")
    on_yarn = run_mapping(stream, ONE_PASS, backend)
    np.testing.assert_array_equal(on_yarn.trajectory, local_result(stream, ONE_PASS).trajectory)
    attempts = {t["island"]: t["attempt"] for t in backend.pass_results[0].timings}
    assert attempts == {0: 0, 1: 1, 2: 0}  # island 1 succeeded on its second attempt


def test_a_failed_job_leaves_no_output(hadoop_cluster: ClusterConfig, stream: ScanStream) -> None:
    backend = HadoopBackend(hadoop_cluster.state_dir, crash_islands="0", map_attempts=1)
    with pytest.raises(HadoopError, match=r"MapReduce job application_\d+_\d+ failed"):
        run_mapping(stream, ONE_PASS, backend)
    assert backend.run_id not in hdfs_names(backend, "jobs")
    assert backend.run_id not in hdfs_names(backend, "runs")


def davinci(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(Path(sys.executable).with_name("davinci")), *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_cli_maps_a_local_file_and_an_hdfs_url_and_publishes_to_hdfs(
    hadoop_cluster: ClusterConfig, simulated_bag: Path, stream: ScanStream, tmp_path: Path
) -> None:
    env = dict(hadoop_cluster.client_env(), DAVINCI_HADOOP_STATE=str(hadoop_cluster.state_dir))
    common = ["--backend", "hadoop", "--particles", "6", "--tasks", "3", "--seed", "5"]
    common += ["--resolution", "0.1"]
    first = davinci(env, "map", str(simulated_bag), "-o", str(tmp_path / "a"), *common)
    assert first.returncode == 0, first.stderr
    published = next(line for line in first.stdout.splitlines() if line.startswith("hdfs: "))
    run_uri = published.removeprefix("hdfs: ")
    listing = subprocess.run(
        ["hadoop", "fs", "-ls", "-C", run_uri], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    assert {Path(p).name for p in listing} >= {"map.yaml", "map.pgm", "map.png", "trajectory.txt"}
    # The log was uploaded by the first run; map it again straight from HDFS.
    uploaded = subprocess.run(
        ["hadoop", "fs", "-ls", "-C", "-R", "/davinci/inputs"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    bag_url = hadoop_cluster.namenode_uri + next(p for p in uploaded if p.endswith("office.bag"))
    second = davinci(env, "map", bag_url, "-o", str(tmp_path / "b"), *common)
    assert second.returncode == 0, second.stderr
    expected = local_result(stream, ONE_PASS).trajectory
    for out in ("a", "b"):
        trajectory = np.loadtxt(tmp_path / out / "trajectory.txt")
        np.testing.assert_allclose(trajectory[:, 1:], expected[:, 1:], atol=1e-5)


def test_cli_fails_fast_when_hdfs_is_down(
    tmp_path: Path, simulated_bag: Path, unused_cluster_ports: dict[str, int]
) -> None:
    # A formatted cluster whose daemons never started: nothing listens on its NameNode port.
    stopped = ClusterConfig(tmp_path / "stopped", ports=unused_cluster_ports)
    format_cluster(stopped)
    env = dict(stopped.client_env(), DAVINCI_HADOOP_STATE=str(stopped.state_dir))
    out = tmp_path / "out"
    result = davinci(env, "map", str(simulated_bag), "-o", str(out), "--backend", "hadoop")
    assert result.returncode == 1
    assert f"HDFS at {stopped.namenode_uri}/davinci is not available" in result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists()
    assert os.listdir(stopped.log_dir) == ["format.log"]  # no daemon was started on the way
