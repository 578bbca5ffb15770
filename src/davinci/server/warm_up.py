"""The server's compiled kernels made ready before its first request.

A kernel is compiled on its first call, or loaded from the on-disk cache. On a fresh install
the first localization compiles 20-30 s of registration kernels (2 cores, 2026), which a robot's
request would pay within its client's timeout (the gateway waits 30 s for a ROS service); under
load the HTTP localize test timed out on it. So the server localizes a scan and plans a path
once at start, on a made-up room, while its services already answer: a request that comes
during the warm-up waits only for the compilation still running (the JIT compiles under one
lock), and every later one finds the kernels ready. The same calls, with the same argument
types, as the services make: any kernel a request runs is one the warm-up ran
(test/server/test_warm_up.py). ``make test`` runs it once per change of the sources
(``python -m davinci.server.warm_up``), so that no test's server compiles them.
"""

from __future__ import annotations

import math
import time

import numpy as np

from davinci.maps import OccupancyMap
from davinci.planning import inflate, make_plan
from davinci.registration import SCAN_TUNING, GlobalMatcher, Match, scan_points
from davinci.sim.floor_map import floor_map
from davinci.sim.raycast import cast_rays
from davinci.sim.world import box

ROOM_WALLS = np.array([*box(0.0, 0.0, 8.0, 5.0), *box(5.5, 3.2, 6.5, 4.0), (2.0, 5.0, 2.0, 3.5)])
"""An 8 m x 5 m room with a cabinet and a short wall: no two places in it look alike."""
SCANNED_FROM = np.array([2.6, 1.8, 0.4])
"""Where the room's one scan is taken (x, y m, heading rad)."""
BEAM_ANGLES = np.radians(np.arange(-135.0, 135.25, 0.5))
MAX_RANGE = 30.0


def room_map() -> OccupancyMap:
    """The room at 0.05 m and a metre round it: walls occupied, the rest free."""
    return floor_map(ROOM_WALLS, (-1.0, -1.0), (140, 200), 0.05, seen=MAX_RANGE)


def room_scan() -> np.ndarray:
    """The points (N, 2), in the laser's frame, of a perfect scan from SCANNED_FROM."""
    ranges = cast_rays(SCANNED_FROM[None], BEAM_ANGLES, ROOM_WALLS, MAX_RANGE)[0]
    return scan_points(np.where(np.isinf(ranges), MAX_RANGE, ranges), BEAM_ANGLES, MAX_RANGE)


def warm_up() -> float:
    """Localize the room's scan over the whole room (a search near a hint runs the same
    kernels) and plan a path across it, as the services do; returns the seconds it took.
    ValueError if the scan is not found where it was taken: the kernels then ran, but not all
    the way a request's do."""
    began = time.perf_counter()
    occupancy, points = room_map(), room_scan()
    found = GlobalMatcher(occupancy, **SCAN_TUNING).locate(points)
    if not (
        isinstance(found, Match)
        and math.hypot(*(found.pose[:2] - SCANNED_FROM[:2])) < 0.1
        and abs(found.pose[2] - SCANNED_FROM[2]) < 0.05
    ):
        raise ValueError(f"the warm-up room's scan was not found where it was taken: {found}")
    make_plan(inflate(occupancy, 0.2), (1.0, 1.0), (7.0, 2.0))
    return time.perf_counter() - began


if __name__ == "__main__":  # make test: the kernels compiled before any test's server needs them
    print(f"localization and planning kernels ready in {warm_up():.1f} s")
