"""The SLAM suite's harness, for real on two short cases: a simulated building and semi-real
Intel, one seed, the project and GMapping (built from ../shared in a temporary folder) side by
side. The issue's accuracy targets are the bench's business (python -m davinci.bench.suite);
here the harness's outputs must be real and sane."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from davinci.bench import gmapping
from davinci.bench.suite import (
    CASES,
    Settings,
    case_data,
    load_results,
    run_gmapping,
    run_suite,
    summary_table,
    with_exact_odometry,
)
from davinci.bench.truth_relations import ground_truth_relations
from davinci.eval import load_relations, relation_errors
from davinci.io import open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.sim import simulate

SCANS = 120
LOOSE_ATE = 0.5
"""Metres: far above what either system reaches on 120 scans, far below a broken run's error."""


@pytest.fixture(scope="session")
def suite_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("suite")
    gmapping.build(folder / "cache")
    return folder


@pytest.fixture(scope="session")
def results(suite_folder: Path) -> list:
    settings = Settings(cache=suite_folder / "cache", out=suite_folder / "out", scans=SCANS)
    return run_suite(["rooms", "intel"], [0], settings)


def test_both_systems_ran_and_were_scored(results: list, suite_folder: Path) -> None:
    assert [(r.case, r.seed, r.scans) for r in results] == [
        ("rooms", 0, SCANS),
        ("intel", 0, SCANS),
    ]
    for result in results:
        for score in (result.project, result.gmapping):
            assert math.isfinite(score.ate) and 0 < score.ate < LOOSE_ATE
            assert 0 < score.trans < LOOSE_ATE and 0 < score.rot < 10
            assert score.wall > 0 and score.cpu > 0 and score.memory > 10
            assert abs(score.scale_error) < 0.1  # the similarity fit of a sane path
            assert not score.cached
        # Both were scored on the same relations.
        assert result.project.relations == result.gmapping.relations > 5
        assert result.meets_target() in (True, False)
        image = Image.open(result.png)
        assert image.size[0] > 100 and image.mode == "RGB"
    gm_path = next((suite_folder / "cache" / "gmapping-results").rglob("*.txt"))
    assert len(read_trajectory(gm_path)) == SCANS
    table = summary_table(load_results(suite_folder / "out" / "results.json"))
    assert table.count("\n") == 3 and "| rooms | 120 | 1 |" in table
    assert table.count(" % / ") == 2  # both systems' median scale errors, per case


def test_a_rerun_reuses_the_cached_log_and_gmapping(results: list, suite_folder: Path) -> None:
    settings = Settings(cache=suite_folder / "cache", out=suite_folder / "out", scans=SCANS)
    data = case_data(CASES["rooms"], 0, settings.cache, SCANS)
    stamp = data.log.stat().st_mtime_ns
    again = case_data(CASES["rooms"], 0, settings.cache, SCANS)
    assert again == data and data.log.stat().st_mtime_ns == stamp
    cached = run_gmapping(data, 0, Settings(**{**vars(settings), "gmapping": "off"}))
    assert cached is not None and cached[0].cached
    assert cached[0].ate == results[0].gmapping.ate
    # Another seed is another log, and with GMapping off and nothing cached there is no baseline.
    other = case_data(CASES["rooms"], 1, settings.cache, SCANS)
    assert other.log != data.log
    assert run_gmapping(other, 1, Settings(**{**vars(settings), "gmapping": "off"})) is None


def test_the_written_log_holds_the_faulty_odometry_and_the_truth(suite_folder: Path) -> None:
    data = case_data(CASES["rooms"], 0, suite_folder / "cache", SCANS)
    stream = open_scan_stream(data.log)
    truth = read_trajectory(data.truth)
    assert len(stream) == len(truth) == SCANS
    np.testing.assert_allclose(stream.stamps(), truth[:, 0], atol=1e-6)
    odometry_error = np.hypot(*(stream.odom_poses()[:, :2] - truth[:, 1:3]).T)
    assert odometry_error[0] < 1e-6 and odometry_error[-1] > 0.01
    # No return is written as CARMEN's 80 m, which both readers take as no return.
    ranges = np.concatenate([scan.ranges for scan in stream])
    assert stream.max_range == 80.0 and (ranges == 80.0).any() and ranges[ranges < 80].max() < 30


@pytest.mark.parametrize("name", ["rooms", "intel"])
def test_exact_odometry_reports_the_true_poses(name: str, suite_folder: Path) -> None:
    case = with_exact_odometry(CASES[name])
    assert case.name == f"{name}-exact"
    data = case_data(case, 0, suite_folder / "cache", SCANS)
    assert data.log != case_data(CASES[name], 0, suite_folder / "cache", SCANS).log
    odometry, truth = open_scan_stream(data.log).odom_poses(), read_trajectory(data.truth)[:, 1:]
    np.testing.assert_allclose(odometry[:, :2], truth[:, :2], atol=1e-5)
    turn = np.angle(np.exp(1j * (odometry[:, 2] - truth[:, 2])))
    assert np.abs(turn).max() < 1e-5


def test_ground_truth_relations_are_exact_for_the_truth_and_see_the_loop() -> None:
    run = simulate("office", seed=3, scan_period=1.0)
    relations = ground_truth_relations(run.truth)
    exact = relation_errors(run.truth, relations)
    assert exact.trans_mean < 1e-6 and exact.rot_mean_deg < 1e-4 and exact.skipped == 0
    gaps = relations[:, 1] - relations[:, 0]
    local, loops = relations[gaps < 10], relations[gaps >= 60]
    assert len(local) >= len(run.truth) // 5 - 2 and len(loops) >= 1
    assert np.hypot(loops[:, 2], loops[:, 3]).max() <= 2.0
    # The rule is deterministic, and odometry scores worse than the truth on it.
    np.testing.assert_array_equal(ground_truth_relations(run.truth), relations)
    odometry = np.column_stack([run.truth[:, 0], run.stream.odom_poses()])
    assert relation_errors(odometry, relations).trans_mean > 10 * exact.trans_mean + 0.01


def test_intel_uses_its_own_relations(suite_folder: Path) -> None:
    data = case_data(CASES["intel"], 0, suite_folder / "cache", SCANS)
    np.testing.assert_array_equal(
        load_relations(data.relations), load_relations(CASES["intel"].relations)
    )
