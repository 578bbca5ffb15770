"""One pose graph over every robot's scan poses, solved with GTSAM (Levenberg-Marquardt).

Probabilistic Robotics Ch. 11 (GraphSLAM): the poses are the nodes; each robot's own FastSLAM
path gives a chain of motion constraints between its consecutive scans; a submap of one robot
matched into the map near another robot's pose gives a constraint between the two robots (or,
against a fixed base map, a prior on the pose itself). Cross-robot constraints carry a Huber
kernel, so a look-alike match that slipped through pulls less than the many that agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import gtsam
import numpy as np

from davinci.team.config import TeamConfig
from davinci.team.se2 import relative

HUBER_K = 1.345
"""Huber threshold in standard deviations (95 % efficiency on Gaussian residuals)."""
ANCHOR_SIGMA = 1e-4
"""The anchor robot's first pose is the common frame: held all but fixed."""
LOOSE_SIGMAS = np.array([1.0, 1.0, 0.1])
"""A robot no constraint ties to the others stays where its placement put it, held by a prior
this loose (m, m, rad): it keeps the graph determined and pulls against nothing."""


@dataclass(frozen=True)
class Constraint:
    """Pose of scan ``scan`` of robot ``robot`` measured relative to scan ``other_scan`` of
    robot ``other`` (``other`` = -1: in the fixed base map's frame, a prior)."""

    robot: int
    scan: int
    other: int
    other_scan: int
    relative: np.ndarray
    """(3,) x, y, theta of the scan's pose in the other pose's frame (or the base map's)."""
    sigmas: np.ndarray
    """(3,) standard deviations of ``relative``."""
    score: float


def _key(offsets: list[int], robot: int, scan: int) -> int:
    return offsets[robot] + scan


def _pose2(row: np.ndarray) -> gtsam.Pose2:
    return gtsam.Pose2(float(row[0]), float(row[1]), float(row[2]))


def motion_sigmas(step: np.ndarray, config: TeamConfig) -> np.ndarray:
    """(3,) standard deviations of one scan-to-scan step of a robot's own path."""
    distance, turn = float(np.hypot(step[0], step[1])), abs(float(step[2]))
    linear = config.odometry_sigma_xy[0] + config.odometry_sigma_xy[1] * distance
    angular = config.odometry_sigma_theta[0] + config.odometry_sigma_theta[1] * turn
    return np.array([linear, linear, angular])


def optimise_poses(
    own_paths: Sequence[np.ndarray],
    initial: Sequence[np.ndarray],
    constraints: Sequence[Constraint],
    config: TeamConfig,
    anchor: int | None = 0,
) -> list[np.ndarray]:
    """Every robot's poses (one (N_r, 3) array each) in the common frame, jointly optimised.

    ``own_paths`` are the robots' FastSLAM paths, each in its own frame (only their steps are
    used); ``initial`` the same paths placed in the common frame. ``anchor`` is the robot whose
    first pose stays where it is; None when priors from a base map fix the frame.
    """
    offsets = np.concatenate([[0], np.cumsum([len(path) for path in own_paths])]).tolist()
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    for robot, (path, start) in enumerate(zip(own_paths, initial, strict=True)):
        for scan, pose in enumerate(start):
            values.insert(_key(offsets, robot, scan), _pose2(pose))
        steps = relative(path[:-1], path[1:])
        for scan, step in enumerate(steps):
            noise = gtsam.noiseModel.Diagonal.Sigmas(motion_sigmas(step, config))
            graph.add(
                gtsam.BetweenFactorPose2(
                    _key(offsets, robot, scan), _key(offsets, robot, scan + 1), _pose2(step), noise
                )
            )
    if anchor is not None:
        noise = gtsam.noiseModel.Isotropic.Sigma(3, ANCHOR_SIGMA)
        graph.add(
            gtsam.PriorFactorPose2(_key(offsets, anchor, 0), _pose2(initial[anchor][0]), noise)
        )
    for constraint in constraints:
        noise = gtsam.noiseModel.Robust.Create(
            gtsam.noiseModel.mEstimator.Huber.Create(HUBER_K),
            gtsam.noiseModel.Diagonal.Sigmas(np.asarray(constraint.sigmas, dtype=np.float64)),
        )
        key = _key(offsets, constraint.robot, constraint.scan)
        if constraint.other < 0:
            graph.add(gtsam.PriorFactorPose2(key, _pose2(constraint.relative), noise))
        else:
            other = _key(offsets, constraint.other, constraint.other_scan)
            graph.add(gtsam.BetweenFactorPose2(other, key, _pose2(constraint.relative), noise))
    tied = {c.robot for c in constraints} | {c.other for c in constraints if c.other >= 0}
    for robot in sorted(set(range(len(own_paths))) - tied - {anchor}):
        noise = gtsam.noiseModel.Diagonal.Sigmas(LOOSE_SIGMAS)
        graph.add(gtsam.PriorFactorPose2(_key(offsets, robot, 0), _pose2(initial[robot][0]), noise))
    parameters = gtsam.LevenbergMarquardtParams()
    parameters.setMaxIterations(100)
    result = gtsam.LevenbergMarquardtOptimizer(graph, values, parameters).optimize()
    return [
        np.array(
            [
                [(p := result.atPose2(_key(offsets, robot, scan))).x(), p.y(), p.theta()]
                for scan in range(len(path))
            ]
        )
        for robot, path in enumerate(own_paths)
    ]
