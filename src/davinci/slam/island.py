"""An island of particles and one FastSLAM step over it (Probabilistic Robotics Table 13.4).

FastSLAM with occupancy grids: for every particle, sample a pose (motion model, or the
scan-matched proposal), weight it by the measurement model on its own map, update its map;
then resample (here adaptively, when N_eff falls below a threshold, with low variance).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass, field

import numpy as np

from davinci.io import Scan
from davinci.slam.config import SlamConfig
from davinci.slam.correlation import map_correlation
from davinci.slam.grid import TILE, GridGeometry, to_fixed_log_odds
from davinci.slam.likelihood_field import usable_beams
from davinci.slam.motion import (
    motion_prior_weights,
    odometry_deltas,
    sample_motion_model_odometry,
    wrap_angle,
)
from davinci.slam.occupancy import ScanUpdate, integrate_scans_with, tiles_a_beam_crosses
from davinci.slam.odometry_calibration import OdometryCalibration, particle_increments
from davinci.slam.paths import ParticlePaths
from davinci.slam.raycast import laser_poses_of, ray_buffer, scan_extent
from davinci.slam.resampling import (
    copy_plan,
    effective_sample_size,
    low_variance_resample,
    normalized_weights,
)
from davinci.slam.scan_matcher import match_particles, weigh_particles
from davinci.slam.tiles import ParticleMaps, table_shape

_thread_pools: dict[tuple[int, int], ThreadPoolExecutor] = {}


def _thread_pool(threads: int) -> ThreadPoolExecutor:
    """This process's pool of ``threads`` threads (a forked child makes its own)."""
    key = (os.getpid(), threads)
    if key not in _thread_pools:
        _thread_pools[key] = ThreadPoolExecutor(threads, thread_name_prefix="island")
    return _thread_pools[key]


CORRELATION_FLOOR = 1e-6
"""max(rho, 0) of eq. 6.37, floored so that one bad scan does not make a weight exactly zero."""


@dataclass
class Island:
    """The particles one map task owns: poses, weights, maps and the paths that led to them."""

    poses: np.ndarray
    """(K, 3) current pose of each particle."""
    log_weights: np.ndarray
    """(K,) log importance weights since the last resampling."""
    accumulated: np.ndarray
    """(K,) summed log-likelihood along each particle's path: what the reducer ranks by."""
    maps: ParticleMaps | None
    """The K particles' maps on ``geometry``, sharing tiles; None until the first scan is mapped."""
    geometry: GridGeometry | None
    """None until the first scan is mapped."""
    trajectories: ParticlePaths
    """Each particle's path: its pose at every scan processed so far."""
    last_odom: np.ndarray | None = None
    calibration: OdometryCalibration = field(default_factory=OdometryCalibration.uncalibrated)
    """What the island has learnt of its robot's systematic odometry error."""
    neff_history: list[float] = field(default_factory=list)
    resample_count: int = 0

    @classmethod
    def starting_at(cls, pose: np.ndarray, count: int) -> Island:
        return cls(
            poses=np.tile(np.asarray(pose, dtype=np.float64), (count, 1)),
            log_weights=np.zeros(count),
            accumulated=np.zeros(count),
            maps=None,
            geometry=None,
            trajectories=ParticlePaths(np.zeros((count, 0, 3))),
        )

    def __len__(self) -> int:
        return len(self.poses)


