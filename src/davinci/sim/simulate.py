"""A robot driving a closed route through a world: laser scans, drifting odometry, ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np
from tqdm import tqdm

from davinci.io.stream import Scan, ScanStream, normalize_angle
from davinci.sim.laser import BeamNoise, sample_beam_model
from davinci.sim.odometry import OdometryErrors, sample_odometry
from davinci.sim.raycast import cast_rays
from davinci.sim.route import Route, plan_route
from davinci.sim.world import World
from davinci.sim.worlds import get_world

ROBOT_RADIUS = 0.25
"""Metres; a route that comes closer than this to a wall would drive the robot into it."""

_RAYCAST_CHUNK = 32
"""Scans ray-cast at once: large enough to amortise numpy overhead, small enough for the cache."""


@dataclass(frozen=True)
class SimulationParams:
    """Everything about a simulated run except the world and the seed (defaults: Intel-like)."""

    speed: float = 0.5
    """m/s on the straight legs."""
    max_turn_rate: float = 0.5
    """rad/s at most on the rounded corners (the robot slows down to keep it)."""
    laps: int = 1
    start_fraction: float = 0.0
    """Where on the lap the robot starts, as a fraction of its length (team runs: robots that
    start at different places of one building)."""
    route_fraction: float = 1.0
    """How much of the ``laps`` the robot drives before it stops (in (0, 1])."""
    reverse: bool = False
    """Drive the route the other way round."""
    scan_period: float = 0.4
    """Seconds between laser scans."""
    odometry_period: float = 0.05
    """Seconds between wheel-encoder updates (the step the odometry noise applies to)."""
    max_range: float = 30.0
    beams: int = 180
    angle_min: float = -math.pi / 2
    angle_increment: float = math.pi / 180
    laser_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Pose x, y, theta of the laser in base_link."""
    drift: float = 1.0
    """Factor on the systematic odometry errors: 0 for unbiased odometry, larger for more drift."""
    odometry_noise: float = 1.0
    """Factor on the random odometry noise (alpha1..alpha4): 0 for none."""
    odometry: OdometryErrors = field(default_factory=OdometryErrors)
    beam_noise: BeamNoise = field(default_factory=BeamNoise)
    start_time: float = 1_700_000_000.0
    """Absolute stamp in seconds of the first scan."""

    def __post_init__(self) -> None:
        positive = ("speed", "max_turn_rate", "scan_period", "odometry_period", "max_range")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"simulation parameter {name} must be > 0, got {getattr(self, name)}"
                )
        if min(self.scan_period, self.odometry_period) < 1e-3:
            raise ValueError(
                "simulation parameters scan_period and odometry_period must be >= 1 ms"
            )
        if not 0.0 <= self.start_fraction < 1.0:
            raise ValueError(
                f"simulation parameter start_fraction must lie in [0, 1), got {self.start_fraction}"
            )
        if not 0.0 < self.route_fraction <= 1.0:
            raise ValueError(
                f"simulation parameter route_fraction must lie in (0, 1], got {self.route_fraction}"
            )
        if self.laps < 1 or self.beams < 1:
            raise ValueError(f"simulation parameters laps and beams must be >= 1, got {self}")
        for name in ("drift", "odometry_noise"):
            if getattr(self, name) < 0:
                raise ValueError(
                    f"simulation parameter {name} must be >= 0, got {getattr(self, name)}"
                )

    def beam_angles(self) -> np.ndarray:
        """(beams,) beam directions in the laser frame."""
        return self.angle_min + self.angle_increment * np.arange(self.beams)

    def scaled_odometry_errors(self) -> OdometryErrors:
        """``odometry`` with the systematic errors scaled by ``drift``, the random by
        ``odometry_noise``."""
        errors, noise = self.odometry, self.odometry_noise
        return replace(
            errors,
            scale_error=errors.scale_error * self.drift,
            turn_scale_error=errors.turn_scale_error * self.drift,
            heading_drift=errors.heading_drift * self.drift,
            alpha1=errors.alpha1 * noise,
            alpha2=errors.alpha2 * noise,
            alpha3=errors.alpha3 * noise,
            alpha4=errors.alpha4 * noise,
        )


@dataclass(frozen=True)
class Simulation:
    """A simulated run: what the robot recorded and where it really was."""

    stream: ScanStream
    truth: np.ndarray
    """(N, 4) ``stamp, x, y, theta``: the true base_link pose at each scan's stamp (world frame,
    which is also the odom frame at the first scan: odometry starts at the true start pose)."""
    world: World
    seed: int
    params: SimulationParams


