"""Which scan streams a map can be built from: the rules shared by uploads and map jobs.

Uploads are refused, and jobs fail, with the same message naming the first scan that breaks a rule:
odometry must be finite and move at most ``max_jump_m`` from one scan to the next (a robot
cannot teleport; a 10 km jump would make a map of gigabytes), and at least
:data:`MIN_USABLE_SCANS` scans must each hold :data:`MIN_RETURNS` finite returns within range.
"""

from __future__ import annotations

import numpy as np

from davinci.io.errors import DataError
from davinci.io.stream import ScanStream

MIN_USABLE_SCANS = 2
"""A map needs motion between scans: one scan has none to correct."""
MIN_RETURNS = 3
"""Beams with a finite return within range that make a scan worth matching."""


def usable_returns(ranges: np.ndarray, max_range: float) -> int:
    """Beams of a scan that hit something: finite, positive and short of ``max_range``."""
    with np.errstate(invalid="ignore"):
        return int(np.count_nonzero(np.isfinite(ranges) & (ranges > 0) & (ranges < max_range)))


def check_usable(stream: ScanStream, max_jump_m: float) -> None:
    """DataError (naming the scan and the rule) unless a map can be built from ``stream``."""
    if not (np.isfinite(stream.max_range) and stream.max_range > 0):
        raise DataError(stream.source, f"the laser's maximum range is {stream.max_range}")
    poses = stream.odom_poses()
    stamps = stream.stamps()
    bad = ~(np.isfinite(poses).all(axis=1) & np.isfinite(stamps))
    if bad.any():
        first = int(np.argmax(bad))
        raise DataError(
            stream.source, f"odometry or stamp of scan {first} is NaN or infinite: {poses[first]}"
        )
    if len(poses) > 1:
        steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        worst = int(np.argmax(steps))
        if steps[worst] > max_jump_m:
            raise DataError(
                stream.source,
                f"odometry jumps {steps[worst]:.3g} m between scans {worst} and {worst + 1}, "
                f"over the limit of {max_jump_m:g} m per scan (max_odometry_jump_m)",
            )
    usable = sum(usable_returns(scan.ranges, stream.max_range) >= MIN_RETURNS for scan in stream)
    if usable < MIN_USABLE_SCANS:
        raise DataError(
            stream.source,
            f"no usable scans: {usable} of {len(stream)} scan(s) have {MIN_RETURNS} or more "
            f"returns within {stream.max_range:g} m, and a map needs {MIN_USABLE_SCANS}",
        )
