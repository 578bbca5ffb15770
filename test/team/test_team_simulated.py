"""Three simulated robots on different routes through one world, each starting at a place nobody
tells the team: one map, and every robot's path right after ONE rigid transform for the whole team
(issue 12, point 5)."""

from __future__ import annotations

import numpy as np
import pytest

from davinci.backends import get_backend
from davinci.eval.ate import align_rigid_2d
from davinci.pipeline.team import run_team_mapping
from davinci.sim import simulate
from davinci.slam.config import SlamConfig
from davinci.team.split import rebase_odometry

ROUTES = (
    {"start_fraction": 0.0, "route_fraction": 0.7},
    {"start_fraction": 0.35, "route_fraction": 0.7},
    {"start_fraction": 0.7, "route_fraction": 0.7, "reverse": True},
)
"""Each robot drives 70 % of the loop from its own start, the third the other way round."""
ATE_TARGET = 0.10


def _team(world: str, seed: int):
    rng = np.random.default_rng(seed)
    streams, truths = [], []
    for number, route in enumerate(ROUTES, start=1):
        run = simulate(world, seed=seed * 10 + number, robot=f"robot{number}", **route)
        # Odometry from wherever the robot was switched on, facing anywhere.
        start = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
        streams.append(rebase_odometry(run.stream, start))
        truths.append(run.truth)
    config = SlamConfig(particles=30, resolution=0.05, seed=seed)
    return streams, truths, run_team_mapping(streams, config, get_backend("local"))


@pytest.mark.parametrize("world", ["office"])  # the warehouse too in make bench
def test_three_robots_on_different_routes_end_up_in_one_frame(world: str) -> None:
    streams, truths, team = _team(world, seed=1)
    estimated = np.concatenate([team.trajectories[s.robot][:, 1:3] for s in streams])
    true = np.concatenate([truth[:, 1:3] for truth in truths])
    x, y, theta = align_rigid_2d(estimated, true)  # one transform for the whole team
    rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    for stream, truth in zip(streams, truths, strict=True):
        moved = team.trajectories[stream.robot][:, 1:3] @ rotation.T + [x, y]
        ate = float(np.sqrt(np.mean(np.sum((moved - truth[:, 1:3]) ** 2, axis=1))))
        print(f"{world} {stream.robot}: ATE {ate:.3f} m with the team's one transform")
        assert ate <= ATE_TARGET
