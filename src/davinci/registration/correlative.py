"""Global scan-to-map matching: branch-and-bound correlative scan matching.

The score of a pose is the mean, over the scan's points placed at that pose, of a smoothed
likelihood field of the map, ``L = exp(-d^2 / (2 sigma^2))`` with ``d`` the distance to the
nearest occupied cell (Probabilistic Robotics Table 6.3's ``prob(dist, sigma_hit)``, scaled to 1
on an obstacle): 1 when every point lands on a wall, 0 when none lands near one.

The search is Olson's exhaustive correlative matcher ("Real-time correlative scan matching",
ICRA 2009) made fast by branch and bound as in Hess et al. ("Real-time loop closure in 2D LIDAR
SLAM", ICRA 2016): a node is a box of translations (whole cells) times an interval of headings,
and its score bound comes from likelihood grids max-pooled once per map (scipy.ndimage). Unlike
Hess et al., who enumerate the headings and bound only (x, y), the headings are branched on too:
a point at ``|p|`` cells from the robot, seen from anywhere in a node of half-width ``a`` cells
and heading half-width ``beta``, lands within Chebyshev distance ``a + |p| beta`` of where it
lands from the node's centre, so the grid max-pooled over that radius bounds its term. Near
points then prune a node long before far ones stop saturating. Leaves are single cells and
headings ``dtheta`` apart, with ``dtheta`` such that a typical point moves half a cell between two
(Hess et al. eq. 7). The search is depth-first, children best bound first; candidates are only
where the robot can stand (near known free space). The best leaf is then refined to sub-cell
precision by hill climbing on the bilinearly interpolated field, and its covariance comes from
the likelihood surface around it (Olson 2009, Sec. IV-C).

A match is refused, with the reason, rather than guessed when the scan does not say where the
robot is. Two tests cover the two scales of ambiguity: a second, thresholded search outside a
neighbourhood of the best leaf looks for a distinct peak nearly as good (another room alike), and
inside that neighbourhood the covariance shows a flat ridge (a corridor, a turn that fits nearly
as well) once its lattice spans a good part of it (``covariance_steps``); a covariance larger
than ``max_position_sd`` / ``max_heading_sd`` is refused, and the refusal carries the match.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
from numba import njit
from scipy import ndimage, special

from davinci.maps.occupancy_map import UNKNOWN, OccupancyMap
from davinci.slam.raycast import beam_returns

OCCUPIED_PERCENT = 65
"""Cells above map_server's default occupied_thresh (0.65) are obstacles."""
FREE_PERCENT = 50
"""Known cells below this are where the robot may stand: more likely free than occupied (a map
of few scans has free space well above map_server's free_thresh of 0.196)."""
LEVEL_RADII = (0, 1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64)
"""Radii (cells) of the max-pooled grids; a point whose reach exceeds the last bounds by 1."""
FULL = 255
"""A likelihood of 1 in the grids' fixed point (uint8 keeps every grid in a few MiB of cache)."""
NOT_FOUND, OUT_OF_BUDGET = -1, -2
"""What the branch and bound returns instead of a score."""
DEPTHS = 1 << 12
"""Queue keys are bound * DEPTHS + how small the node is (ties go to the smaller node)."""
Z_HIT, Z_RANDOM = 0.9, 0.1
"""Mixture weights of the per-point likelihood (Table 6.3) used for the covariance only."""


@dataclass(frozen=True)
class Match:
    """Where a scan fits the map."""

    pose: np.ndarray
    """(3,) x, y, theta in the map frame of the frame the points are given in."""
    score: float
    """0..1: the mean smoothed likelihood of the points, about the fraction on map structure."""
    covariance: np.ndarray
    """(3, 3) of (x, y, theta) from the score surface around the optimum (m^2, rad^2)."""

    def position_sd(self) -> tuple[float, np.ndarray]:
        """(metres, (2,) unit vector): the largest standard deviation of the position and the
        direction it lies along (along the corridor, when the scan sees one)."""
        variances, axes = np.linalg.eigh(self.covariance[:2, :2])
        return math.sqrt(max(float(variances[-1]), 0.0)), axes[:, -1]

    def heading_sd(self) -> float:
        """Radians."""
        return math.sqrt(max(float(self.covariance[2, 2]), 0.0))


