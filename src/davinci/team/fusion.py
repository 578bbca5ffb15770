"""The team reduce: place every batch in one map, refine all poses together, render the map.

1. Placement. The first batch's frame is the map's (or, refining, the base map's frame, with no
   batch fixed). Every other batch is placed by global submap registration against the map of the
   batches placed so far (:func:`davinci.team.alignment.place_batch`); a batch that overlaps none
   of them yet is tried again once others are in. A batch that cannot be placed ends the reduce
   with an error naming it.
2. Constraints. Each batch's submaps are matched near their placed poses against the map of all
   the other batches (and the base map): cross-robot constraints.
3. Joint refinement: one pose graph over all the batches' poses (:mod:`davinci.team.posegraph`).
4. The map from the optimised poses (mapping with known poses, Table 9.1). Refining a base map,
   its log-odds are the prior and every cell no new beam touched keeps its old value exactly.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from davinci.io import ScanStream
from davinci.maps import OccupancyMap
from davinci.registration import GlobalMatcher
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS_SCALE, GridGeometry
from davinci.slam.known_poses import map_with_known_poses
from davinci.team.alignment import cross_constraints, place_batch
from davinci.team.config import TeamConfig
from davinci.team.posegraph import optimise_poses
from davinci.team.se2 import compose, path_change
from davinci.team.submaps import submap_at, submap_centres

BASE_CONFIDENCE = 0.95
"""Occupancy probability that a base map's occupied cell stands for (its free cells 1 - this): a
refining batch that sees a moved door changes the map after a few dozen beams, not never."""


class TeamError(ValueError):
    """The batches cannot be put into one map; the message names the batch and why."""


@dataclass(frozen=True)
class Batch:
    """One robot batch as its FastSLAM map task left it."""

    name: str
    """Robot name, for messages and reports."""
    stream: ScanStream
    path: np.ndarray
    """(N, 3) the selected particle's path, in the batch's own odometry frame."""


@dataclass
class TeamMap:
    poses: list[np.ndarray]
    """(N_b, 3) each batch's poses in the map frame, optimised."""
    occupancy: OccupancyMap
    report: dict[str, Any]


def base_log_odds(base: OccupancyMap) -> np.ndarray:
    """(H, W) log-odds prior from a served map's cells (unknown: 0)."""
    probability = np.clip(base.probabilities(), 1 - BASE_CONFIDENCE, BASE_CONFIDENCE)
    return np.nan_to_num(np.log(probability / (1 - probability)), nan=0.0)


def render(
    batches: Sequence[Batch],
    poses: Sequence[np.ndarray],
    slam_config: SlamConfig,
    base: OccupancyMap | None = None,
) -> OccupancyMap:
    """The map of ``batches`` at ``poses`` (on top of ``base``, whose untouched cells it keeps)."""
    if not batches:
        if base is None:
            raise ValueError("nothing to render: no batches and no base map")
        return base
    lattice = None
    if base is not None:
        lattice = GridGeometry(*base.origin[:2], base.resolution, base.width, base.height)
        slam_config = slam_config.with_changes(resolution=base.resolution, size=None)
    fixed, geometry = map_with_known_poses(
        [(batch.stream, pose) for batch, pose in zip(batches, poses, strict=True)],
        slam_config,
        lattice,
    )
    fresh = fixed.astype(np.float64) / LOG_ODDS_SCALE
    origin = (geometry.origin_x, geometry.origin_y, 0.0)
    if base is None:
        return OccupancyMap.from_log_odds(fresh, geometry.resolution, origin)
    column, row = lattice.offset_in(geometry)
    inside = np.s_[row : row + base.height, column : column + base.width]
    prior = np.zeros_like(fresh)
    prior[inside] = base_log_odds(base)
    merged = OccupancyMap.from_log_odds(prior + fresh, geometry.resolution, origin)
    untouched = fixed[inside] == 0
    merged.data[inside][untouched] = base.data[untouched]
    return merged


def _placement_error(batch: Batch, best_score: float, config: TeamConfig, against: str) -> str:
    return (
        f"{batch.name} ({batch.stream.source}) could not be placed in the map of {against}: "
        + (
            f"no submap of its path matched (best score {best_score:.2f}, "
            f"at least {config.min_score:.2f} needed)"
            if best_score < config.min_score
            else f"its matches (best score {best_score:.2f}) did not agree on one place "
            f"({config.min_agreeing} needed)"
        )
        + "; does it overlap the others, or is it from another building?"
    )


