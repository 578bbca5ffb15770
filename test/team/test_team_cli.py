"""`davinci map` with a team: one input file per robot (bags and CARMEN logs mixed), a bag holding
several robots, and --base-map to refine a map on disk (issue 12, point 1)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from davinci.io import ScanStream
from davinci.io.bag import bag_robots, write_bag, write_team_bag
from davinci.io.carmen import write_carmen
from davinci.io.trajectory import read_team_trajectory
from davinci.maps import read_map_server

SETTINGS = ["--particles", "8", "--resolution", "0.05", "--seed", "1"]


def davinci_map(*arguments: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["davinci", "map", *arguments, *SETTINGS], capture_output=True, text=True, timeout=900
    )


def test_one_input_per_robot_bags_and_logs_mixed(intel_pair: list[ScanStream], tmp_path: Path):
    bag, log = tmp_path / "scout.bag", tmp_path / "second.clf"
    write_bag(bag, intel_pair[0], robot="scout")
    write_carmen(log, intel_pair[1])
    done = davinci_map(str(bag), str(log), "-o", str(tmp_path / "team"))
    assert done.returncode == 0, done.stderr
    paths = read_team_trajectory(tmp_path / "team" / "trajectory.txt")
    # The bag names its robot; a CARMEN log names none, so it is the team's second robot.
    assert sorted(paths) == ["robot2", "scout"]
    assert len(paths["scout"]) == len(intel_pair[0]) and len(paths["robot2"]) == len(intel_pair[1])
    report = json.loads((tmp_path / "team" / "report.json").read_text())
    assert report["robots"] == ["scout", "robot2"]
    assert report["team"]["batches"][1]["placement"]["matches"]
    assert read_map_server(tmp_path / "team" / "map.yaml").width > 100

    # robot2's batch again, now refining the team's map on disk.
    done = davinci_map(
        str(log), "--base-map", str(tmp_path / "team" / "map.yaml"), "-o", str(tmp_path / "v2")
    )
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "v2" / "report.json").read_text())["refines_base_map"]


def test_a_bag_of_several_robots_is_a_team(intel_pair: list[ScanStream], tmp_path: Path):
    bag = tmp_path / "team.bag"
    write_team_bag(bag, {"alpha": intel_pair[0], "beta": intel_pair[1]})
    assert bag_robots(bag) == ["alpha", "beta"]
    done = davinci_map(str(bag), "-o", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert sorted(read_team_trajectory(tmp_path / "out" / "trajectory.txt")) == ["alpha", "beta"]
    # --robot still picks one robot of such a bag: a single-robot map.
    single = davinci_map(str(bag), "--robot", "beta", "-o", str(tmp_path / "beta"))
    assert single.returncode == 0, single.stderr
    lines = (tmp_path / "beta" / "trajectory.txt").read_text().split("\n")
    assert len(next(line for line in lines if line and line[0] != "#").split()) == 4


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["missing.bag"], "missing.bag"),
        (["--base-map", "nowhere.yaml"], "nowhere.yaml"),
    ],
)
def test_bad_team_inputs_are_named(
    intel_pair: list[ScanStream], tmp_path: Path, arguments, message
) -> None:
    bag = tmp_path / "scout.bag"
    write_bag(bag, intel_pair[0], robot="scout")
    done = davinci_map(str(bag), *arguments, "-o", str(tmp_path / "out"))
    assert done.returncode != 0
    assert message in done.stderr
    assert "Traceback" not in done.stderr
