"""`davinci eval` run as users run it: the installed launcher in a subprocess."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from testpaths import INTEL_LOG, INTEL_REFERENCE, INTEL_RELATIONS, ROOT

DAVINCI = ROOT / ".venv" / "bin" / "davinci"


def davinci_eval(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(DAVINCI), "eval", *map(str, args)], capture_output=True, text=True, timeout=300
    )


def test_reference_table_shows_the_published_figures() -> None:
    result = davinci_eval(
        INTEL_REFERENCE, "--relations", INTEL_RELATIONS, "--reference", INTEL_REFERENCE
    )
    assert result.returncode == 0, result.stderr
    assert "92 scored, 2892 skipped" in result.stdout
    assert "translational error  0.036 +- 0.027 m" in result.stdout
    assert "rotational error     0.51 +- 0.79 deg" in result.stdout
    assert "RMSE                 0.000 m" in result.stdout


def test_json_for_the_raw_odometry_of_a_log() -> None:
    result = davinci_eval(
        INTEL_LOG, "--relations", INTEL_RELATIONS, "--reference", INTEL_REFERENCE, "--json"
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["poses"] == 910
    assert report["relations"]["count"] == 92
    assert round(report["relations"]["trans_mean"], 1) == 3.4
    assert report["ate"]["count"] == 910
    assert report["ate"]["rmse"] > 1.0
    assert set(report["ate"]["alignment"]) == {"x", "y", "theta"}


def test_help_says_how_unmatched_relations_count() -> None:
    result = subprocess.run([str(DAVINCI), "eval", "--help"], capture_output=True, text=True)
    assert result.returncode == 0
    assert "skipped" in result.stdout and "never scored" in result.stdout


def test_malformed_trajectory_names_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("1.0 2.0 3.0 4.0\n2.0 2.0 x 4.0\n")
    result = davinci_eval(bad, "--relations", INTEL_RELATIONS)
    assert result.returncode == 2
    assert f"{bad}:2" in result.stderr


def test_missing_relations_file_is_named(tmp_path: Path) -> None:
    result = davinci_eval(INTEL_REFERENCE, "--relations", tmp_path / "none.relations")
    assert result.returncode == 2
    assert "none.relations: cannot read file" in result.stderr


def test_trajectory_of_another_log_is_a_clear_error(tmp_path: Path) -> None:
    other = tmp_path / "other.txt"
    other.write_text("1.0 0 0 0\n2.0 1 0 0\n")
    result = davinci_eval(other, "--relations", INTEL_RELATIONS, "--reference", INTEL_REFERENCE)
    assert result.returncode == 2
    assert "none of the 2984 relations" in result.stderr


def test_nothing_to_score_against_is_a_usage_error() -> None:
    result = davinci_eval(INTEL_REFERENCE)
    assert result.returncode == 2
    assert "give --relations, --reference, --scans or several" in result.stderr


def test_scans_score_a_path_against_its_own_scans_without_ground_truth() -> None:
    result = davinci_eval(INTEL_REFERENCE, "--scans", INTEL_LOG)
    assert result.returncode == 0, result.stderr
    assert "revisits    " in result.stdout
    assert "median distance      10.4 mm" in result.stdout  # GMapping's path for this log
    odometry = json.loads(davinci_eval(INTEL_LOG, "--scans", INTEL_LOG, "--json").stdout)
    assert odometry["revisits"]["median"] > 0.05  # raw odometry: tens of metres of drift


def test_scans_of_a_missing_log_are_named(tmp_path: Path) -> None:
    result = davinci_eval(INTEL_REFERENCE, "--scans", tmp_path / "none.clf")
    assert result.returncode != 0
    assert "none.clf" in result.stderr
