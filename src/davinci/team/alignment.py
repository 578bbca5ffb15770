"""Where a robot batch lies in the team's map: global submap registration, then constraints.

Placement (no pose hint): submaps spread along the batch's own path are matched against the whole
map at every heading (:class:`davinci.registration.GlobalMatcher`, branch and bound). Each match
implies a transform from the batch's frame into the map's; a batch is placed when
``min_agreeing`` of them agree (one good match can be a look-alike place, two that imply the same
frame from different places of the path rarely are).

Constraints (for the pose graph): once every batch is placed, each submap along each batch's path
is matched near its predicted pose against the map of all the other batches (and the base map),
and tied to the nearest pose of another robot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from davinci.eval.poses import wrap_angle
from davinci.registration import GlobalMatcher, Match
from davinci.team.config import TeamConfig
from davinci.team.posegraph import Constraint
from davinci.team.se2 import compose, inverse, relative
from davinci.team.submaps import Submap


@dataclass(frozen=True)
class Placement:
    """A batch's frame in the map's: ``map pose = transform (+) own pose``."""

    transform: np.ndarray
    matches: list[tuple[int, float]]
    """(submap centre scan, score) of the matches that agreed on it."""
    queries: int
    """Global searches it took."""


def spread_order(count: int) -> list[int]:
    """0..count-1 in an order that covers the range evenly from the start (golden-ratio
    sequence), so that a search that stops early has still looked all along the path."""
    return sorted(range(count), key=lambda index: (index * 0.6180339887498949) % 1.0)


def _agree(first: np.ndarray, second: np.ndarray, config: TeamConfig) -> bool:
    return bool(
        np.hypot(*(first[:2] - second[:2])) <= config.agree_distance
        and abs(wrap_angle(first[2] - second[2])) <= config.agree_angle
    )


def _largest_agreement(
    candidates: list[tuple[int, Match, np.ndarray]], config: TeamConfig
) -> list[tuple[int, Match, np.ndarray]]:
    groups = [
        [other for other in candidates if _agree(candidate[2], other[2], config)]
        for candidate in candidates
    ]
    return max(
        groups, key=lambda group: (len(group), sum(m.score for _, m, _ in group)), default=[]
    )


def place_batch(
    matcher: GlobalMatcher, submaps: Sequence[Submap], path: np.ndarray, config: TeamConfig
) -> tuple[Placement | None, float]:
    """The batch's placement in the matcher's map, or None; and the best score any submap got."""
    candidates: list[tuple[int, Match, np.ndarray]] = []
    queries, best_score = 0, 0.0
    for index in spread_order(len(submaps))[: config.max_global_queries]:
        submap = submaps[index]
        queries += 1
        match = matcher.match(submap.points, min_score=config.min_score)
        if match is None:
            continue
        best_score = max(best_score, match.score)
        candidates.append((submap.centre, match, compose(match.pose, inverse(path[submap.centre]))))
        if len(_largest_agreement(candidates, config)) > config.min_agreeing:
            break
    group = _largest_agreement(candidates, config)
    if len(group) < config.min_agreeing:
        return None, best_score
    weights = np.array([match.score for _, match, _ in group])
    transforms = np.array([transform for _, _, transform in group])
    heading = np.arctan2(weights @ np.sin(transforms[:, 2]), weights @ np.cos(transforms[:, 2]))
    mean = np.array([*(weights @ transforms[:, :2]) / weights.sum(), heading])
    return Placement(
        mean, [(centre, match.score) for centre, match, _ in group], queries
    ), best_score


def match_sigmas(match: Match, config: TeamConfig) -> np.ndarray:
    """(3,) standard deviations of a submap match: its covariance's, at least the floor."""
    spread = np.sqrt(np.maximum(np.diag(np.asarray(match.covariance, dtype=np.float64)), 0.0))
    floor = np.array([config.match_sigma_floor[0]] * 2 + [config.match_sigma_floor[1]])
    return np.maximum(spread, floor)


def cross_constraints(
    matcher: GlobalMatcher,
    robot: int,
    submaps: Sequence[Submap],
    predicted: np.ndarray,
    others: Sequence[tuple[int, np.ndarray]],
    with_base: bool,
    config: TeamConfig,
) -> list[Constraint]:
    """Constraints between ``robot``'s submaps and the poses of the ``others`` (robot, (N, 3)
    poses in the map frame) whose map the matcher holds, searched near ``predicted`` ((N, 3):
    the robot's poses in the map frame as placed)."""
    owners = np.concatenate([np.full(len(poses), other) for other, poses in others] or [[]])
    indices = np.concatenate([np.arange(len(poses)) for _, poses in others] or [[]])
    stacked = np.concatenate([poses for _, poses in others]) if others else np.zeros((0, 3))
    tree = cKDTree(stacked[:, :2]) if len(stacked) else None
    constraints = []
    for submap in submaps:
        hint = (predicted[submap.centre], config.window_linear, config.window_angular)
        match = matcher.match(submap.points, hint=hint, min_score=config.min_score)
        if match is None:
            continue
        sigmas = match_sigmas(match, config)
        distance, nearest = (np.inf, -1) if tree is None else tree.query(match.pose[:2])
        if distance <= config.link_distance:
            other, other_scan = int(owners[nearest]), int(indices[nearest])
            measured = relative(stacked[nearest], match.pose)
            constraints.append(
                Constraint(robot, submap.centre, other, other_scan, measured, sigmas, match.score)
            )
        elif with_base:
            constraints.append(
                Constraint(robot, submap.centre, -1, 0, np.asarray(match.pose), sigmas, match.score)
            )
    return constraints
