"""SLAM continued from a base map: a refining batch's FastSLAM run again on top of the map it
refines.

The team reduce places a refining batch in the base map and refines its path against it, but the
batch's own FastSLAM, run before anyone knew where it was, built a second, independent copy of
the area it shares with the base map. The continuation runs the batch's FastSLAM (Probabilistic
Robotics Table 13.4) again, this time with every particle's map starting as the base map (its
log-odds prior, as :func:`davinci.team.fusion.base_log_odds` gives it, shared copy-on-write by
all particles) and every particle starting at the placed start pose. Scan matching then
localizes the batch against the base map wherever it overlaps it, and the particles extend the
map, growing the grid beyond the base map's extent, where the batch sees new space.

What the continuation's best particle leaves is its path; the new map is that path rendered on
top of the base map (:func:`davinci.team.fusion.render`), so that every cell no beam of the
batch touched keeps the base map's value exactly.
"""

from __future__ import annotations

import numpy as np

from davinci.io import ScanStream
from davinci.maps import UNKNOWN, OccupancyMap
from davinci.registration import GlobalMatcher, scan_points
from davinci.slam.config import SlamConfig
from davinci.slam.grid import CHANNELS, LOG_ODDS, LOG_ODDS_SCALE, GridGeometry
from davinci.slam.island import Island
from davinci.slam.mapreduce import Progress, check_planned_stream, run_island
from davinci.slam.records import decode_record
from davinci.slam.tiles import ParticleMaps
from davinci.team.fusion import base_log_odds
from davinci.team.se2 import transform_points

CONTINUATION_STREAM = 2_000_000
"""Entropy word of a continuation island's random stream, apart from every pass's (and the
reducer's re-seeding stream)."""
OVERLAP_FRACTION = 0.5
"""A scan overlaps the base map when at least this fraction of its returns land on cells the base
map knows (free or occupied)."""


def continuation_rng(config: SlamConfig, island_index: int, batch: int) -> np.random.Generator:
    return np.random.default_rng(
        np.random.SeedSequence([config.seed, CONTINUATION_STREAM, island_index, batch])
    )


def base_geometry(base: OccupancyMap) -> GridGeometry:
    """The base map's lattice as a particle grid's geometry."""
    return GridGeometry(*base.origin[:2], base.resolution, base.width, base.height)


def seeded_island(
    base: OccupancyMap, start: np.ndarray, count: int, first_odom: np.ndarray
) -> Island:
    """``count`` particles at ``start`` (base map frame), each with the base map as its map."""
    cells = np.zeros((base.height, base.width, CHANNELS), np.int8)
    cells[..., LOG_ODDS] = np.rint(base_log_odds(base) * LOG_ODDS_SCALE)
    island = Island.starting_at(start, count)
    island.geometry = base_geometry(base)
    island.maps = ParticleMaps.from_dense(count, cells)
    # The odometry of the first scan is where the motion model starts: the first step only
    # scan-matches the first scan into the base map.
    island.last_odom = np.asarray(first_odom, dtype=np.float64)
    return island


def run_continuation_task(
    record: bytes,
    scans: ScanStream,
    base: OccupancyMap,
    progress: Progress | None = None,
    threads: int = 1,
) -> bytes:
    """Run one continuation island (a ``map_task`` record with meta ``continue_from``, the
    placed start pose) over the whole batch on top of ``base``; returns its ``island`` record."""
    meta, _ = decode_record(record, "map_task")
    check_planned_stream(meta, scans)
    config = SlamConfig.from_dict(meta["config"])
    if abs(config.resolution - base.resolution) > 1e-9:
        raise ValueError(
            f"continuation planned at {config.resolution} m cells, the base map has "
            f"{base.resolution} m"
        )
    island_index, batch = meta["island_index"], meta.get("batch", 0)
    island = seeded_island(
        base,
        np.asarray(meta["continue_from"], dtype=np.float64),
        config.island_sizes()[island_index],
        scans[0].odom_pose,
    )
    rng = continuation_rng(config, island_index, batch)
    return run_island(meta, island, scans, rng, True, progress, threads)


def base_match_scores(
    matcher: GlobalMatcher, stream: ScanStream, poses: np.ndarray
) -> dict[str, float | int | None]:
    """How well the batch's scans at ``poses`` fit the base map ``matcher`` was built on, where
    they overlap it: the placement's score (mean of the base map's likelihood field over a
    scan's returns, 1 when every return lies on a wall) averaged over the overlapping scans."""
    base = matcher.map
    known = base.data != UNKNOWN
    scores = []
    for scan, pose in zip(stream, poses, strict=True):
        returns = scan_points(scan.ranges, scan.angles, stream.max_range, stream.laser_offset)
        if len(returns) == 0:
            continue
        cells = np.floor(base.world_to_grid(transform_points(pose, returns))).astype(np.int64)
        inside = (
            (cells[:, 0] >= 0)
            & (cells[:, 0] < base.width)
            & (cells[:, 1] >= 0)
            & (cells[:, 1] < base.height)
        )
        column, row = cells[inside, 0], cells[inside, 1]
        if known[row, column].sum() < OVERLAP_FRACTION * len(returns):
            continue
        scores.append(matcher.field[row, column].sum() / len(returns))
    return {
        "overlap_scans": len(scores),
        "match_score_mean": float(np.mean(scores)) if scores else None,
        "match_score_median": float(np.median(scores)) if scores else None,
    }
