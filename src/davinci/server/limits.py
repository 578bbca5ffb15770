"""The server's limits: what one request or job may ask for, checked before any work is done.

One record (:class:`Limits`) holds every bound; the server and the gateway read it from the same
ROS parameters (``~max_robots_per_job`` ...; see docs/server.md). Each check raises
:class:`LimitExceeded`, whose message names the limit and its value, so a client knows which
setting refused it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np


class LimitExceeded(ValueError):
    """A request or its data is beyond one of the server's limits (the message names it)."""


@dataclass(frozen=True)
class Limits:
    max_robots_per_job: int = 16
    max_bags_per_job: int = 2000
    max_particles: int = 500
    max_passes: int = 10
    max_tasks: int = 64
    max_map_cells: int = 64_000_000
    """Cells of a job's map: the odometry's extent plus the laser range, at the resolution."""
    max_odometry_jump_m: float = 5.0
    """Metres the odometry may move between two consecutive scans (a robot's speed bounds it)."""
    max_region_cells: int = 16_000_000
    """Cells of one map-region request (x, y, w, h)."""
    max_json_depth: int = 32
    max_number_digits: int = 40
    """Digits of a number in a JSON body (10**400 is no map setting)."""

    @classmethod
    def from_params(cls, get_param) -> Limits:
        """The limits from ``get_param(name, default)`` (rospy.get_param of a node's ``~``)."""
        values = {}
        for item in fields(cls):
            kind = float if item.type in (float, "float") else int
            values[item.name] = kind(get_param(f"~{item.name}", item.default))
        return cls(**values)


def check_count(what: str, count: int, limit: int, name: str) -> None:
    if count > limit:
        raise LimitExceeded(f"{count} {what} exceed the limit of {limit} ({name})")


def check_build_request(
    limits: Limits,
    robots: Sequence[str],
    bag_ids: Sequence[str],
    particles: int = 0,
    passes: int = 0,
    tasks: int = 0,
) -> None:
    """A build request's own sizes, before the store is asked anything (0: the default)."""
    check_count("robots", len(robots), limits.max_robots_per_job, "max_robots_per_job")
    check_count("bag ids", len(bag_ids), limits.max_bags_per_job, "max_bags_per_job")
    for what, value, limit in (
        ("particles", particles, limits.max_particles),
        ("passes", passes, limits.max_passes),
        ("tasks", tasks, limits.max_tasks),
    ):
        if value < 0:
            raise LimitExceeded(f"{what} must be >= 0, got {value}")
        check_count(what, value, limit, f"max_{what}")


def check_selected_bags(limits: Limits, count: int) -> None:
    check_count("bags", count, limits.max_bags_per_job, "max_bags_per_job")


def check_map_extent(
    limits: Limits, odom_xy: np.ndarray, max_range: float, resolution: float
) -> None:
    """The map a job would build from odometry ``odom_xy`` (N, 2) fits ``max_map_cells``: its
    box grows by the laser's range on every side."""
    if len(odom_xy) == 0:
        return
    span = np.ptp(odom_xy, axis=0) + 2.0 * max_range
    cells = math.prod(math.ceil(float(side) / resolution) + 1 for side in span)
    if cells > limits.max_map_cells:
        raise LimitExceeded(
            f"the odometry spans {span[0]:.0f} x {span[1]:.0f} m: a {cells}-cell map at "
            f"{resolution:g} m exceeds the limit of {limits.max_map_cells} cells (max_map_cells)"
        )


def check_region(limits: Limits, width: float, height: float, resolution: float) -> None:
    cells = math.ceil(abs(width) / resolution) * math.ceil(abs(height) / resolution)
    if cells > limits.max_region_cells:
        raise LimitExceeded(
            f"the region of {width:g} x {height:g} m is {cells} cells at {resolution:g} m, "
            f"over the limit of {limits.max_region_cells} (max_region_cells)"
        )
