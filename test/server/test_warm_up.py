"""The server's warm-up runs every compiled kernel a localization or a plan on a real map runs."""

from __future__ import annotations

import numpy as np
from numba.core.registry import CPUDispatcher

from davinci.planning import inflate, make_plan, search, smoothing
from davinci.registration import SCAN_TUNING, GlobalMatcher, Match, correlative, scan_points
from davinci.server.warm_up import room_map, warm_up


def compiled_signatures() -> dict[str, int]:
    """How many argument types each kernel of registration and planning is compiled for."""
    return {
        f"{module.__name__}.{name}": len(kernel.signatures)
        for module in (correlative, search, smoothing)
        for name, kernel in vars(module).items()
        if isinstance(kernel, CPUDispatcher)
    }


def test_the_warm_up_finds_its_scan_and_leaves_nothing_for_a_request_to_compile(
    intel_reference_map,
):
    room = room_map()
    assert room.data[40, 40] == 0 and room.data[20, 60] == 100  # floor 1 m in, the wall
    assert warm_up() > 0.0  # raises unless the scan is found where it was taken
    warmed = compiled_signatures()
    assert sum(warmed.values()) > 0, warmed  # (kernels called only from kernels count none)
    # A request's calls on the real Intel map: the scan of a held-out pose, found over the whole
    # map and near a hint, and a plan between two places the robot stood.
    (scan, truth), (_, goal) = intel_reference_map.held_out[20], intel_reference_map.held_out[40]
    stream = intel_reference_map.stream
    points = scan_points(scan.ranges, scan.angles, stream.max_range, stream.laser_offset)
    matcher = GlobalMatcher(intel_reference_map.map, **SCAN_TUNING)
    assert isinstance(matcher.locate(points), Match)
    assert isinstance(matcher.locate(points, (truth + np.array([0.2, 0.0, 0.0]), 0.5, 0.2)), Match)
    costmap = inflate(intel_reference_map.map, 0.2)
    assert make_plan(costmap, tuple(truth[:2]), tuple(goal[:2])).length > 1.0
    assert compiled_signatures() == warmed
