"""Pure pursuit path following (Coulter 1992, "Implementation of the Pure Pursuit Path Tracking
Algorithm", CMU-RI-TR-92-01) from dead-reckoned poses: no ROS here.

Each step: find the path point nearest the robot at or after the last one (progress never runs
backwards, so a path that passes near itself is followed in order), take the point one look-ahead
distance further along the path, and steer on the circular arc through it: curvature
``k = 2 y / L^2`` with (x, y) the look-ahead point in the robot frame and L its distance. Heading
errors beyond ``turn_in_place`` rotate on the spot first; the speed ramps down within
``slow_down`` of the goal, which is reached within ``goal_tolerance``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PursuitSettings:
    lookahead: float = 0.35
    """Metres along the path ahead of the nearest point."""
    speed: float = 0.3
    max_angular: float = 1.2
    turn_in_place: float = 0.9
    """Radians of heading error beyond which the robot rotates without advancing."""
    goal_tolerance: float = 0.05
    slow_down: float = 0.5
    min_speed: float = 0.04

    def __post_init__(self) -> None:
        for name in ("lookahead", "speed", "max_angular", "goal_tolerance", "min_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"pure pursuit {name} must be positive, got {getattr(self, name)}")


@dataclass(frozen=True)
class Steering:
    linear: float
    """m/s forward."""
    angular: float
    """rad/s counter-clockwise."""
    reached: bool
    progress: float
    """Fraction 0..1 of the path's length behind the robot."""
    remaining: float
    """Metres along the path still to go."""


class PurePursuit:
    def __init__(self, points: np.ndarray, settings: PursuitSettings = PursuitSettings()) -> None:
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(points) == 0:
            raise ValueError("a path to follow needs at least one point")
        self.points = points
        self.settings = settings
        steps = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(0)
        self.arc = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.arc[-1])
        self._nearest = 0

    @property
    def goal(self) -> np.ndarray:
        return self.points[-1]

    def _advance_nearest(self, position: np.ndarray) -> None:
        """Move the nearest index forward while the next point is no farther (within a window
        of twice the look-ahead, so a far-away later part of the path is never jumped to)."""
        window_end = np.searchsorted(
            self.arc, self.arc[self._nearest] + 2 * self.settings.lookahead, side="right"
        )
        window = self.points[self._nearest : max(window_end, self._nearest + 1)]
        self._nearest += int(np.argmin(np.hypot(*(window - position).T)))

    def _lookahead_point(self) -> np.ndarray:
        target = self.arc[self._nearest] + self.settings.lookahead
        if target >= self.length:
            return self.goal
        after = int(np.searchsorted(self.arc, target))
        before = after - 1
        fraction = (target - self.arc[before]) / max(self.arc[after] - self.arc[before], 1e-12)
        return self.points[before] + fraction * (self.points[after] - self.points[before])

    def steer(self, pose: tuple[float, float, float]) -> Steering:
        """The velocity command at ``pose`` (x, y, theta in the path's frame)."""
        s = self.settings
        position = np.array(pose[:2], dtype=np.float64)
        self._advance_nearest(position)
        to_goal = float(np.hypot(*(self.goal - position)))
        remaining = (
            self.length
            - self.arc[self._nearest]
            + float(np.hypot(*(self.points[self._nearest] - position)))
        )
        progress = self.arc[self._nearest] / self.length if self.length > 0 else 1.0
        near_end = self.length - self.arc[self._nearest] <= s.lookahead
        if to_goal <= s.goal_tolerance and near_end:
            return Steering(0.0, 0.0, True, 1.0, 0.0)
        target = self._lookahead_point()
        dx, dy = target - position
        cos, sin = math.cos(pose[2]), math.sin(pose[2])
        x, y = cos * dx + sin * dy, -sin * dx + cos * dy  # the target in the robot frame
        heading_error = math.atan2(y, x)
        if abs(heading_error) > s.turn_in_place:  # proportional, so that it does not overshoot
            turn = min(s.max_angular, max(0.3, 2.0 * abs(heading_error)))
            return Steering(0.0, math.copysign(turn, heading_error), False, progress, remaining)
        distance_sq = max(x * x + y * y, 1e-12)
        speed = (
            s.speed if to_goal >= s.slow_down else max(s.min_speed, s.speed * to_goal / s.slow_down)
        )
        angular = speed * 2.0 * y / distance_sq
        if abs(angular) > s.max_angular:  # keep the arc: slow down instead of cutting it
            speed *= s.max_angular / abs(angular)
            angular = math.copysign(s.max_angular, angular)
        return Steering(speed, angular, False, progress, remaining)
