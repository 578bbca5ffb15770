"""Localization requests: where a robot's laser scan fits a served map version (no ROS here).

One GlobalMatcher per map version, built on first use and kept for the next requests (its
likelihood grids take a fraction of a second and some MiB; a few versions are kept). Requests
are bounded: beams per scan, search windows.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from davinci.registration import SCAN_TUNING, GlobalMatcher, Match, Refusal, scan_points
from davinci.server.maps import MapRegistry, MapVersion

MAX_BEAMS = 8192
"""Beams per scan (a 0.25-degree 360-degree scanner has 1440)."""
MAX_LINEAR_WINDOW = 100.0
"""Metres around a hint; beyond it, ask without a hint."""
DEFAULT_LINEAR_WINDOW = 1.0
DEFAULT_ANGULAR_WINDOW = 0.5
"""Windows of a hint that leaves them at zero (metres, radians)."""
MATCHERS_KEPT = 4
"""Map versions whose matcher stays in memory (a 0.05 m Intel map's takes about 15 MiB)."""
MIN_SCORE = 0.6
"""Fraction of a scan's returns that must fall on the map's structure."""


class LocalizationError(ValueError):
    """A localization request that cannot be served as asked; the message says why."""


@dataclass(frozen=True)
class Hint:
    """A pose in the map frame and how far from it to search."""

    x: float
    y: float
    theta: float
    linear_window: float = 0.0
    angular_window: float = 0.0

    def windows(self) -> tuple[float, float]:
        """(metres, radians), defaults for zero, each checked against its bound."""
        values = (self.x, self.y, self.theta, self.linear_window, self.angular_window)
        if not all(math.isfinite(value) for value in values):
            raise LocalizationError(f"the hint must be finite numbers, got {values}")
        linear = self.linear_window or DEFAULT_LINEAR_WINDOW
        angular = self.angular_window or DEFAULT_ANGULAR_WINDOW
        if not 0 < linear <= MAX_LINEAR_WINDOW:
            raise LocalizationError(
                f"linear_window must be from 0 to {MAX_LINEAR_WINDOW:g} m, got {linear:g}"
            )
        if not 0 < angular <= math.pi:
            raise LocalizationError(f"angular_window must be from 0 to pi rad, got {angular:g}")
        return linear, angular


class Localizer:
    """Matches scans against the versions of ``registry``, a matcher cached per version."""

    def __init__(self, registry: MapRegistry, min_score: float = MIN_SCORE) -> None:
        self.registry = registry
        self.min_score = min_score
        self._lock = threading.Lock()
        self._matchers: OrderedDict[tuple[str, int], GlobalMatcher] = OrderedDict()

    def localize(
        self,
        version: MapVersion,
        ranges: np.ndarray,
        angles: np.ndarray,
        max_range: float,
        laser_offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
        hint: Hint | None = None,
    ) -> Match | Refusal:
        """The pose of the robot's base on ``version`` from one scan (ranges at ``angles`` in
        the laser frame, readings >= ``max_range`` without a return), or a Refusal saying why
        the scan does not say where it is. LocalizationError for a request out of bounds."""
        ranges = np.asarray(ranges, dtype=np.float64)
        angles = np.asarray(angles, dtype=np.float64)
        if not 0 < len(ranges) <= MAX_BEAMS:
            raise LocalizationError(f"a scan must have 1 to {MAX_BEAMS} beams, got {len(ranges)}")
        if len(angles) != len(ranges) or not np.isfinite(angles).all():
            raise LocalizationError("the scan's beam angles must be finite, one per range")
        if not (math.isfinite(max_range) and max_range > 0):
            raise LocalizationError(f"the scan's range_max must be > 0 m, got {max_range}")
        if not all(math.isfinite(value) for value in laser_offset):
            raise LocalizationError(f"the laser offset must be finite, got {laser_offset}")
        points = scan_points(ranges, angles, max_range, laser_offset)
        search = None
        if hint is not None:
            linear, angular = hint.windows()
            search = (np.array([hint.x, hint.y, hint.theta]), linear, angular)
        return self.matcher(version).locate(points, search, min_score=self.min_score)

    def matcher(self, version: MapVersion) -> GlobalMatcher:
        key = (version.name, version.version)
        with self._lock:
            if key in self._matchers:
                self._matchers.move_to_end(key)
                return self._matchers[key]
            try:
                matcher = GlobalMatcher(self.registry.load(version), **SCAN_TUNING)
            except ValueError as error:
                raise LocalizationError(
                    f"map {version.name} version {version.version} cannot be matched: {error}"
                ) from None
            self._matchers[key] = matcher
            while len(self._matchers) > MATCHERS_KEPT:
                self._matchers.popitem(last=False)
            return matcher
