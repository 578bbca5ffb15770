"""The scan-stream rules shared by uploads and map jobs, on real bags written and read back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.io.errors import DataError
from davinci.io.stream import ScanStream
from davinci.io.validity import check_usable


@pytest.fixture(scope="module")
def intel() -> ScanStream:
    return open_scan_stream(INTEL_LOG)[:30]


def round_trip(stream: ScanStream, path: Path) -> ScanStream:
    write_bag(path, stream, robot="robot1")
    return open_scan_stream(path, robot="robot1")


def with_scans(stream: ScanStream, scans: list) -> ScanStream:
    return ScanStream(stream.source, stream.max_range, stream.laser_offset, scans, stream.robot)


def test_a_real_log_passes(intel, tmp_path):
    check_usable(round_trip(intel, tmp_path / "ok.bag"), max_jump_m=5.0)


def test_nan_odometry_is_named_with_its_scan(intel, tmp_path):
    scans = list(intel.scans)
    scans[7] = scans[7]._replace(odom_pose=np.array([np.nan, 0.0, 0.0]))
    stream = round_trip(with_scans(intel, scans), tmp_path / "nan.bag")
    with pytest.raises(DataError, match="scan 7 is NaN or infinite"):
        check_usable(stream, max_jump_m=5.0)


def test_an_odometry_jump_beyond_the_limit_names_the_limit(intel, tmp_path):
    scans = [
        scan._replace(odom_pose=scan.odom_pose + np.array([10_000.0 * (k >= 12), 0.0, 0.0]))
        for k, scan in enumerate(intel.scans)
    ]
    stream = round_trip(with_scans(intel, scans), tmp_path / "jump.bag")
    with pytest.raises(DataError, match=r"jumps 1e\+04 m between scans 11 and 12.*5 m per scan"):
        check_usable(stream, max_jump_m=5.0)
    check_usable(stream, max_jump_m=20_000.0)  # the rule is the limit, not the number 5


def test_one_scan_and_all_nan_ranges_are_no_usable_scans(intel, tmp_path):
    single = round_trip(intel[:1], tmp_path / "one.bag")
    with pytest.raises(DataError, match="no usable scans: 1 of 1"):
        check_usable(single, max_jump_m=5.0)
    blind = [scan._replace(ranges=np.full_like(scan.ranges, np.nan)) for scan in intel.scans]
    stream = round_trip(with_scans(intel, blind), tmp_path / "blind.bag")
    with pytest.raises(DataError, match="no usable scans: 0 of 30"):
        check_usable(stream, max_jump_m=5.0)
