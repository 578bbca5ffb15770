"""How the simulated robots move: a rigid body at constant velocity for a time step.

The emulators' own physics, independent of the proxies' odometry (davinci.proxies), so that
dead reckoning is tested against motion it did not compute itself. With body-frame velocity
(vx, vy) and yaw rate w held for t seconds, the heading turns by w t and the world displacement
is R(theta) (sin(wt)/w I + (1 - cos(wt))/w J) (vx, vy), J the 90-degree rotation; as w -> 0 it
tends to R(theta) (vx, vy) t.
"""

from __future__ import annotations

import math


def move_body(
    x: float, y: float, theta: float, vx: float, vy: float, w: float, t: float
) -> tuple[float, float, float]:
    """Pose after moving at body velocity (vx forward, vy leftward m/s; w rad/s) for t s."""
    turn = w * t
    if abs(turn) < 1e-12:
        along, across = t, 0.0
    else:
        along, across = math.sin(turn) / w, (1.0 - math.cos(turn)) / w
    # displacement in the frame of the start pose, then rotated into the world
    forward = along * vx - across * vy
    leftward = across * vx + along * vy
    cos_theta, sin_theta = math.cos(theta), math.sin(theta)
    return (
        x + cos_theta * forward - sin_theta * leftward,
        y + sin_theta * forward + cos_theta * leftward,
        math.remainder(theta + turn, math.tau),
    )
