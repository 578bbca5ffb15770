"""Dead reckoning for the Rovio's three omni wheels from MCU-report wheel ticks.

The API documents the ticks but not the geometry, so it is a parameter: wheels at ``radius`` from
the centre, front-left at +60 degrees, front-right at -60 degrees and rear at 180 degrees, each
rolling tangentially; a positive tick moves the front wheels' contact points forward and the rear
wheel's to the left. Wheel speeds are ``WHEEL_MATRIX @ (vx, vy, w * radius)``; odometry inverts
it and integrates the body motion exactly as a circular arc (Probabilistic Robotics eq. 5.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from davinci.proxies.diff_drive_odometry import integrate_arc

_C, _S = math.cos(math.radians(30)), math.sin(math.radians(30))
WHEEL_MATRIX = np.array(
    [
        [_C, -_S, -1.0],  # left
        [_C, _S, 1.0],  # right
        [0.0, 1.0, -1.0],  # rear
    ]
)
_BODY_FROM_WHEELS = np.linalg.inv(WHEEL_MATRIX)

# Defaults for the Rovio, measured nowhere official: set them per robot as ROS parameters.
DEFAULT_TICKS_PER_METRE = 3000.0
DEFAULT_WHEEL_RADIUS_M = 0.11


def body_motion(travel: np.ndarray, radius: float) -> tuple[float, float, float]:
    """(dx, dy, dtheta) in the robot frame for the wheels' travel in metres."""
    dx, dy, arc = _BODY_FROM_WHEELS @ travel
    return float(dx), float(dy), float(arc / radius)


@dataclass
class OmniOdometry:
    """Pose (m, rad) and velocity (forward, leftward m/s; rad/s) of base_link in odom."""

    ticks_per_metre: float = DEFAULT_TICKS_PER_METRE
    wheel_radius: float = DEFAULT_WHEEL_RADIUS_M
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def add_ticks(self, left: int, right: int, rear: int, dt: float) -> None:
        travel = np.array([left, right, rear], dtype=float) / self.ticks_per_metre
        dx, dy, dtheta = body_motion(travel, self.wheel_radius)
        # At constant body velocity the robot moves along an arc whose direction keeps a fixed
        # angle to its heading: integrate the arc along that direction, then turn back.
        heading = math.atan2(dy, dx)
        distance = math.hypot(dx, dy)
        x, y, theta = integrate_arc(self.x, self.y, self.theta + heading, distance, dtheta)
        self.x, self.y, self.theta = x, y, math.remainder(theta - heading, math.tau)
        if dt > 0:
            self.velocity = (dx / dt, dy / dt, dtheta / dt)
