"""SLAM continued from the base map (issue 12, point 2): a refining batch's FastSLAM runs again
with every particle's map seeded from the base map, from the placed start pose."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import QUICK_CONFIG

from davinci.backends import TeamJob, get_backend
from davinci.io import ScanStream
from davinci.maps import UNKNOWN, OccupancyMap
from davinci.pipeline.outputs import occupancy_map
from davinci.pipeline.single import run_mapping
from davinci.pipeline.team import TeamResult, run_team_mapping, scans_to_filter
from davinci.slam.grid import LOG_ODDS, LOG_ODDS_SCALE, TILE
from davinci.slam.records import decode_record
from davinci.team.config import TeamConfig
from davinci.team.continuation import seeded_island
from davinci.team.fusion import base_log_odds
from davinci.team.mapreduce import decode_team_reduction, plan_continuation_tasks
from davinci.team.se2 import compose


@pytest.fixture(scope="module")
def base(intel_pair: list[ScanStream]) -> OccupancyMap:
    """Robot1's map of the first 120 Intel scans, as a served version holds it."""
    return occupancy_map(run_mapping(intel_pair[0], QUICK_CONFIG, get_backend("local")))


@pytest.fixture(scope="module")
def refined(intel_pair: list[ScanStream], base: OccupancyMap) -> TeamResult:
    """Robot2's 120 scans (its own odometry frame, start unknown) refining robot1's map."""
    done = []
    result = run_team_mapping(
        intel_pair[1:], QUICK_CONFIG, get_backend("local"), base_map=base, progress=done.append
    )
    assert sum(done) == scans_to_filter(intel_pair[1:], QUICK_CONFIG, True)
    return result


def test_every_particle_starts_with_the_base_map_in_one_shared_copy(base: OccupancyMap) -> None:
    island = seeded_island(base, np.array([1.0, 2.0, 0.3]), 12, np.zeros(3))
    expected = np.rint(base_log_odds(base) * LOG_ODDS_SCALE)
    for particle in (0, 11):
        assert np.array_equal(island.maps.dense(particle, island.geometry)[..., LOG_ODDS], expected)
    assert island.geometry.shape == base.data.shape
    assert island.geometry.origin_x == base.origin[0]
    # One copy of the base map's known tiles for all twelve particles, the unknown tile besides.
    known = (base.data != UNKNOWN).copy()
    rows, columns = -(-base.height // TILE), -(-base.width // TILE)
    padded = np.zeros((rows * TILE, columns * TILE), bool)
    padded[: base.height, : base.width] = known
    known_tiles = padded.reshape(rows, TILE, columns, TILE).any(axis=(1, 3)).sum()
    assert island.maps.tiles_in_use == known_tiles + 1
    assert np.allclose(island.poses, [1.0, 2.0, 0.3])


def test_the_continuation_runs_and_its_path_fits_the_base_map(refined: TeamResult) -> None:
    continuation = refined.report["continuation"]
    assert continuation["ran"] and continuation["map_tasks"] == QUICK_CONFIG.island_count
    (entry,) = continuation["batches"]
    print(f"continuation: {entry}")
    # Robot2 starts in robot1's corridor: most of its scans overlap the base map, and there
    # they lie on its walls.
    assert entry["overlap_scans"] >= 0.5 * entry["scans"]
    assert entry["match_score_mean"] >= 0.8
    # It refines the placed path, it does not throw it away.
    assert entry["shift_from_placed_m"]["mean"] < 0.15
    assert refined.trajectories["robot2"].shape == (entry["scans"], 4)


def test_scan_matching_against_the_base_map_pulls_a_wrong_start_back(
    intel_pair: list[ScanStream], base: OccupancyMap, refined: TeamResult
) -> None:
    """Started 0.12 m and 2 degrees off where the batch is, the continuation's particles
    localize in the base map and find the batch's path again."""
    stream = intel_pair[1]
    path = refined.trajectories["robot2"][:, 1:]
    wrong = compose(path[0], np.array([0.08, -0.09, np.radians(2.0)]))
    tasks = plan_continuation_tasks(QUICK_CONFIG, [stream], [wrong], base)
    assert decode_record(tasks[0], "map_task")[0]["continue_from"] == wrong.tolist()
    job = TeamJob(tasks, [stream], TeamConfig(), base)
    meta, (poses,), _ = decode_team_reduction(get_backend("local").run_team(job))
    assert meta["report"]["batches"][0]["match_score_mean"] >= 0.8
    error = np.hypot(*(poses[10:, :2] - path[10:, :2]).T)
    assert error.mean() < 0.05, error.mean()


def test_the_continuation_needs_the_base_map(intel_pair: list[ScanStream], base) -> None:
    tasks = plan_continuation_tasks(QUICK_CONFIG, intel_pair[1:], [np.zeros(3)], base)
    with pytest.raises(ValueError, match="base map it continues from"):
        get_backend("local", workers=1).run_team(TeamJob(tasks, intel_pair[1:], TeamConfig()))
