"""The Intel map in the reference trajectory's frame and the held-out scans to localize in it.

(A module of its own beside testpaths.py, imported by the session fixture in conftest.py; the
map is the localization benchmark's, davinci.bench.localization.)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.bench.localization import held_out_reference_map
from davinci.io import Scan, ScanStream, open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap, read_map_server, write_map_server


@dataclass(frozen=True)
class ReferenceMap:
    directory: Path
    """Holds map.yaml + map.pgm."""
    map: OccupancyMap
    """As the server serves it (read back from the map_server files)."""
    stream: ScanStream
    """The whole log (raw odometry)."""
    held_out: list[tuple[Scan, np.ndarray]]
    """Scans not in the map, each with its reference pose (x, y, theta)."""


def render_intel_reference_map(directory: Path) -> ReferenceMap:
    stream = open_scan_stream(INTEL_LOG)
    reference = read_trajectory(INTEL_REFERENCE)
    assert np.array_equal(reference[:, 0], stream.stamps()), "one reference pose per scan"
    occupancy, held_out = held_out_reference_map(stream, reference[:, 1:])
    write_map_server(directory, occupancy)
    return ReferenceMap(
        directory,
        read_map_server(directory / "map.yaml"),
        stream,
        [(stream[index], reference[index, 1:]) for index in held_out],
    )
