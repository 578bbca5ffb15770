"""The revisit-consistency bench scores the truth and a suite run's path side by side."""

from __future__ import annotations

import shutil
from pathlib import Path

from davinci.bench.revisits import table
from davinci.bench.suite import CASES, DEFAULT_CACHE, case_data


def test_the_table_scores_the_truth_and_the_runs_path(tmp_path: Path) -> None:
    data = case_data(CASES["intel"], 0, DEFAULT_CACHE)
    run = tmp_path / "intel-s0"
    run.mkdir()
    shutil.copy(data.truth, run / "trajectory.txt")  # a run that found the truth exactly
    lines = table(tmp_path, ["intel", "office"], [0]).splitlines()
    assert len(lines) == 3  # header, rule, intel; office has no run in the folder
    cells = [cell.strip() for cell in lines[2].strip("|").split("|")]
    assert cells[:2] == ["intel", "0"]
    assert cells[2] == cells[3]  # the same path scores the same
    median = float(cells[2].split("/")[0])
    assert 5.0 < median < 15.0  # millimetres: the SICK's noise and the reference's own error
