"""The Intel map in the reference trajectory's frame and the held-out scans to localize in it.

(A module of its own beside testpaths.py, imported by the session fixture in conftest.py.)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.io import Scan, ScanStream, open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap, read_map_server, write_map_server
from davinci.slam.config import SlamConfig
from davinci.slam.known_poses import map_with_known_poses

HELD_OUT_EVERY, HELD_OUT_AT = 10, 5
"""Scans with index % 10 == 5 are left out of the map and localized in it."""


@dataclass(frozen=True)
class ReferenceMap:
    directory: Path
    """Holds map.yaml + map.pgm."""
    map: OccupancyMap
    stream: ScanStream
    """The whole log (raw odometry)."""
    held_out: list[tuple[Scan, np.ndarray]]
    """Scans not in the map, each with its reference pose (x, y, theta)."""


def render_intel_reference_map(directory: Path) -> ReferenceMap:
    stream = open_scan_stream(INTEL_LOG)
    reference = read_trajectory(INTEL_REFERENCE)
    assert np.array_equal(reference[:, 0], stream.stamps()), "one reference pose per scan"
    mapped = np.arange(len(stream)) % HELD_OUT_EVERY != HELD_OUT_AT
    kept = ScanStream(
        stream.source,
        stream.max_range,
        stream.laser_offset,
        [scan for scan, keep in zip(stream, mapped, strict=True) if keep],
        stream.robot,
    )
    occupancy = map_with_known_poses(kept, reference[mapped, 1:], SlamConfig(resolution=0.05))
    write_map_server(directory, occupancy)
    held_out = [
        (scan, reference[index, 1:]) for index, scan in enumerate(stream) if not mapped[index]
    ]
    return ReferenceMap(directory, read_map_server(directory / "map.yaml"), stream, held_out)