@dataclass(frozen=True)
class Refusal:
    """Why a scan was not placed on the map."""

    reason: str
    match: Match | None = None
    """The best pose when it was found but is too uncertain (its covariance too large)."""


@dataclass(frozen=True)
class MatcherTuning:
    """The matcher's knobs (GlobalMatcher's ``**tuning``)."""

    sigma: float = 0.05
    """Metres: the likelihood field's standard deviation (refinement, score, covariance)."""
    search_resolution: float = 0.1
    """Metres: the branch and bound's lattice (a multiple of the map's cells); its likelihood
    field's sigma is one such cell."""
    free_margin: float = 0.15
    """Metres: the robot may stand this close to known free space (it is never inside a wall)."""
    ambiguity_ratio: float = 0.95
    """A distinct peak scoring this fraction of the best makes the match ambiguous."""
    distinct_distance: float = 1.0
    """Metres: poses farther apart than this (or ``distinct_angle``) are distinct peaks."""
    distinct_angle: float = 0.35
    """Radians."""
    angular_step: float = 0.0
    """Radians between leaf headings; 0: half a cell of motion at the 95th percentile range."""
    min_points: int = 20
    """Fewer returns than this are too few to say anything."""
    search_min_score: float = 0.0
    """The least score on the search lattice's field worth following (at least ``min_score``):
    the bound matters for speed, since points that fit nowhere make the search visit every node
    that bounds above it. 0: ``min_score`` itself."""
    max_nodes: int = 50_000_000
    """Nodes the search may bound before it gives up (None): every query is bounded."""
    max_see_through: float = 1.0
    """Refuse a match when more than this fraction of its beams, cast from the points' frame
    origin, would have gone through a wall to reach their point: a wrong place (or another
    building) fits the points to some walls while its beams cross others. Only for points all
    seen from that origin (one scan, see SCAN_TUNING); 1: no check (a submap of several scans)."""
    see_through_margin: float = 0.2
    """Metres before a point where a wall is its own (not crossed)."""
    covariance_step: float = 0.5
    """Map cells between the covariance lattice's positions; its headings are the same fraction
    of the leaf heading step (whose turn moves a typical point half a search cell)."""
    covariance_steps: int = 3
    """Lattice steps each side of the optimum, on each of x, y and theta: 3 half-cell steps see
    the peak's own width (enough to weigh a match); more see a ridge along which it is unsure."""
    max_position_sd: float = math.inf
    """Metres: refuse a match whose position's largest standard deviation is above this."""
    max_heading_sd: float = math.inf
    """Radians: refuse a match whose heading's standard deviation is above this."""

    def __post_init__(self) -> None:
        for name in ("sigma", "search_resolution", "distinct_distance", "distinct_angle"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not 0 <= self.max_see_through <= 1:
            raise ValueError(f"max_see_through must lie in [0, 1], got {self.max_see_through}")
        if not 0 < self.ambiguity_ratio <= 1:
            raise ValueError(f"ambiguity_ratio must lie in (0, 1], got {self.ambiguity_ratio}")
        if min(self.free_margin, self.angular_step, self.see_through_margin) < 0:
            raise ValueError("free_margin, angular_step and see_through_margin must be >= 0")
        if not 0 <= self.search_min_score <= 1:
            raise ValueError(f"search_min_score must lie in [0, 1], got {self.search_min_score}")
        if self.max_nodes < 1:
            raise ValueError(f"max_nodes must be >= 1, got {self.max_nodes}")
        if not (self.covariance_step > 0 and self.covariance_steps >= 1):
            raise ValueError("covariance_step must be > 0 and covariance_steps >= 1")
        if not (self.max_position_sd > 0 and self.max_heading_sd > 0):
            raise ValueError("max_position_sd and max_heading_sd must be > 0")
        if self.min_points < 1:
            raise ValueError(f"min_points must be >= 1, got {self.min_points}")


def scan_points(
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
    laser_offset: tuple[float, float, float] | np.ndarray = (0.0, 0.0, 0.0),
    range_cap: float = math.inf,
) -> np.ndarray:
    """The returns of a scan as (N, 2) points in the robot's base frame.

    ``laser_offset`` is the laser's pose (x, y, theta) in the base frame; beams without a return
    within ``range_cap`` (see davinci.slam.raycast.beam_returns) are left out.
    """
    ranges = np.asarray(ranges, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64)
    if ranges.shape != angles.shape or ranges.ndim != 1:
        raise ValueError(f"ranges {ranges.shape} and angles {angles.shape} must be equal 1-D")
    keep = beam_returns(ranges, max_range, range_cap)
    x, y, theta = (float(value) for value in laser_offset)
    headings = theta + angles[keep]
    return np.column_stack(
        (x + ranges[keep] * np.cos(headings), y + ranges[keep] * np.sin(headings))
    )


def likelihood_field(occupied: np.ndarray, resolution: float, sigma: float) -> np.ndarray:
    """(H, W) exp(-d^2 / (2 sigma^2)), d the distance (m) from each cell to the nearest
    occupied one: Table 6.3's prob(dist, sigma_hit) scaled to 1 on an obstacle."""
    distance = ndimage.distance_transform_edt(~occupied, sampling=resolution)
    return np.exp(-0.5 * (distance / sigma) ** 2)


def block_any(mask: np.ndarray, factor: int) -> np.ndarray:
    """(ceil(H / factor), ceil(W / factor)): whether any cell of each factor^2 block is set."""
    if factor == 1:
        return mask
    height, width = (-(-size // factor) * factor for size in mask.shape)
    padded = np.zeros((height, width), bool)
    padded[: mask.shape[0], : mask.shape[1]] = mask
    return padded.reshape(height // factor, factor, width // factor, factor).any(axis=(1, 3))


SCAN_TOLERANCE = (0.10, math.radians(2.0))
"""Metres, radians: how close to the truth localization promises a pose to be (issue 12)."""
SCAN_TUNING = {
    "search_min_score": 0.8,
    "max_nodes": 2_000_000,
    "max_see_through": 0.3,
    "covariance_step": 1.0,
    "covariance_steps": 8,
    # chi2.ppf(0.95, 2) and norm.ppf(0.975) as scipy.stats computes them, without the second
    # of import time scipy.stats costs every process that imports registration.
    "max_position_sd": SCAN_TOLERANCE[0] / math.sqrt(2.0 * special.gammaincinv(1.0, 0.95)),
    "max_heading_sd": SCAN_TOLERANCE[1] / special.ndtri(0.975),
}
"""Tuning for one laser scan, as localization uses it. Intel's right matches score 0.84-0.99 on
the search lattice (so 0.8 cuts the search of a scan that fits nowhere: Freiburg 079 scans on
Intel from 2.5-28 s to 0.4-1.3 s, within the budget of about a second), and their beams cross
walls for at most 25 % of them (glass, clutter, moved furniture), those of Freiburg scans placed
on Intel for more than 35 %. The covariance's lattice spans +-0.4 m (at 0.05 m cells) and +-8
leaf heading steps (about +-6 degrees), and a match is refused unless its 95 % confidence region
lies within SCAN_TOLERANCE: the position's ellipse (chi-square, 2 degrees of freedom) and the
heading's interval (1 degree of freedom)."""


class GlobalMatcher:
    """Finds where a scan fits an occupancy map, over the whole map and all headings if need be.

    Built once per map (the likelihood grids cost a fraction of a second); ``match`` is then
    thread-safe and reusable for any number of scans.
    """

    def __init__(self, occupancy: OccupancyMap, *, max_range: float = 30.0, **tuning) -> None:
        if not max_range > 0:
            raise ValueError(f"max_range must be > 0 m, got {max_range}")
        try:
            self.tuning = MatcherTuning(**tuning)
        except TypeError:
            known = ", ".join(f.name for f in fields(MatcherTuning))
            raise ValueError(
                f"unknown matcher tuning in {sorted(tuning)} (known: {known})"
            ) from None
        self.map = occupancy
        self.max_range = float(max_range)
        resolution = occupancy.resolution
        occupied = occupancy.data > OCCUPIED_PERCENT
        if not occupied.any():
            raise ValueError("the map has no occupied cells: nothing to match a scan against")
        self.occupied = occupied
        self.field = likelihood_field(occupied, resolution, self.tuning.sigma)
        free = (occupancy.data != UNKNOWN) & (occupancy.data < FREE_PERCENT)
        margin = round(self.tuning.free_margin / resolution)
        if margin:
            free = ndimage.binary_dilation(free, iterations=margin)
        # The search runs on a coarser lattice (Olson's multi-resolution idea): a search cell is
        # occupied, or standable, if any map cell in it is.
        self.factor = max(1, round(self.tuning.search_resolution / resolution))
        self.search_resolution = resolution * self.factor
        search_field = likelihood_field(
            block_any(occupied, self.factor), self.search_resolution, self.search_resolution
        )
        self.pad = LEVEL_RADII[-1] + 1
        padded = np.pad(np.rint(search_field * FULL).astype(np.uint8), self.pad)
        self.levels = np.stack(
            [
                padded if r == 0 else ndimage.maximum_filter(padded, size=2 * r + 1)
                for r in LEVEL_RADII
            ]
        )
        self.radius_level = np.searchsorted(np.array(LEVEL_RADII), np.arange(LEVEL_RADII[-1] + 1))
        standable = block_any(free, self.factor)
        self.standable = np.zeros((standable.shape[0] + 1, standable.shape[1] + 1), np.int64)
        self.standable[1:, 1:] = standable.cumsum(0).cumsum(1)

    def match(
        self,
        points: np.ndarray,
        hint: tuple[np.ndarray, float, float] | None = None,
        min_score: float = 0.6,
    ) -> Match | None:
        """The pose of the points' frame in the map, or None where ``locate`` refuses."""
        found = self.locate(points, hint, min_score)
        return found if isinstance(found, Match) else None

    def locate(
        self,
        points: np.ndarray,
        hint: tuple[np.ndarray, float, float] | None = None,
        min_score: float = 0.6,
    ) -> Match | Refusal:
        """The pose of the points' frame in the map, or a Refusal saying why not: no pose scores
        ``min_score``, the best is ambiguous (a distinct pose nearly as good, or a covariance
        above max_position_sd / max_heading_sd) or, past max_see_through, its beams cross walls.

        ``points``: (N, 2) in the robot's frame. ``hint``: (pose (3,), linear window m, angular
        window rad): search only within those of the pose; None: the whole map, every heading.
        """
        points = np.asarray(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all():
            raise ValueError(f"points must be finite (N, 2), got shape {points.shape}")
        if not 0 <= min_score <= 1:
            raise ValueError(f"min_score must lie in [0, 1], got {min_score}")
        norms = np.hypot(points[:, 0], points[:, 1])
        points = points[norms <= self.max_range]
        if len(points) < self.tuning.min_points:
            return Refusal(
                f"{len(points)} returns within {self.max_range:g} m, "
                f"fewer than the {self.tuning.min_points} needed"
            )
        space = self._search_space(points, hint)
        least = max(min_score, self.tuning.search_min_score)
        need = max(1, math.ceil(least * FULL * len(space.px)))
        best, leaf = _branch_and_bound(*self._kernel_args(space), need, _NO_EXCLUSION)
        if best == OUT_OF_BUDGET:
            return Refusal(f"the search bounded {self.tuning.max_nodes} poses without an answer")
        if best == NOT_FOUND:
            return Refusal(f"no pose puts {least:.0%} of the returns on the map's walls")
        exclusion = np.array(
            [
                *leaf,
                math.ceil(self.tuning.distinct_distance / self.search_resolution),
                math.ceil(self.tuning.distinct_angle / space.dtheta),
                space.circular,
            ],
            dtype=np.int64,
        )
        rival_need = max(need, math.ceil(self.tuning.ambiguity_ratio * best))
        rival, rival_leaf = _branch_and_bound(*self._kernel_args(space), rival_need, exclusion)
        if rival == OUT_OF_BUDGET:
            return Refusal("the search ran out of budget before it could rule out a rival pose")
        if rival != NOT_FOUND:
            apart = math.hypot(*(rival_leaf[:2] - leaf[:2])) * self.search_resolution
            turn = _heading_gap(rival_leaf[2], leaf[2], space.n_theta, space.circular)
            return Refusal(
                f"ambiguous: a pose {apart:.1f} m and {math.degrees(turn * space.dtheta):.0f} deg "
                f"away fits {rival / best:.0%} as well (several places alike)"
            )
        # The leaf's pose in map cells (the search cell's centre), refined on the map's field.
        fine = points / self.map.resolution
        px, py = np.ascontiguousarray(fine[:, 0]), np.ascontiguousarray(fine[:, 1])
        grid_pose = np.array(
            [
                (leaf[0] + 0.5) * self.factor,
                (leaf[1] + 0.5) * self.factor,
                space.theta_lo + leaf[2] * space.dtheta,
            ]
        )
        grid_pose = _refine(self.field, px, py, grid_pose, 0.5 * self.factor, space.dtheta)
        score = _mean_field(self.field, px, py, grid_pose)
        if score < min_score:
            return Refusal(f"the best pose scores {score:.2f}, below {min_score:.2f}")
        margin = self.tuning.see_through_margin / self.map.resolution
        crossing = _see_through(self.occupied, px, py, grid_pose, margin)
        if crossing > self.tuning.max_see_through:
            return Refusal(
                f"at the best pose {crossing:.0%} of the beams cross walls "
                f"(more than {self.tuning.max_see_through:.0%}): not this building or place"
            )
        step = self.tuning.covariance_step
        covariance = _surface_covariance(
            self.field,
            px,
            py,
            grid_pose,
            np.array([step, step, step * space.dtheta]),
            self.tuning.covariance_steps,
        )
        match = Match(self._map_pose(grid_pose), score, self._map_covariance(covariance))
        return self._judged(match)

    def _judged(self, match: Match) -> Match | Refusal:
        """The match, or its Refusal when its covariance is above the tuning's limits."""
        position_sd, along = match.position_sd()
        if position_sd > self.tuning.max_position_sd:
            return Refusal(
                f"ambiguous: position standard deviation {position_sd:.3f} m along "
                f"({along[0]:.2f}, {along[1]:.2f}), above {self.tuning.max_position_sd:.3f} m",
                match,
            )
        if match.heading_sd() > self.tuning.max_heading_sd:
            return Refusal(
                f"ambiguous: heading standard deviation {math.degrees(match.heading_sd()):.2f} "
                f"deg, above {math.degrees(self.tuning.max_heading_sd):.2f} deg",
                match,
            )
        return match

    # ---- frames: the search runs in the grid's frame, in search cells ---------------------------

    def _search_space(self, points: np.ndarray, hint) -> _SearchSpace:
        cells = points / self.search_resolution
        # One point per search cell (a voxel filter, as cartographer's): dense near walls would
        # otherwise weigh most and cost most.
        _, first = np.unique(np.floor(cells).astype(np.int64), axis=0, return_index=True)
        cells = cells[np.sort(first)]
        norms = np.hypot(cells[:, 0], cells[:, 1])
        # Near points first: their bounds are the tight ones, so a node is cut after fewer points.
        order = np.argsort(norms, kind="stable")
        cells, norms = cells[order], norms[order]
        typical = max(float(np.percentile(norms, 95)), 1.0)
        dtheta = self.tuning.angular_step or 1.0 / typical
        height, width = self.standable.shape[0] - 1, self.standable.shape[1] - 1
        if hint is None:
            n_theta = math.ceil(2 * math.pi / dtheta)
            dtheta, theta_lo, circular = 2 * math.pi / n_theta, -math.pi, 1
            box = (0, width - 1, 0, height - 1)
        else:
            pose, linear, angular = hint
            if not (linear >= 0 and angular >= 0):
                raise ValueError(f"hint windows must be >= 0, got {linear} m, {angular} rad")
            pose = np.asarray(pose, dtype=np.float64).reshape(3)
            column, row = self.map.world_to_grid(pose[None, :2])[0] / self.factor - 0.5
            reach = math.ceil(linear / self.search_resolution)
            box = (
                max(0, round(column) - reach),
                min(width - 1, round(column) + reach),
                max(0, round(row) - reach),
                min(height - 1, round(row) + reach),
            )
            if angular >= math.pi:
                n_theta = math.ceil(2 * math.pi / dtheta)
                dtheta, theta_lo, circular = 2 * math.pi / n_theta, -math.pi, 1
            else:
                half = math.ceil(angular / dtheta)
                n_theta, circular = 2 * half + 1, 0
                theta_lo = pose[2] - self.map.origin[2] - half * dtheta
        return _SearchSpace(
            np.ascontiguousarray(cells[:, 0]),
            np.ascontiguousarray(cells[:, 1]),
            norms,
            float(dtheta),
            float(theta_lo),
            int(n_theta),
            circular,
            box,
        )

    def _kernel_args(self, space: _SearchSpace) -> tuple:
        return (
            self.levels,
            self.radius_level,
            self.standable,
            self.pad,
            space.px,
            space.py,
            space.norms,
            space.theta_lo,
            space.dtheta,
            space.n_theta,
            np.array(space.box, dtype=np.int64),
            self.tuning.max_nodes,
        )

    def _map_pose(self, grid_pose: np.ndarray) -> np.ndarray:
        x, y = self.map.grid_to_world(grid_pose[None, :2])[0]
        theta = grid_pose[2] + self.map.origin[2]
        return np.array([x, y, math.atan2(math.sin(theta), math.cos(theta))])

    def _map_covariance(self, grid_covariance: np.ndarray) -> np.ndarray:
        yaw, resolution = self.map.origin[2], self.map.resolution
        rotation = np.eye(3)
        rotation[:2, :2] = resolution * np.array(
            [[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]]
        )
        return rotation @ grid_covariance @ rotation.T


@dataclass(frozen=True)
class _SearchSpace:
    """Points in search cells and the lattice of leaf poses (grid frame): cells x headings."""

    px: np.ndarray
    py: np.ndarray
    norms: np.ndarray
    dtheta: float
    theta_lo: float
    n_theta: int
    circular: int
    """1 when the headings go all the way round (angular distances wrap)."""
    box: tuple[int, int, int, int]
    """Robot cells column0, column1, row0, row1 (inclusive)."""


_NO_EXCLUSION = np.array([0, 0, 0, -1, -1, 0], dtype=np.int64)
"""(column, row, heading, cell radius, heading radius, circular): radius -1 excludes nothing."""


@njit(cache=True)
def _node_sum(levels, radius_level, pad, px, py, norms, theta, cx, cy, reach, beta, need):
    """Upper bound (fixed point, summed over points) of the score of every pose within
    ``reach`` cells (Chebyshev) of (cx, cy) and ``beta`` of ``theta``; -1 once it cannot reach
    ``need``. With reach = beta = 0 it is the exact score of that pose."""
    cos, sin = math.cos(theta), math.sin(theta)
    height, width = levels.shape[1], levels.shape[2]
    largest = radius_level.shape[0] - 1
    count = px.shape[0]
    total = 0
    for i in range(count):
        radius = math.ceil(reach + norms[i] * beta - 1e-9)
        if radius > largest:
            total += FULL
        else:
            column = math.floor(cos * px[i] - sin * py[i] + cx) + pad
            row = math.floor(sin * px[i] + cos * py[i] + cy) + pad
            if 0 <= row < height and 0 <= column < width:
                total += levels[radius_level[radius], row, column]
        if total + FULL * (count - 1 - i) < need:
            return -1
    return total


@njit(cache=True)
def _standable_count(standable, x0, x1, y0, y1):
    return (
        standable[y1 + 1, x1 + 1]
        - standable[y0, x1 + 1]
        - standable[y1 + 1, x0]
        + standable[y0, x0]
    )


@njit(cache=True)
def _heading_gap(a, b, n_theta, circular):
    gap = abs(a - b)
    return min(gap, n_theta - gap) if circular else gap


@njit(cache=True)
def _excluded(node, exclusion, n_theta):
    """Whether every pose of the node lies within the exclusion zone around the best leaf."""
    if exclusion[3] < 0:
        return False
    column, row, heading, cells, headings, circular = exclusion
    if node[0] < column - cells or node[1] > column + cells:
        return False
    if node[2] < row - cells or node[3] > row + cells:
        return False
    if node[5] - node[4] > 2 * headings:
        return False
    return (
        _heading_gap(node[4], heading, n_theta, circular) <= headings
        and _heading_gap(node[5], heading, n_theta, circular) <= headings
    )


@njit(cache=True)
def _heap_push(keys, items, size, key, item):
    """Push onto the max-heap keys[:size] (items alongside); returns the new size."""
    position = size
    while position > 0:
        parent = (position - 1) // 2
        if keys[parent] >= key:
            break
        keys[position], items[position] = keys[parent], items[parent]
        position = parent
    keys[position], items[position] = key, item
    return size + 1


@njit(cache=True)
def _heap_pop(keys, items, size):
    """Remove the top of the max-heap keys[:size]; returns (key, item, new size)."""
    key, item = keys[0], items[0]
    size -= 1
    last_key, last_item = keys[size], items[size]
    position = 0
    while True:
        child = 2 * position + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] > keys[child]:
            child += 1
        if keys[child] <= last_key:
            break
        keys[position], items[position] = keys[child], items[child]
        position = child
    keys[position], items[position] = last_key, last_item
    return key, item, size


@njit(cache=True)
def _branch_and_bound(
    levels,
    radius_level,
    standable,
    pad,
    px,
    py,
    norms,
    theta_lo,
    dtheta,
    n_theta,
    box,
    max_nodes,
    need,
    exclusion,
):
    """Best-first branch and bound over nodes (column0, column1, row0, row1, heading0,
    heading1), inclusive ranges: the node of highest bound is expanded next, so the first leaf
    taken off the queue is the best one (its exact score is at least every other bound).
    Returns (its fixed-point score, (column, row, heading)) if it scores at least ``need``
    outside the exclusion zone, else (NOT_FOUND, ...), or (OUT_OF_BUDGET, ...) once
    ``max_nodes`` nodes were bounded."""
    farthest = norms.max()
    capacity = 1 << 16
    nodes = np.empty((capacity, 6), np.int64)
    keys = np.empty(capacity, np.int64)
    items = np.empty(capacity, np.int64)
    free = np.empty(capacity, np.int64)  # node slots to reuse
    free_count = 0
    used = 1
    nodes[0] = (box[0], box[1], box[2], box[3], 0, n_theta - 1)
    size = _heap_push(keys, items, 0, FULL * px.shape[0] * DEPTHS, 0)
    children = np.empty((4, 6), np.int64)
    leaf = np.array([-1, -1, -1], np.int64)
    bounded = 0
    while size > 0:
        key, slot, size = _heap_pop(keys, items, size)
        node = nodes[slot].copy()
        free[free_count] = slot
        free_count += 1
        if key // DEPTHS < need:
            break
        if node[0] == node[1] and node[2] == node[3] and node[4] == node[5]:
            leaf[:] = (node[0], node[2], node[4])
            return key // DEPTHS, leaf
        half_xy = max(node[1] - node[0], node[3] - node[2]) / 2.0
        half_theta = (node[5] - node[4]) * dtheta / 2.0
        count = 0
        if node[5] > node[4] and (half_theta * farthest >= half_xy or half_xy == 0):
            middle = (node[4] + node[5]) // 2
            children[0] = node
            children[0, 5] = middle
            children[1] = node
            children[1, 4] = middle + 1
            count = 2
        else:
            mx, my = (node[0] + node[1]) // 2, (node[2] + node[3]) // 2
            for xs in ((node[0], mx), (mx + 1, node[1])):
                if xs[0] > xs[1]:
                    continue
                for ys in ((node[2], my), (my + 1, node[3])):
                    if ys[0] > ys[1]:
                        continue
                    children[count] = (xs[0], xs[1], ys[0], ys[1], node[4], node[5])
                    count += 1
        for c in range(count):
            child = children[c]
            if _standable_count(standable, child[0], child[1], child[2], child[3]) == 0:
                continue
            if _excluded(child, exclusion, n_theta):
                continue
            bounded += 1
            if bounded > max_nodes:
                return OUT_OF_BUDGET, leaf
            width = max(child[1] - child[0], child[3] - child[2])
            bound = _node_sum(
                levels,
                radius_level,
                pad,
                px,
                py,
                norms,
                theta_lo + (child[4] + child[5]) / 2.0 * dtheta,
                (child[0] + child[1]) / 2.0 + 0.5,
                (child[2] + child[3]) / 2.0 + 0.5,
                width / 2.0,
                (child[5] - child[4]) * dtheta / 2.0,
                need,
            )
            if bound < need:
                continue
            if free_count > 0:
                free_count -= 1
                slot = free[free_count]
            else:
                if used == capacity:
                    capacity *= 2
                    nodes = _grown(nodes, capacity)
                    keys, items, free = (
                        _grown(keys, capacity),
                        _grown(items, capacity),
                        _grown(free, capacity),
                    )
                slot = used
                used += 1
            nodes[slot] = child
            # Equal bounds: the smaller node first, so that leaves are reached sooner.
            smallness = DEPTHS - 1 - min(DEPTHS - 1, width + child[5] - child[4])
            size = _heap_push(keys, items, size, bound * DEPTHS + smallness, slot)
    return NOT_FOUND, leaf


@njit(cache=True)
def _grown(array, capacity):
    out = np.empty((capacity,) + array.shape[1:], array.dtype)  # noqa: RUF005 (numba: no *)
    out[: array.shape[0]] = array
    return out


@njit(cache=True)
def _bilinear(field, x, y):
    """The field at continuous grid coordinates (cell centres at +0.5), 0 outside the map."""
    fx, fy = x - 0.5, y - 0.5
    x0, y0 = math.floor(fx), math.floor(fy)
    tx, ty = fx - x0, fy - y0
    height, width = field.shape
    value = 0.0
    for dy, wy in ((0, 1.0 - ty), (1, ty)):
        for dx, wx in ((0, 1.0 - tx), (1, tx)):
            row, column = y0 + dy, x0 + dx
            if 0 <= row < height and 0 <= column < width:
                value += wy * wx * field[row, column]
    return value


@njit(cache=True)
def _mean_field(field, px, py, pose):
    cos, sin = math.cos(pose[2]), math.sin(pose[2])
    total = 0.0
    for i in range(px.shape[0]):
        total += _bilinear(
            field, cos * px[i] - sin * py[i] + pose[0], sin * px[i] + cos * py[i] + pose[1]
        )
    return total / px.shape[0]


@njit(cache=True)
def _see_through(occupied, px, py, pose, margin):
    """Fraction of the beams from the pose to its points that cross an occupied cell more than
    ``margin`` cells before their point (walked in half-cell steps)."""
    cos, sin = math.cos(pose[2]), math.sin(pose[2])
    height, width = occupied.shape
    crossing = 0
    for i in range(px.shape[0]):
        dx, dy = cos * px[i] - sin * py[i], sin * px[i] + cos * py[i]
        length = math.hypot(dx, dy)
        for k in range(1, int(2.0 * (length - margin))):
            t = 0.5 * k / length
            row, column = math.floor(pose[1] + t * dy), math.floor(pose[0] + t * dx)
            if 0 <= row < height and 0 <= column < width and occupied[row, column]:
                crossing += 1
                break
    return crossing / px.shape[0]


@njit(cache=True)
def _refine(field, px, py, pose, step, dtheta):
    """Hill climbing from the best leaf (GMapping's matcher): try a step each way along x, y and
    theta, take the best, halve the steps when none improves, until they are tiny."""
    pose = pose.copy()
    steps = np.array([step, step, dtheta])
    best = _mean_field(field, px, py, pose)
    for _ in range(64):
        moved = False
        trial = pose.copy()
        for axis in range(3):
            for sign in (-1.0, 1.0):
                trial[:] = pose
                trial[axis] += sign * steps[axis]
                score = _mean_field(field, px, py, trial)
                if score > best:
                    best, candidate, moved = score, trial.copy(), True
        if moved:
            pose = candidate
        else:
            steps /= 2.0
            if steps[0] < 0.01:
                break
    return pose


@njit(cache=True)
def _surface_covariance(field, px, py, pose, steps, reach):
    """Covariance of the pose (grid frame: cells, rad) from the likelihood on a lattice of
    ``2 reach + 1`` poses along each of x, y, theta, ``steps`` (3,) apart, around it (Olson 2009,
    eq. 15-17): each pose weighted by prod(z_hit L + z_random) over the points (Table 6.3),
    normalised by the best; a lattice step's quantisation variance added."""
    size = (2 * reach + 1) ** 3
    samples = np.empty((size, 3))
    log_weights = np.empty(size)
    trial = np.empty(3)
    k = 0
    for i in range(-reach, reach + 1):
        for j in range(-reach, reach + 1):
            for m in range(-reach, reach + 1):
                trial[0] = pose[0] + i * steps[0]
                trial[1] = pose[1] + j * steps[1]
                trial[2] = pose[2] + m * steps[2]
                cos, sin = math.cos(trial[2]), math.sin(trial[2])
                log_likelihood = 0.0
                for p in range(px.shape[0]):
                    value = _bilinear(
                        field,
                        cos * px[p] - sin * py[p] + trial[0],
                        sin * px[p] + cos * py[p] + trial[1],
                    )
                    log_likelihood += math.log(Z_HIT * value + Z_RANDOM)
                samples[k] = (i * steps[0], j * steps[1], m * steps[2])
                log_weights[k] = log_likelihood
                k += 1
    weights = np.exp(log_weights - log_weights.max())
    total = weights.sum()
    mean = (samples * weights[:, None]).sum(axis=0) / total
    centred = samples - mean
    covariance = (centred * weights[:, None]).T @ centred / total
    for axis in range(3):
        covariance[axis, axis] += steps[axis] ** 2 / 12.0
    return covariance
