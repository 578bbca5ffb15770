"""The team's pose graph (GTSAM): robots put together by cross-robot constraints."""

from __future__ import annotations

import numpy as np

from davinci.team.config import TeamConfig
from davinci.team.posegraph import Constraint, optimise_poses
from davinci.team.se2 import compose, inverse, relative


def _arc(count: int, turn: float) -> np.ndarray:
    poses = [np.zeros(3)]
    for _ in range(count - 1):
        poses.append(compose(poses[-1], np.array([0.2, 0.0, turn])))
    return np.array(poses)


def test_cross_constraints_move_a_robot_into_the_anchor_frame_and_outliers_pull_little() -> None:
    config = TeamConfig()
    anchor, other = _arc(60, 0.01), _arc(50, -0.02)
    truth = np.array([2.0, 1.0, 0.7])  # other's frame in the anchor's
    other_true = compose(truth, other)
    constraints = [
        Constraint(
            1, j, 0, j, relative(anchor[j], other_true[j]), np.array([0.03, 0.03, 0.01]), 0.8
        )
        for j in range(0, 50, 5)
    ]
    # One look-alike match, 2 m off.
    wrong = compose(other_true[25], np.array([2.0, 0.0, 0.3]))
    constraints.append(Constraint(1, 25, 0, 25, relative(anchor[25], wrong), np.full(3, 0.03), 0.6))
    start = compose(compose(truth, np.array([0.3, -0.2, 0.05])), other)  # a rough placement
    poses = optimise_poses([anchor, other], [anchor, start], constraints, config)
    assert np.abs(poses[0] - anchor).max() < 0.02  # the anchor bends little
    error = np.hypot(*(poses[1][:, :2] - other_true[:, :2]).T)
    assert error.max() < 0.05
    assert np.abs(np.angle(np.exp(1j * (poses[1][:, 2] - other_true[:, 2])))).max() < 0.01


def test_base_map_priors_fix_the_frame_and_a_loose_robot_stays_put() -> None:
    config = TeamConfig()
    path = _arc(30, 0.0)
    placed = compose(np.array([5.0, 5.0, 1.0]), path)
    priors = [
        Constraint(
            0, j, -1, 0, compose(placed[j], np.array([0.0, 0.1, 0.0])), np.full(3, 0.02), 0.9
        )
        for j in (0, 10, 20)
    ]
    loose = _arc(10, 0.1)
    poses = optimise_poses([path, loose], [placed, loose], priors, config, anchor=None)
    # The priors say 0.1 m to the robot's left all along: the whole path moves there.
    expected = compose(placed, np.array([0.0, 0.1, 0.0]))
    assert np.hypot(*(poses[0][:, :2] - expected[:, :2]).T).max() < 0.02
    assert np.allclose(poses[1], loose, atol=1e-6)
    assert np.allclose(compose(poses[1][0], inverse(poses[1][0])), 0.0, atol=1e-12)
