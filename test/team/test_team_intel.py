"""The team map on real data: the Intel log as three robots with unrelated odometry frames, and as
two batches where the second refines the map of the first (issue 12, point 5)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import TEAM_CONFIG
from testpaths import INTEL_RELATIONS

from davinci.backends import get_backend
from davinci.eval import load_relations, relation_errors
from davinci.eval.poses import DEFAULT_STAMP_TOLERANCE, match_stamps
from davinci.io import ScanStream
from davinci.io.trajectory import read_team_trajectory, read_trajectory
from davinci.maps import read_map_server
from davinci.pipeline.outputs import occupancy_map, write_outputs, write_team_outputs
from davinci.pipeline.single import run_mapping
from davinci.pipeline.team import TeamResult, run_team_mapping
from davinci.slam.grid import GridGeometry
from davinci.slam.known_poses import map_with_known_poses
from davinci.team.split import split_stream

TRANSLATION_TARGET, ROTATION_TARGET = 0.035, 0.6
"""The single-robot Intel targets (m, deg), which the fused team must meet too."""


def _merged(trajectories: dict[str, np.ndarray]) -> np.ndarray:
    poses = np.concatenate(list(trajectories.values()))
    return poses[np.argsort(poses[:, 0], kind="stable")]


def _cross_robot_relations(trajectories: dict[str, np.ndarray]) -> np.ndarray:
    """The Intel relations whose two ends were seen by different robots."""
    relations = load_relations(INTEL_RELATIONS)
    stamps = np.concatenate([t[:, 0] for t in trajectories.values()])
    owner = np.concatenate([np.full(len(t), n) for n, t in enumerate(trajectories.values())])
    ends = [match_stamps(relations[:, k], stamps, DEFAULT_STAMP_TOLERANCE) for k in (0, 1)]
    both = (ends[0] >= 0) & (ends[1] >= 0)
    crossing = both & (owner[ends[0]] != owner[ends[1]])
    return relations[crossing]


def test_three_robots_make_one_map_as_good_as_one_robot(intel_trio_map: TeamResult) -> None:
    assert list(intel_trio_map.trajectories) == ["robot1", "robot2", "robot3"]
    score = relation_errors(_merged(intel_trio_map.trajectories), load_relations(INTEL_RELATIONS))
    print(
        f"3-robot Intel: {score.trans_mean:.4f} m, {score.rot_mean_deg:.3f} deg "
        f"over {score.count} relations"
    )
    assert score.count == 92
    assert score.trans_mean <= TRANSLATION_TARGET
    assert score.rot_mean_deg <= ROTATION_TARGET
    # The relations between two robots' scans measure the alignment itself.
    crossing = _cross_robot_relations(intel_trio_map.trajectories)
    cross = relation_errors(_merged(intel_trio_map.trajectories), crossing)
    print(
        f"  of them across robots: {cross.count}, {cross.trans_mean:.4f} m, "
        f"{cross.rot_mean_deg:.3f} deg"
    )
    # Measured 0.034 m / 0.64 deg (20 relations): the alignment is the weakest link, within a
    # fifth of the single-robot target in rotation (docs/collective.md).
    assert cross.count >= 5
    assert (
        cross.trans_mean <= 1.5 * TRANSLATION_TARGET and cross.rot_mean_deg <= 1.2 * ROTATION_TARGET
    )
    batches = intel_trio_map.report["team"]["batches"]
    assert batches[0]["placement"].startswith("anchor")
    for batch in batches[1:]:
        placement = batch["placement"]
        assert len(placement["matches"]) >= 2
        assert all(match["score"] >= 0.55 for match in placement["matches"])
        assert batch["constraints"] > 0


def test_the_team_files(intel_trio_map: TeamResult, tmp_path) -> None:
    paths = write_team_outputs(tmp_path, intel_trio_map)
    lines = [
        line.split() for line in paths["trajectory"].read_text().splitlines() if line[0] != "#"
    ]
    assert len(lines) == sum(len(t) for t in intel_trio_map.trajectories.values())
    assert {line[4] for line in lines} == {"robot1", "robot2", "robot3"}
    stamps = [float(line[0]) for line in lines]
    assert stamps == sorted(stamps)
    per_robot = read_team_trajectory(paths["trajectory"])
    for robot, poses in intel_trio_map.trajectories.items():
        assert np.allclose(per_robot[robot], poses, atol=1e-6)
    assert read_trajectory(paths["trajectory"]).shape == (len(lines), 4)
    grid = read_map_server(paths["yaml"])
    assert (grid.data == 100).sum() > 5000  # walls
    assert paths["png"].stat().st_size > 10_000


@pytest.fixture(scope="module")
def two_batches(intel_stream: ScanStream, tmp_path_factory):
    """First half -> version 1 (one robot), second half refines it (unknown start)."""
    first, second = split_stream(intel_stream, 2, seed=3)
    backend = get_backend("local")
    single = run_mapping(first, TEAM_CONFIG, backend)
    directory = tmp_path_factory.mktemp("version1")
    write_outputs(directory, single)
    base = read_map_server(directory / "map.yaml")
    refined = run_team_mapping([second], TEAM_CONFIG, backend, base_map=base)
    return single, second, base, refined


def test_a_second_batch_refines_the_first_as_accurately(two_batches) -> None:
    single, _, _, refined = two_batches
    trajectory = np.concatenate([single.trajectory, refined.trajectories["robot2"]])
    score = relation_errors(trajectory, load_relations(INTEL_RELATIONS))
    print(f"two batches: {score.trans_mean:.4f} m, {score.rot_mean_deg:.3f} deg")
    assert score.count == 92
    assert score.trans_mean <= TRANSLATION_TARGET
    assert score.rot_mean_deg <= ROTATION_TARGET
    placement = refined.report["team"]["batches"][0]["placement"]
    assert len(placement["matches"]) >= 2 and refined.report["refines_base_map"]
    # SLAM continued from the base map: where the second half revisits the first half's area,
    # its path lies on the base map's walls.
    (continued,) = refined.report["continuation"]["batches"]
    print(f"continuation: {continued}")
    assert refined.report["continuation"]["ran"]
    assert continued["overlap_scans"] >= 0.3 * continued["scans"]
    assert continued["match_score_mean"] >= 0.8


def test_cells_the_second_batch_never_saw_are_unchanged(two_batches) -> None:
    _, second, base, refined = two_batches
    new = refined.occupancy
    assert new.resolution == base.resolution
    column = round((base.origin[0] - new.origin[0]) / new.resolution)
    row = round((base.origin[1] - new.origin[1]) / new.resolution)
    assert column >= 0 and row >= 0
    old_area = new.data[row : row + base.height, column : column + base.width]
    # Which cells the batch's beams touched, worked out on their own on the same lattice.
    lattice = GridGeometry(*base.origin[:2], base.resolution, base.width, base.height)
    touched, geometry = map_with_known_poses(
        [(second, refined.trajectories["robot2"][:, 1:])], TEAM_CONFIG, lattice
    )
    c, r = lattice.offset_in(geometry)
    seen = touched[r : r + base.height, c : c + base.width] != 0
    assert 0.05 < seen.mean() < 0.95
    assert np.array_equal(old_area[~seen], base.data[~seen])
    # And the batch added what it saw: the refined map knows more than the base.
    assert (new.data != -1).sum() > (base.data != -1).sum()
    assert occupancy_map(two_batches[0]).width == base.width