class IslandFilter:
    """Runs the FastSLAM step for one island over successive scans of one stream."""

    def __init__(
        self,
        island: Island,
        config: SlamConfig,
        max_range: float,
        laser_offset: np.ndarray,
        rng: np.random.Generator,
        threads: int = 1,
    ) -> None:
        """``threads`` share the scan matching, weighing and map updates of the particles (numba
        kernels that release the GIL); the result does not depend on how many there are."""
        if threads < 1:
            raise ValueError(f"threads must be >= 1, got {threads}")
        self.threads = threads
        self.island = island
        self.config = config
        self.max_range = max_range
        self.laser_offset = np.asarray(laser_offset, dtype=np.float64)
        self.rng = rng
        self.cells = ray_buffer(config.range_cap, config.resolution)
        self.beam_tiles = tiles_a_beam_crosses(
            max(config.range_cap, config.no_return_range), config.resolution
        )
        self.hit = to_fixed_log_odds(config.log_odds_hit)
        self.miss = to_fixed_log_odds(config.log_odds_miss)
        self.limit = to_fixed_log_odds(config.log_odds_limit)
        self.obstacle = to_fixed_log_odds(config.obstacle_log_odds)
        self.match_params = np.array(
            [
                config.kernel_size,
                0,  # occupied: log-odds above 0, i.e. p > 0.5
                config.match_sigma,
                config.likelihood_sigma,
                config.null_log_likelihood,
            ]
        )
        self.steps = np.array([config.linear_step, config.angular_step])
        self.weight_gain = 1.0 / (config.observation_gain * config.particles)

    def process(self, scan: Scan) -> None:
        """One FastSLAM step with ``scan``; its poses are appended to the particles' paths."""
        island = self.island
        if island.geometry is None:
            self.start_maps(scan)
        else:
            odometry = odometry_deltas(island.last_odom, scan.odom_pose)
            before = island.poses
            applied, island.poses = self.sample_motion(odometry, self.rng)
            sampled = island.poses.copy()
            log_likelihoods = self._propose_and_weigh(scan, applied)
            island.log_weights += log_likelihoods
            island.accumulated += log_likelihoods
            if self.calibrating:
                self._calibrate(odometry, applied, before, sampled)
        island.last_odom = np.asarray(scan.odom_pose, dtype=np.float64)
        self.update_maps(scan)
        island.trajectories.append(island.poses)
        if self.config.mode == "rbpf":
            self._resample_if_degenerate()

    @property
    def calibrating(self) -> bool:
        """Whether odometry is calibrated: it takes a scan matcher to tell the true motion."""
        config = self.config
        return config.odometry_calibration and config.mode == "rbpf" and config.scan_matching

    def sample_motion(
        self, odometry: tuple[float, float, float], rng: np.random.Generator
    ) -> tuple[tuple[float, float, float], np.ndarray]:
        """(the odometry deltas as the motion model applies them, calibrated if the island
        calibrates; the particles' poses drawn from it, Table 5.6)."""
        island = self.island
        applied = island.calibration.corrected(odometry) if self.calibrating else odometry
        return applied, sample_motion_model_odometry(applied, island.poses, self.motion_alphas, rng)

    @property
    def motion_alphas(self) -> tuple[float, float, float, float]:
        """The motion model's noise: the configured alphas, or those fitted so far."""
        if self.calibrating and self.config.fit_motion_noise:
            return self.island.calibration.noise.alphas(self.config.alphas)
        return self.config.alphas

    def motion_prior(self, applied: tuple[float, float, float]) -> np.ndarray:
        """The scan matcher's motion prior weights for a step sampled with the ``applied``
        odometry deltas (motion.motion_prior_weights)."""
        return motion_prior_weights(applied, self.motion_alphas, self.config.motion_prior_gain)

    def _calibrate(
        self,
        odometry: tuple[float, float, float],
        applied: tuple[float, float, float],
        before: np.ndarray,
        sampled: np.ndarray,
    ) -> None:
        """Fold this step's motion samples and matched poses into the island's odometry
        calibration (davinci.slam.odometry_calibration)."""
        island = self.island
        island.calibration.observe(
            odometry,
            particle_increments(before, sampled, applied),
            particle_increments(before, island.poses, applied),
            self.config.alphas,
        )

    def start_maps(self, scan: Scan) -> None:
        """Lay the island's grid round its first scan (or ``config.size`` round its first pose)."""
        island, config = self.island, self.config
        if config.size is not None:
            width, height = config.size
            x, y = island.poses[0, :2]
            island.geometry = GridGeometry.centred(x, y, config.resolution, width, height)
        else:
            seed = GridGeometry(*island.poses[0, :2], config.resolution, 1, 1)
            island.geometry = seed.grown_to_cover(self._scan_extent(self._scan_update(scan))[2])
        island.maps = ParticleMaps.empty(len(island), island.geometry)

    def _propose_and_weigh(self, scan: Scan, applied: tuple[float, float, float]) -> np.ndarray:
        """Move the particles to their proposal poses (``applied``: the odometry deltas the
        motion model sampled them with); return the scan's log-likelihood for each."""
        config = self.config
        if config.mode == "faithful":
            return self._correlation_log_likelihoods(scan)
        hits, directions = usable_beams(
            scan.ranges, scan.angles, self.max_range, config.range_cap, 0
        )
        if config.scan_matching:
            log_likelihoods = self._match(scan, hits, directions, applied)
            if log_likelihoods is not None:
                return log_likelihoods
        return self._over_particles(weigh_particles, hits, directions, self.match_params)

    def _match(
        self,
        scan: Scan,
        hits: np.ndarray,
        directions: np.ndarray,
        applied: tuple[float, float, float],
    ) -> np.ndarray | None:
        """Move each particle to its scan-matched pose (the proposal's mode, its motion prior
        from the ``applied`` odometry deltas and the motion model's noise); a particle whose
        scan matches nothing (GMapping's minimumScore 0) keeps its motion sample. ``hits``,
        ``directions``: the scan's usable beams, all of them (usable_beams' skip 0). Returns
        the scan's log-likelihood at the poses left, which the matcher found on the way, or
        None where they are still to be weighed: the matcher scored fewer beams (beam_skip)
        or the poses were moved after it (the proposal's spread)."""
        island, config = self.island, self.config
        if config.beam_skip:
            hits, directions = usable_beams(
                scan.ranges, scan.angles, self.max_range, config.range_cap, config.beam_skip
            )
        matched, scores, log_likelihoods = self._over_particles(
            match_particles,
            hits,
            directions,
            self.match_params,
            self.steps,
            config.refinements,
            config.sparse_from,
            config.irls_halvings,
            config.irls_iterations,
            self.motion_prior(applied),
        )
        # match_particles leaves a particle that matched nothing at its motion sample.
        spread = config.proposal_sigma_xy > 0 or config.proposal_sigma_theta > 0
        if spread:
            sigmas = np.array([config.proposal_sigma_xy] * 2 + [config.proposal_sigma_theta])
            noise = self.rng.standard_normal(matched.shape) * sigmas
            accepted = scores > 0.0
            matched[accepted] += noise[accepted]
        island.poses = matched
        island.poses[:, 2] = wrap_angle(island.poses[:, 2])
        return None if config.beam_skip or spread else log_likelihoods

    def _parts(self) -> list[slice]:
        """The particles in ``threads`` contiguous slices (fewer if there are fewer particles)."""
        bounds = np.linspace(0, len(self.island), self.threads + 1).astype(int)
        return [slice(start, stop) for start, stop in itertools.pairwise(bounds) if stop > start]

    def _on_threads(self, run: Callable, *arguments: list) -> list:
        """``run(part, *the part's arguments)`` for each of the parts, one a thread (the first
        on this one, which would only wait otherwise); their outputs in the parts' order."""
        jobs = list(zip(self._parts(), *arguments, strict=True))
        others = [_thread_pool(self.threads - 1).submit(run, *job) for job in jobs[1:]]
        try:
            first = run(*jobs[0])
        finally:
            wait(others)  # none may still be writing when this returns, or raises
        return [first] + [other.result() for other in others]

    def _over_particles(self, kernel: Callable, *arguments: object):
        """``kernel(tables, tiles, lattice, poses, laser_offset, *arguments)`` for all particles,
        in ``threads`` runs over contiguous slices of them, with the outputs joined."""
        island = self.island
        tables, tiles, lattice = island.maps.tables, island.maps.tiles, self._lattice()
        outputs = self._on_threads(
            lambda part: kernel(
                tables[part], tiles, lattice, island.poses[part], self.laser_offset, *arguments
            )
        )
        if isinstance(outputs[0], tuple):
            return tuple(np.concatenate(parts) for parts in zip(*outputs, strict=True))
        return np.concatenate(outputs)

    def _lattice(self) -> np.ndarray:
        """(origin x, origin y, resolution, width, height) of the island's grid, as the numba
        kernels take it."""
        return np.array(self.island.geometry.to_list())

    def _correlation_log_likelihoods(self, scan: Scan) -> np.ndarray:
        island = self.island
        lattice = self._lattice()
        laser_poses = laser_poses_of(island.poses, self.laser_offset)
        rho = np.array(
            [
                map_correlation(
                    island.maps.tables[particle],
                    island.maps.tiles,
                    lattice,
                    laser_poses[particle],
                    scan.ranges,
                    scan.angles,
                    self.max_range,
                    self.config.range_cap,
                    self.cells,
                )
                for particle in range(len(island))
            ]
        )
        return np.log(np.maximum(rho, CORRELATION_FLOOR))

    def _scan_update(self, scan: Scan) -> ScanUpdate:
        config = self.config
        return ScanUpdate(
            scan.ranges,
            scan.angles,
            self.max_range,
            config.range_cap,
            config.no_return_range,
            self.obstacle,
            self.hit,
            self.miss,
            self.limit,
        )

    def _scan_extent(self, update: ScanUpdate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(laser poses (K, 3), the box each one's traced beams span (K, 4), the two corners
        (2, 2) of the box round the laser positions and hits, which the grid must cover:
        clearing beyond it is clipped); raycast.scan_extent."""
        laser_poses = laser_poses_of(self.island.poses, self.laser_offset)
        boxes, mapped = scan_extent(laser_poses, *update.beams)
        return laser_poses, boxes, mapped.reshape(2, 2)

    def update_maps(self, scan: Scan) -> None:
        """Integrate ``scan`` into every particle's map at its current pose (Table 9.1), growing
        the grid first if the scan reaches beyond it."""
        island, update = self.island, self._scan_update(scan)
        laser_poses, boxes, mapped = self._scan_extent(update)
        if self.config.size is None and not island.geometry.covers(mapped):
            grown = island.geometry.grown_to_cover(mapped)
            island.maps.regrown(island.geometry, grown)
            island.geometry = grown
        maps, lattice, parts = island.maps, self._lattice(), self._parts()
        writers = maps.writers(len(parts), self._tiles_in_reach(boxes), self.beam_tiles)
        self._on_threads(
            lambda part, writer: integrate_scans_with(
                maps, writer, part, lattice, laser_poses, update
            ),
            writers,
        )
        maps.settle(writers)

    def _tiles_in_reach(self, boxes: np.ndarray) -> int:
        """Bound on the tiles the particles' map updates can write: for each particle, those in
        the box round its laser and traced beams (``boxes`` (K, 4), min x, min y, max x, max
        y), one tile wider for good measure."""
        geometry = self.island.geometry
        tiles = geometry.cells_of(boxes.reshape(-1, 2)).reshape(-1, 2, 2) // TILE
        rows, columns = table_shape(geometry)
        low = np.maximum(tiles[:, 0] - 1, 0)
        high = np.minimum(tiles[:, 1] + 1, [columns - 1, rows - 1])
        return int(np.prod(np.maximum(high - low + 1, 0), axis=1).sum())

    def _resample_if_degenerate(self) -> None:
        island = self.island
        weights = normalized_weights(island.log_weights, self.weight_gain)
        neff = effective_sample_size(weights)
        island.neff_history.append(neff)
        if neff >= self.config.resample_threshold * len(island):
            return
        sources, targets = copy_plan(low_variance_resample(weights, self.rng))
        for source, target in zip(sources, targets, strict=True):
            for array in (island.poses, island.accumulated):
                array[target] = array[source]
            island.trajectories.copy(source, target)
            island.maps.copy_particle(source, target)
        island.log_weights[:] = 0.0
        island.resample_count += 1