def simulate(
    world: str | World,
    seed: int,
    *,
    robot: str = "robot1",
    progress: bool = False,
    **params: object,
) -> Simulation:
    """Drive a robot round ``world`` (a name from :data:`davinci.sim.worlds.WORLDS` or a World).

    ``params`` are :class:`SimulationParams` fields. The same world, seed and params give the same
    simulation bit for bit. ``robot`` names the robot in the stream; ``progress`` shows a progress
    bar while the scans are ray-cast.
    """
    known = {f.name for f in fields(SimulationParams)}
    unknown = sorted(set(params) - known)
    if unknown:
        raise TypeError(f"unknown simulation parameters {unknown}; known: {sorted(known)}")
    config = SimulationParams(**params)  # type: ignore[arg-type]
    world = get_world(world) if isinstance(world, str) else world
    odometry_rng, laser_rng = (
        np.random.default_rng(child) for child in np.random.SeedSequence(seed).spawn(2)
    )

    route = plan_route(world, config.speed, config.max_turn_rate, config.laps)
    # Integer microseconds keep the encoder and scan clocks exact, so scans fall on encoder ticks.
    end_us = round(config.route_fraction * route.duration * 1e6)
    scan_us = np.arange(0, end_us + 1, round(config.scan_period * 1e6))
    tick_us = np.union1d(np.arange(0, end_us + 1, round(config.odometry_period * 1e6)), scan_us)
    true_ticks = _driven_poses(route, tick_us / 1e6, config)
    odometry = sample_odometry(true_ticks, config.scaled_odometry_errors(), odometry_rng)
    at_scan = np.searchsorted(tick_us, scan_us)
    truth_poses, odom_poses = true_ticks[at_scan], odometry[at_scan]
    _check_clearance(world, truth_poses)

    laser_poses = _compose(truth_poses, np.asarray(config.laser_offset, dtype=np.float64))
    angles = config.beam_angles()
    true_ranges = np.empty((len(scan_us), config.beams))
    for begin in tqdm(
        range(0, len(scan_us), _RAYCAST_CHUNK),
        desc="ray casting",
        unit="chunk",
        disable=not progress,
    ):
        chunk = slice(begin, begin + _RAYCAST_CHUNK)
        true_ranges[chunk] = cast_rays(laser_poses[chunk], angles, world.walls, config.max_range)
    ranges = sample_beam_model(true_ranges, config.max_range, config.beam_noise, laser_rng, angles)

    stamps = config.start_time + scan_us / 1e6
    scans = [Scan(float(stamp), ranges[i], angles, odom_poses[i]) for i, stamp in enumerate(stamps)]
    stream = ScanStream(
        source=f"simulated {world.name} world, seed {seed}",
        max_range=config.max_range,
        laser_offset=np.asarray(config.laser_offset, dtype=np.float64),
        scans=scans,
        robot=robot,
    )
    truth = np.column_stack([stamps, truth_poses])
    return Simulation(stream, truth, world, seed, config)


def _driven_poses(route: Route, times: np.ndarray, config: SimulationParams) -> np.ndarray:
    """Poses at ``times`` from the start: the route entered at ``start_fraction`` of a lap and
    driven forwards or, ``reverse``, backwards (facing the other way). A lap ends where it began,
    so the route wraps round seamlessly."""
    start = config.start_fraction * route.duration / config.laps
    along = (start - times if config.reverse else start + times) % route.duration
    poses = route.poses_at(along)
    if config.reverse:
        poses[:, 2] = normalize_angle(poses[:, 2] + math.pi)
    return poses


def _check_clearance(world: World, poses: np.ndarray) -> None:
    clearance = world.clearance(poses[:, :2])
    worst = int(np.argmin(clearance))
    if clearance[worst] < ROBOT_RADIUS:
        x, y = poses[worst, :2]
        raise ValueError(
            f"world {world.name}: the route passes {clearance[worst]:.2f} m from a wall at "
            f"({x:.2f}, {y:.2f}); the robot needs {ROBOT_RADIUS} m"
        )


def _compose(poses: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """(P, 3) poses ``poses (+) offset`` (the offset given in each pose's frame)."""
    cos, sin = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    return np.column_stack(
        [
            poses[:, 0] + cos * offset[0] - sin * offset[1],
            poses[:, 1] + sin * offset[0] + cos * offset[1],
            normalize_angle(poses[:, 2] + offset[2]),
        ]
    )
