"""More than one machine: map tasks spread over two NodeManagers, the second started without the
project's venv, run from the Python environment the job ships through the distributed cache, and
give the local backend's trajectory."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from testpaths import ROOT

from davinci.backends.hadoop import HadoopBackend
from davinci.backends.local import LocalBackend
from davinci.hadoop.cluster import ClusterConfig, free_loopback_ports
from davinci.hadoop.daemons import stop_daemon
from davinci.hadoop.lifecycle import format_cluster, start_cluster, stop_cluster
from davinci.hadoop.nodes import NODE_PORTS, NODEMANAGER, start_local_node
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.pipeline.single import run_mapping
from davinci.sim import simulate
from davinci.slam.config import SlamConfig

THREE_ISLANDS = SlamConfig(particles=6, tasks=3, passes=1, seed=7)


@pytest.fixture(scope="module")
def two_node_cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple]:
    """Two NodeManagers of 1 GiB each: an ApplicationMaster and three 512 MiB map tasks cannot
    all fit on one."""
    cluster = ClusterConfig(
        tmp_path_factory.mktemp("two-nodes"), ports=free_loopback_ports(), nm_memory_mb=1024
    )
    format_cluster(cluster)
    start_cluster(cluster)
    second_ports = free_loopback_ports()
    node = None
    try:
        node = start_local_node(cluster, "second", {p: second_ports[p] for p in NODE_PORTS})
        yield cluster, node
    finally:
        if node is not None:
            stop_daemon(node, NODEMANAGER)
        stop_cluster(cluster)


def test_map_tasks_on_two_nodes_from_the_shipped_environment_match_local(
    two_node_cluster: tuple, tmp_path: Path
) -> None:
    cluster, second = two_node_cluster
    bag = tmp_path / "office.bag"
    write_bag(bag, simulate("office", seed=2, scan_period=2.0).stream, robot="robot1")
    stream = open_scan_stream(bag)
    backend = HadoopBackend(cluster.state_dir)
    on_yarn = run_mapping(stream, THREE_ISLANDS, backend)
    local = run_mapping(stream, THREE_ISLANDS, LocalBackend(workers=1))
    np.testing.assert_array_equal(on_yarn.trajectory, local.trajectory)

    timings = backend.pass_results[0].timings
    assert sorted(t["island"] for t in timings) == [0, 1, 2]

    def port(timing: dict) -> int:  # the NodeManager that ran it: host:NM_PORT
        return int(timing["node"].rsplit(":", 1)[1])

    second_port = second.ports["NM_PORT"]
    assert {port(t) for t in timings} == {cluster.ports["NM_PORT"], second_port}, timings
    for timing in timings:
        # Every task imported davinci from the archive YARN unpacked, not from this checkout.
        assert "/pyenv/davinci/" in timing["davinci"], timing
        assert not Path(timing["davinci"]).resolve().is_relative_to(ROOT), timing
        if port(timing) == second_port:
            assert not timing["python"].startswith(sys.prefix), timing  # the system python3
