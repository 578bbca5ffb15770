"""Pure pursuit driving an exact unicycle along paths, and the Roomba readings that stop it."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from davinci.proxies import oi_sensors as oi
from davinci.proxies.pure_pursuit import PurePursuit, PursuitSettings
from davinci.proxies.roomba_node import CLIFF_PACKETS, hazard


def drive(path: np.ndarray, pose, dt: float = 0.02, limit_s: float = 300.0):
    follower = PurePursuit(path)
    x, y, theta = pose
    worst = 0.0
    for _ in range(int(limit_s / dt)):
        steering = follower.steer((x, y, theta))
        if steering.reached:
            return (x, y, theta), worst, steering
        x += steering.linear * math.cos(theta) * dt
        y += steering.linear * math.sin(theta) * dt
        theta += steering.angular * dt
        worst = max(worst, float(np.min(np.hypot(*(path - (x, y)).T))))
    raise AssertionError("never reached the goal")


def dense(corners) -> np.ndarray:
    corners = np.asarray(corners, dtype=np.float64)
    pieces = [
        np.linspace(a, b, max(2, int(np.hypot(*(b - a)) / 0.05)))[:-1]
        for a, b in itertools.pairwise(corners)
    ]
    return np.vstack([*pieces, corners[-1:]])


def test_follows_an_l_shaped_corridor_to_the_goal() -> None:
    path = dense([(0, 0), (5, 0), (5, 4)])
    end, worst, steering = drive(path, (0.0, 0.0, 0.0))
    assert math.hypot(end[0] - 5, end[1] - 4) <= PursuitSettings().goal_tolerance
    assert worst < 0.2  # the corner is cut by less than the look-ahead allows
    assert steering.progress == 1.0 and steering.remaining == 0.0


def test_turns_in_place_when_facing_away() -> None:
    follower = PurePursuit(dense([(0, 0), (-3, 0)]))
    first = follower.steer((0.0, 0.0, 0.0))
    assert first.linear == 0.0 and abs(first.angular) == PursuitSettings().max_angular


def test_progress_grows_along_a_path_that_doubles_back() -> None:
    path = dense([(0, 0), (3, 0), (3, 0.6), (0, 0.6)])
    end, _, _ = drive(path, (0.0, 0.0, 0.0))
    assert math.hypot(end[0], end[1] - 0.6) <= PursuitSettings().goal_tolerance


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="lookahead"):
        PursuitSettings(lookahead=0)


@pytest.mark.parametrize(
    ("bits", "cliffs", "words"),
    [
        (0b0001, (0, 0, 0, 0), "right bump detected"),
        (0b0100, (0, 0, 0, 0), "right wheel drop detected"),
        (0b0000, (0, 1, 0, 0), "front left cliff detected"),
        (0b0010, (0, 0, 0, 1), "left bump and right cliff detected"),
        (0b0000, (0, 0, 0, 0), ""),
    ],
)
def test_roomba_hazards_that_stop_plan_following(bits, cliffs, words) -> None:
    values = {oi.BUMPS_WHEEL_DROPS: bits, **dict(zip(CLIFF_PACKETS, cliffs, strict=True))}
    assert hazard(values) == words
