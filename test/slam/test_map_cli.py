"""`davinci map` end to end on a real CARMEN log: the files roboticists and map_server read."""

import json
import subprocess

import numpy as np
import pytest
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.carmen import write_carmen
from davinci.io.trajectory import read_trajectory
from davinci.maps import read_map_server


def test_davinci_map_writes_map_server_files_trajectory_png_and_report(tmp_path):
    log = tmp_path / "intel-head.clf"
    write_carmen(log, open_scan_stream(INTEL_LOG)[:40])
    out = tmp_path / "out"
    done = subprocess.run(
        [
            "davinci",
            "map",
            str(log),
            "-o",
            str(out),
            "--particles",
            "4",
            "--tasks",
            "2",
            "--resolution",
            "0.1",
            "--size",
            "30x25m",
            "--seed",
            "3",
            "--beam-skip",
            "1",
            "--odometry-noise",
            "0.02",
            "0.005",
            "0.005",
            "0.02",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert "FastSLAM" in done.stderr  # the tqdm bar
    # A summary a roboticist reads before the list of files.
    assert "scans: 40 in " in done.stdout and "on the local backend" in done.stdout
    assert "particles: 4 in 2 map task(s), 1 pass(es); resamplings: " in done.stdout
    assert "N_eff (selected island): last " in done.stdout
    assert "map: 300x250 cells at 0.1 m/cell (30.0 m x 25.0 m)" in done.stdout
    trajectory = read_trajectory(out / "trajectory.txt")
    assert len(trajectory) == 40
    yaml_text = (out / "map.yaml").read_text()
    for key in ("resolution", "origin", "negate", "occupied_thresh", "free_thresh"):
        assert key in yaml_text
    grid = read_map_server(out / "map.yaml")
    assert grid.resolution == 0.1 and (grid.data == 100).any() and (grid.data == 0).any()
    assert (out / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads((out / "report.json").read_text())
    assert report["scans"] == 40 and report["particles"] == 4
    assert report["config"]["alphas"] == [0.02, 0.005, 0.005, 0.02]
    # The odometry calibration learnt (on by default) is reported with its names.
    assert report["config"]["odometry_calibration"] is True
    learnt = report["odometry_calibration"]
    assert set(learnt) == {"distance_scale", "turn_scale", "heading_drift_rad_per_m"}
    assert learnt != {"distance_scale": 1.0, "turn_scale": 1.0, "heading_drift_rad_per_m": 0.0}
    assert {"mapping", "load", "write"} <= set(report["wall_seconds"])
    assert "resample_count" in report and "peak_rss_mib" in report
    # Distinct ancestors of the selected island's 2 particles a quarter, half, three quarters in.
    assert [scan for scan, _ in report["lineages"]] == [9, 19, 29]
    assert all(1 <= count <= 2 for _, count in report["lineages"])
    assert "lineages (selected island): " in done.stdout
    per_scan = report["seconds_per_scan"]
    assert min(per_scan["start"]["cpu"], per_scan["end"]["wall"]) > 0
    start_ms = f"start {1e3 * per_scan['start']['wall']:.1f} ms wall"
    assert f"per scan: {start_ms}" in done.stdout
    assert np.isfinite(trajectory[:, 1:]).all()


def test_davinci_map_without_odometry_calibration_takes_the_odometry_as_reported(tmp_path):
    log = tmp_path / "intel-head.clf"
    write_carmen(log, open_scan_stream(INTEL_LOG)[:15])
    out = tmp_path / "out"
    done = subprocess.run(
        [
            *("davinci", "map", str(log), "-o", str(out), "--particles", "2"),
            *("--resolution", "0.1", "--no-odometry-calibration"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["config"]["odometry_calibration"] is False
    assert report["odometry_calibration"] == {
        "distance_scale": 1.0,
        "turn_scale": 1.0,
        "heading_drift_rad_per_m": 0.0,
    }


def test_davinci_map_names_a_missing_input(tmp_path):
    done = subprocess.run(
        ["davinci", "map", str(tmp_path / "nope.clf"), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert done.returncode != 0
    assert "nope.clf" in done.stderr


def test_davinci_map_rejects_a_bad_size(tmp_path):
    done = subprocess.run(
        ["davinci", "map", str(INTEL_LOG), "-o", str(tmp_path), "--size", "300by300"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and "WxH" in done.stderr


def test_davinci_map_refuses_a_size_under_a_room_and_says_it_is_in_cells(tmp_path):
    # 10x10 taken for metres would silently be a 1 m map at 0.1 m/cell.
    done = subprocess.run(
        [
            *("davinci", "map", str(INTEL_LOG), "-o", str(tmp_path / "out")),
            *("--size", "10x10", "--resolution", "0.1"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert "--size 10x10 (cells) is a 1.00 m x 1.00 m map" in done.stderr
    assert "metres (WxHm, e.g. 20x20m)" in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("option", "value", "named"),
    [
        ("--beam-skip", "-1", "beam_skip"),
        ("--sparse-halvings", "6", "sparse_halvings"),
        ("--irls-halvings", "6", "irls_halvings"),
        ("--irls-iterations", "0", "irls_iterations"),
        ("--motion-prior-gain", "-1", "motion_prior_gain"),
        ("--motion-prior-gain", "nan", "motion_prior_gain"),
    ],
)
def test_davinci_map_rejects_matcher_options_out_of_range(tmp_path, option, value, named):
    done = subprocess.run(
        ["davinci", "map", str(INTEL_LOG), "-o", str(tmp_path), option, value],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and named in done.stderr


def test_davinci_map_rejects_a_negative_odometry_noise(tmp_path):
    done = subprocess.run(
        [
            "davinci",
            "map",
            str(INTEL_LOG),
            "-o",
            str(tmp_path),
            "--odometry-noise",
            "0.01",
            "-1",
            "0",
            "0",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and "alphas" in done.stderr


def test_a_single_robot_davinci_map_loads_no_team_planning_or_hadoop_code(tmp_path):
    """Start-up is part of every run's wall time: registration (scipy.ndimage), team fusion
    (GTSAM, scipy.spatial), planning and Hadoop are for other commands and team builds, the
    bag reader (rosbags' type store) for bags, the store and HDFS for the server."""
    log = tmp_path / "intel-head.clf"
    write_carmen(log, open_scan_stream(INTEL_LOG)[:10])
    unused = ["gtsam", "scipy.ndimage", "scipy.spatial", "scipy.stats", "davinci.registration"]
    unused += ["davinci.team.fusion", "davinci.planning", "davinci.hadoop", "tornado"]
    unused += ["rosbags", "davinci.io.bag", "davinci.store"]
    script = (
        "import sys; from davinci.cli import main; "
        f"code = main(['map', {str(log)!r}, '-o', {str(tmp_path / 'out')!r}, '--particles', '2']); "
        f"print(sorted(set({unused!r}) & set(sys.modules))); sys.exit(code)"
    )
    done = subprocess.run(["python", "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "out" / "map.pgm").exists()
