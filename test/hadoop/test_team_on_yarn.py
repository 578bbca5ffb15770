"""A team build as one MapReduce job on the real cluster: one map task per robot batch, the team
reduce in the reducer, and the same map and trajectories as the local backend (issue 12, 4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from testpaths import INTEL_LOG

from davinci.backends.hadoop import HadoopBackend
from davinci.backends.local import LocalBackend
from davinci.hadoop.cluster import ClusterConfig
from davinci.io import ScanStream, open_scan_stream
from davinci.io.bag import write_bag
from davinci.maps import read_map_server
from davinci.pipeline.outputs import write_outputs
from davinci.pipeline.single import run_mapping
from davinci.pipeline.team import run_team_mapping
from davinci.slam.config import SlamConfig
from davinci.team.split import split_stream

CONFIG = SlamConfig(particles=8, resolution=0.05, seed=2)


@pytest.fixture(scope="module")
def robot_bags(tmp_path_factory: pytest.TempPathFactory) -> list[ScanStream]:
    """The first 240 Intel scans as two robots' bags on disk, read back (both backends then read
    the very same files)."""
    folder = tmp_path_factory.mktemp("team")
    streams = []
    for robot in split_stream(open_scan_stream(INTEL_LOG)[:240], 2, seed=1):
        path = folder / f"{robot.robot}.bag"
        write_bag(path, robot)
        streams.append(open_scan_stream(path))
    return streams


def test_a_team_runs_as_one_job_with_a_map_task_per_robot_and_matches_local(
    hadoop_cluster: ClusterConfig, robot_bags: list[ScanStream], tmp_path: Path
) -> None:
    backend = HadoopBackend(hadoop_cluster.state_dir)
    on_yarn = run_team_mapping(robot_bags, CONFIG, backend)
    local = run_team_mapping(robot_bags, CONFIG, LocalBackend(workers=2))
    assert list(on_yarn.trajectories) == ["robot1", "robot2"]
    for robot in on_yarn.trajectories:
        np.testing.assert_array_equal(on_yarn.trajectories[robot], local.trajectories[robot])
    np.testing.assert_array_equal(on_yarn.occupancy.data, local.occupancy.data)
    assert on_yarn.occupancy.origin == local.occupancy.origin
    assert on_yarn.report["backend"] == "hadoop"
    (result,) = backend.pass_results
    assert len(result.timings) == 2  # one map task per robot batch
    assert {timing["island"] for timing in result.timings} == {0}
    assert result.application_id.startswith("application_")

    # Refining: robot2's batch placed in robot1's map, as a YARN job too.
    single = run_mapping(robot_bags[0], CONFIG, LocalBackend())
    write_outputs(tmp_path / "base", single)
    base = read_map_server(tmp_path / "base" / "map.yaml")
    refined_yarn = run_team_mapping(robot_bags[1:], CONFIG, backend, base_map=base)
    refined_local = run_team_mapping(robot_bags[1:], CONFIG, LocalBackend(), base_map=base)
    np.testing.assert_array_equal(
        refined_yarn.trajectories["robot2"], refined_local.trajectories["robot2"]
    )
    np.testing.assert_array_equal(refined_yarn.occupancy.data, refined_local.occupancy.data)
    # Both ran the continuation on the base map, on YARN as a second job of map tasks.
    assert (
        refined_yarn.report["continuation"]["ran"] and refined_local.report["continuation"]["ran"]
    )
    assert len(backend.pass_results) == 3  # the team above, then placement and continuation