def _constraints(
    batches: Sequence[Batch],
    poses: Sequence[np.ndarray],
    slam_config: SlamConfig,
    config: TeamConfig,
    base: OccupancyMap | None,
    entries: list[dict[str, Any]],
) -> list:
    """Every batch's submaps matched, near ``poses``, into the map of all the other batches
    (and the base map); the counts go into ``entries``."""
    constraints = []
    for index, batch in enumerate(batches):
        others = [other for other in range(len(batches)) if other != index]
        if not others and base is None:
            continue
        occupancy = render(
            [batches[o] for o in others], [poses[o] for o in others], slam_config, base
        )
        submaps = [
            submap_at(batch.stream, batch.path, centre, config)
            for centre in submap_centres(len(batch.stream), config.constraint_stride, config)
        ]
        found = cross_constraints(
            GlobalMatcher(occupancy),
            index,
            submaps,
            poses[index],
            [(o, poses[o]) for o in others],
            base is not None,
            config,
        )
        entries[index]["constraints"] = len(found)
        entries[index]["constraint_mean_score"] = (
            float(np.mean([c.score for c in found])) if found else None
        )
        constraints += found
    return constraints


def fuse_batches(
    batches: Sequence[Batch],
    slam_config: SlamConfig,
    config: TeamConfig,
    base: OccupancyMap | None = None,
) -> TeamMap:
    """Register ``batches`` (and ``base``, fixed) into one map and refine them together."""
    if not batches:
        raise TeamError("a team build needs at least one batch")
    began = time.perf_counter()
    count = len(batches)
    transforms: list[np.ndarray | None] = [None] * count
    entries: list[dict[str, Any]] = [
        {"robot": batch.name, "source": batch.stream.source, "scans": len(batch.stream)}
        for batch in batches
    ]
    if base is None:
        transforms[0] = np.zeros(3)
        entries[0]["placement"] = "anchor: its frame is the map's"
    search = [
        [
            submap_at(b.stream, b.path, c, config)
            for c in submap_centres(len(b.stream), config.search_stride, config)
        ]
        for b in batches
    ]
    best_scores = [0.0] * count
    while pending := [index for index in range(count) if transforms[index] is None]:
        placed = [index for index in range(count) if transforms[index] is not None]
        occupancy = render(
            [batches[i] for i in placed],
            [compose(transforms[i], batches[i].path) for i in placed],
            slam_config,
            base,
        )
        matcher = GlobalMatcher(occupancy)
        for index in pending:
            placement, best_scores[index] = place_batch(
                matcher, search[index], batches[index].path, config
            )
            if placement is not None:
                transforms[index] = placement.transform
                entries[index]["placement"] = {
                    "transform": placement.transform.tolist(),
                    "matches": [{"scan": c, "score": s} for c, s in placement.matches],
                    "global_queries": placement.queries,
                }
        if all(transforms[index] is None for index in pending):
            against = (
                "the base map"
                if base is not None and not placed
                else ", ".join(
                    [batches[i].name for i in placed]
                    + (["the base map"] if base is not None else [])
                )
            )
            raise TeamError(
                "; ".join(
                    _placement_error(batches[i], best_scores[i], config, against) for i in pending
                )
            )
    placed_seconds = time.perf_counter() - began
    predicted = [
        compose(transform, batch.path) for transform, batch in zip(transforms, batches, strict=True)
    ]
    poses = predicted
    for _ in range(config.refinement_rounds):
        constraints = _constraints(batches, poses, slam_config, config, base, entries)
        poses = optimise_poses(
            [batch.path for batch in batches],
            poses,
            constraints,
            config,
            anchor=None if base is not None else 0,
        )
    constrained_seconds = time.perf_counter() - began
    for entry, before, after in zip(entries, predicted, poses, strict=True):
        entry["refinement_shift_m"], entry["refinement_turn_deg"] = path_change(before, after)
    occupancy = render(batches, poses, slam_config, base)
    report = {
        "batches": entries,
        "constraints": len(constraints),
        "base_map": None if base is None else {"width": base.width, "height": base.height},
        "team_config": config.to_dict(),
        "seconds": {
            "placement": placed_seconds,
            "refinement": constrained_seconds - placed_seconds,
            "render": time.perf_counter() - began - constrained_seconds,
        },
    }
    return TeamMap(poses, occupancy, report)
