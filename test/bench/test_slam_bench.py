"""The side-by-side speed measurement of davinci.bench.slam: stolen CPU time and the best run."""

import math
import os
import sys

import pytest

from davinci.bench.slam import best_run, run_measured, speed_rows, stolen_seconds


def test_stolen_seconds_are_the_steal_column_of_the_cpu_line(tmp_path):
    stat = tmp_path / "stat"
    ticks = os.sysconf("SC_CLK_TCK")
    stat.write_text(f"cpu  100 0 50 900 3 0 1 {3 * ticks} 0 0\ncpu0 50 0 25 450 1 0 0 0 0 0\n")
    assert stolen_seconds(stat) == 3.0


def test_a_cpu_line_without_a_steal_column_is_named(tmp_path):
    stat = tmp_path / "stat"
    stat.write_text("cpu  100 0 50 900\n")
    with pytest.raises(ValueError, match="no steal column"):
        stolen_seconds(stat)


def test_no_stat_file_means_unknown_not_zero(tmp_path):
    assert math.isnan(stolen_seconds(tmp_path / "missing"))


def test_a_measured_run_records_the_time_stolen_meanwhile():
    measured = run_measured([sys.executable, "-c", "sum(range(3_000_000))"])
    assert measured["cpu"] > 0.0
    assert measured["wall"] > 0.0
    assert measured["stolen"] >= 0.0 or math.isnan(measured["stolen"])


def test_the_best_run_takes_each_time_at_its_least_and_lists_what_was_stolen():
    runs = [
        {"wall": 20.0, "cpu": 30.0, "stolen": 5.0, "ate": 0.05},
        {"wall": 18.0, "cpu": 33.0, "stolen": 0.5, "ate": 0.05},
    ]
    best = best_run(runs)
    assert (best["wall"], best["cpu"]) == (18.0, 30.0)
    assert best["stolen_runs"] == [5.0, 0.5]
    assert (best["wall_runs"], best["cpu_runs"]) == ([20.0, 18.0], [30.0, 33.0])
    assert best["ate"] == 0.05


def test_the_speed_row_shows_every_run_beside_the_best_ratios():
    accuracy = {"rss": 200.0, "total_memory": 190.0, "trans": 0.02, "rot": 0.4, "load": 1.0}
    ours = best_run(
        [
            {**accuracy, "wall": 26.3, "cpu": 45.7, "stolen": 0.0, "ate": 0.058},
            {**accuracy, "wall": 40.8, "cpu": 69.6, "stolen": 0.1, "ate": 0.058},
        ]
    )
    theirs = best_run(
        [
            {**accuracy, "wall": 143.2, "cpu": 143.1, "stolen": 0.0, "ate": 0.084},
            {**accuracy, "wall": 144.5, "cpu": 144.3, "stolen": 0.1, "ate": 0.084},
        ]
    )
    row = speed_rows(30, ours, theirs)
    cells = row.strip("|").split("|")
    assert len(cells) == 13  # the header's columns
    assert "**0.18** | **0.32**" in row  # the least of each system's runs
    assert "143.2/143.1, 144.5/144.3 / 26.3/45.7, 40.8/69.6" in row
    assert cells[-1].strip() == "met"
