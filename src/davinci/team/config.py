"""The knobs of a team reduce, in one frozen record that travels in task records like SlamConfig."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from davinci.slam.config import config_from_dict


@dataclass(frozen=True)
class TeamConfig:
    """How batches are registered into one map and refined together."""

    submap_scans: int = 21
    """Consecutive scans whose returns make one local submap (centred on its middle scan): a
    single scan of a corridor or of one of many identical rooms fits many places, a few metres
    of path rarely do."""
    search_stride: int = 20
    """Scans between the centres of the submaps tried in the global search (no pose hint)."""
    constraint_stride: int = 10
    """Scans between the centres of the submaps matched, once a batch is placed, for the pose
    graph's cross-robot constraints (searched near the pose the placement predicts)."""
    voxel: float = 0.10
    """Metres: a submap keeps one point per voxel, so every place weighs alike."""
    max_points: int = 600
    """At most this many points per submap (an even subsample): bounds a global query's cost."""
    min_score: float = 0.55
    """Smallest match score (fraction of a submap's points on the map's structure) accepted."""
    agree_distance: float = 0.30
    agree_angle: float = math.radians(3.0)
    """Two submap matches agree on where a batch lies when the frames they imply differ by no
    more than this."""
    min_agreeing: int = 2
    """Matches that must agree before a batch counts as placed (one good match can be a look-
    alike place)."""
    max_global_queries: int = 48
    """Global searches per batch and placement round at most: bounds the reduce's time."""
    window_linear: float = 0.5
    window_angular: float = math.radians(8.0)
    """Search window round the predicted pose of a constraint's submap."""
    link_distance: float = 3.0
    """Metres: a cross-robot constraint links a submap to the nearest pose of a placed robot
    within this distance (a submap farther from all of them is tied to the base map if any)."""
    refinement_rounds: int = 3
    """Constraints and optimisation repeated this often, each round matching the submaps near the
    poses the last one optimised (a closer start finds more, and more precise, constraints)."""
    odometry_sigma_xy: tuple[float, float] = (0.01, 0.02)
    odometry_sigma_theta: tuple[float, float] = (math.radians(0.25), 0.02)
    """Standard deviation of a batch's own scan-to-scan motion (from its FastSLAM path) as
    ``base + factor * step``: the filter's path is locally accurate, so the graph bends a batch
    only where the cross-robot constraints pull."""
    match_sigma_floor: tuple[float, float] = (0.03, math.radians(0.6))
    """Smallest standard deviation (m, rad) given to a submap match, whatever its covariance."""

    def __post_init__(self) -> None:
        names = ("submap_scans", "search_stride", "constraint_stride", "max_points")
        for name in (*names, "refinement_rounds"):
            if getattr(self, name) < 1:
                raise ValueError(f"team {name} must be >= 1, got {getattr(self, name)}")
        if self.min_agreeing < 1 or self.max_global_queries < 1:
            raise ValueError("team min_agreeing and max_global_queries must be >= 1")
        if not 0.0 < self.min_score <= 1.0:
            raise ValueError(f"team min_score must be in (0, 1], got {self.min_score}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TeamConfig:
        return config_from_dict(cls, values, "team")
