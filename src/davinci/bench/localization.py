"""Global localization on the Intel map: latency and success over scans along the reference path.

The map is rendered at 0.05 m from the raw scans at intel-reference.txt's poses, leaving out
every tenth scan (index 5 mod 10): those 91 scans, spread over the whole log, are localized with
no hint. A scan counts as found within 0.10 m / 2 deg of its reference pose (issue 12: at least
95 %, the rest refused rather than wrong; median latency at most 0.2 s with 180 beams). Latency
is wall time and this thread's CPU time per query: the machine is shared, and CPU time is what a
quiet machine's wall time would be. Scans of Freiburg 079 (another building) must be refused.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

from davinci.io import ScanStream, open_scan_stream
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap
from davinci.registration import SCAN_TUNING, GlobalMatcher, scan_points
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE
from davinci.slam.known_poses import map_with_known_poses

DATASETS = Path(__file__).resolve().parents[4] / "shared" / "datasets"
INTEL_LOG = DATASETS / "intel" / "intel-raw.clf"
INTEL_REFERENCE = DATASETS / "intel" / "intel-reference.txt"
FR079_LOG = DATASETS / "fr079" / "freiburg-079-corrected.log.gz"
HELD_OUT_EVERY, HELD_OUT_AT = 10, 5
TOLERANCE_M, TOLERANCE_RAD = 0.10, math.radians(2.0)
FOREIGN_SCANS = 12


def held_out_reference_map(
    stream: ScanStream, reference: np.ndarray, resolution: float = 0.05
) -> tuple[OccupancyMap, np.ndarray]:
    """(the map of every scan but the held-out ones at its reference pose (N, 3), the held-out
    scans' indices)."""
    held_out = np.arange(len(stream)) % HELD_OUT_EVERY == HELD_OUT_AT
    kept = ScanStream(
        stream.source,
        stream.max_range,
        stream.laser_offset,
        [scan for scan, out in zip(stream, held_out, strict=True) if not out],
        stream.robot,
    )
    log_odds, geometry = map_with_known_poses(
        [(kept, reference[~held_out])], SlamConfig(resolution=resolution)
    )
    occupancy = OccupancyMap.from_log_odds(
        log_odds / LOG_ODDS_SCALE, resolution, (geometry.origin_x, geometry.origin_y, 0.0)
    )
    return occupancy, np.flatnonzero(held_out)


def _timed(matcher: GlobalMatcher, points: np.ndarray, hint=None):
    wall, cpu = time.perf_counter(), time.thread_time()
    match = matcher.match(points, hint)
    return match, time.perf_counter() - wall, time.thread_time() - cpu


def _percentiles(values: list[float]) -> str:
    p50, p90, p99 = np.percentile(values, [50, 90, 99])
    return f"{p50:.3f} / {p90:.3f} / {p99:.3f} / {max(values):.3f}"


def run() -> str:
    stream = open_scan_stream(INTEL_LOG)
    reference = read_trajectory(INTEL_REFERENCE)[:, 1:]
    occupancy, queries = held_out_reference_map(stream, reference)
    began = time.perf_counter()
    matcher = GlobalMatcher(occupancy, **SCAN_TUNING)
    build_s = time.perf_counter() - began

    def points_of(scan, source=stream):
        return scan_points(scan.ranges, scan.angles, source.max_range, source.laser_offset)

    matcher.match(points_of(stream[queries[0]]))  # compiles the kernels (cached afterwards)
    load_before = os.getloadavg()[0]
    walls, cpus, hinted, found, refused, wrong = [], [], [], 0, 0, []
    for index in queries:
        points, truth = points_of(stream[index]), reference[index]
        match, wall, cpu = _timed(matcher, points)
        walls.append(wall)
        cpus.append(cpu)
        if match is None:
            refused += 1
        else:
            distance = math.hypot(*(match.pose[:2] - truth[:2]))
            turn = abs((match.pose[2] - truth[2] + math.pi) % (2 * math.pi) - math.pi)
            if distance <= TOLERANCE_M and turn <= TOLERANCE_RAD:
                found += 1
            else:
                wrong.append((int(index), distance, math.degrees(turn), match.score))
        hint = (truth + np.array([0.2, -0.2, 0.1]), 0.5, 0.3)
        hinted.append(_timed(matcher, points, hint)[1])
    load_after = os.getloadavg()[0]
    freiburg = open_scan_stream(FR079_LOG)
    step = len(freiburg) // FOREIGN_SCANS
    foreign = [_timed(matcher, points_of(scan, freiburg)) for scan in freiburg[::step]]
    foreign_refused = sum(match is None for match, _, _ in foreign)
    total = len(queries)
    wrong_text = (
        "; ".join(f"scan {i}: {d:.3f} m, {t:.1f} deg, score {s:.2f}" for i, d, t, s in wrong)
        or "none"
    )
    return "\n".join(
        [
            "## Localization (global scan-to-map matching)",
            "",
            f"Intel map at 0.05 m ({occupancy.width} x {occupancy.height} cells) rendered at the "
            f"reference poses without the {total} held-out scans (index 5 mod 10, 180 beams), "
            "each then localized with no hint (whole map, all headings). Matcher built in "
            f"{build_s:.2f} s. Load average {load_before:.1f} -> {load_after:.1f} on "
            f"{os.cpu_count()} cores (shared): CPU time is the quiet-machine figure.",
            "",
            "| | median / p90 / p99 / max, s |",
            "|---|---|",
            f"| no hint, wall time | {_percentiles(walls)} |",
            f"| no hint, CPU time | {_percentiles(cpus)} |",
            f"| hint 0.5 m / 0.3 rad, wall time | {_percentiles(hinted)} |",
            f"| Freiburg 079 scans, wall time | {_percentiles([w for _, w, _ in foreign])} |",
            "",
            f"Found within {TOLERANCE_M} m / 2 deg: {found} of {total} "
            f"({100 * found / total:.1f} %); refused (None): {refused}; elsewhere: {len(wrong)} "
            f"({wrong_text}). Freiburg 079 scans refused: {foreign_refused} of {len(foreign)}.",
        ]
    )
