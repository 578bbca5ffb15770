"""FastSLAM decomposed as MapReduce: the same pure functions on every backend.

A run is P passes over the scan stream; pass p covers window p (consecutive scans). Each pass has
M map tasks; a map task owns an island of particles and runs the filter over the window with local
resampling (:func:`run_map_task`). One reduce (:func:`run_reduce`) gathers the islands, picks the
particle with the highest accumulated weight, and, if another pass follows, re-seeds the islands
from the global particle set (low-variance resampling over all islands).

Records (see :mod:`davinci.slam.records`):

- ``map_task``: meta ``config, pass_index, island_index, window [start, stop), scan_count``;
  arrays, for passes after the first: ``poses (K,3) accumulated (K,) tables (K,rows,columns)
  int32 tiles (N,16,16,4) int8 geometry (5,) trajectories (K,start,3) last_odom (3,)
  calibration (12,)`` (the maps as tile tables into the tiles they use, see davinci.slam.tiles;
  the island's odometry calibration, davinci.slam.odometry_calibration, which island i of the
  next pass continues).
- ``island``: meta as the task plus ``resample_count, neff_history, lineages`` ([scan, distinct
  ancestors of the island's particles there] at LINEAGE_FRACTIONS of the path),
  ``odometry_calibration [distance scale, turn scale, heading drift rad/m], filter_seconds,
  seconds_per_scan`` (davinci.slam.scan_clock); arrays
  ``poses log_weights accumulated geometry last_odom calibration`` for all K particles, and
  ``tables``, ``tiles`` and ``trajectories`` for all of them if another pass follows, else only
  for the island's best.
- ``reduction``: meta ``pass_index, final, best {island, particle, accumulated}, islands [stats]``;
  arrays ``trajectory (stop,3) map (H,W) int8 geometry (5,)`` of the best particle, and
  ``next_task_<i>`` (uint8 bytes of the next pass's map task records) unless final.

Each island's random numbers come from SeedSequence([seed, pass, island]), so a run gives the same
trajectory however many tasks run at once and wherever they run.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from davinci.io import ScanStream
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS, GridGeometry
from davinci.slam.island import Island, IslandFilter
from davinci.slam.odometry_calibration import OdometryCalibration
from davinci.slam.paths import ParticlePaths
from davinci.slam.records import decode_record, encode_record
from davinci.slam.resampling import low_variance_resample, normalized_weights
from davinci.slam.scan_clock import ScanClock
from davinci.slam.tiles import ParticleMaps, compact, concatenate, dense_cells, regrid_tables

Progress = Callable[[int], None]
"""Called with the number of scans just processed."""

RESEED_STREAM = 1_000_000
"""Island index used for the reducer's own random stream (re-seeding), apart from every island."""


def pass_windows(config: SlamConfig, scan_count: int) -> list[tuple[int, int]]:
    """[start, stop) scan index range of each pass: consecutive, as equal as possible."""
    passes = min(config.pass_count, scan_count)
    bounds = [round(p * scan_count / passes) for p in range(passes + 1)]
    return list(itertools.pairwise(bounds))


def island_rng(
    config: SlamConfig, pass_index: int, island_index: int, batch: int = 0
) -> np.random.Generator:
    """The island's random stream; a team's batches after the first each get their own."""
    entropy = [config.seed, pass_index, island_index] + ([batch] if batch else [])
    return np.random.default_rng(np.random.SeedSequence(entropy))


def _task_meta(
    config: SlamConfig, pass_index: int, island: int, scan_count: int, batch: int = 0
) -> dict[str, Any]:
    window = pass_windows(config, scan_count)[pass_index]
    return {
        "kind": "map_task",
        "config": config.to_dict(),
        "pass_index": pass_index,
        "island_index": island,
        "window": list(window),
        "scan_count": scan_count,
        "batch": batch,
    }


def plan_first_pass(config: SlamConfig, scan_count: int, batch: int = 0) -> list[bytes]:
    """The map task records of pass 0: every island starts empty at the first odometry pose.

    ``batch`` numbers the stream the tasks read, among a team's (0 for a single robot's run).
    """
    if scan_count == 0:
        raise ValueError("cannot build a map from a stream without scans")
    return [
        encode_record(_task_meta(config, 0, island, scan_count, batch))
        for island in range(config.island_count)
    ]


def _island_arrays(island: Island, keep: np.ndarray) -> dict[str, np.ndarray]:
    tables, tiles = island.maps.to_tiles(keep)
    return {
        "poses": island.poses,
        "log_weights": island.log_weights,
        "accumulated": island.accumulated,
        "geometry": np.array(island.geometry.to_list()),
        "last_odom": island.last_odom,
        "calibration": island.calibration.to_array(),
        "tables": tables,
        "tiles": tiles,
        "trajectories": island.trajectories.of(keep),
    }


def check_planned_stream(meta: dict[str, Any], scans: ScanStream) -> None:
    """Refuse a map task's stream unless it has as many scans as the task was planned for."""
    if len(scans) != meta["scan_count"]:
        raise ValueError(
            f"map task planned for {meta['scan_count']} scans, the stream has {len(scans)}"
        )


def run_map_task(
    record: bytes, scans: ScanStream, progress: Progress | None = None, threads: int = 1
) -> bytes:
    """Run one island's filter over its window of ``scans``; returns the ``island`` record.

    ``threads`` share the island's scan matching, weighing and map updates (the record it
    returns does not depend on it).
    """
    meta, arrays = decode_record(record, "map_task")
    config = SlamConfig.from_dict(meta["config"])
    pass_index, island_index = meta["pass_index"], meta["island_index"]
    start = meta["window"][0]
    check_planned_stream(meta, scans)
    if arrays:
        island = Island(
            poses=arrays["poses"].copy(),
            log_weights=np.zeros(len(arrays["poses"])),
            accumulated=arrays["accumulated"].copy(),
            maps=ParticleMaps.from_tiles(arrays["tables"], arrays["tiles"]),
            geometry=GridGeometry.from_list(arrays["geometry"]),
            trajectories=ParticlePaths(arrays["trajectories"]),
            last_odom=arrays["last_odom"],
            calibration=OdometryCalibration.from_array(arrays["calibration"]),
        )
    else:
        size = config.island_sizes()[island_index]
        island = Island.starting_at(scans[0].odom_pose, size)
    if len(island.trajectories) != start:
        raise ValueError(f"map task from scan {start} got paths of {len(island.trajectories)}")
    rng = island_rng(config, pass_index, island_index, meta.get("batch", 0))
    final = pass_index == len(pass_windows(config, len(scans))) - 1
    return run_island(meta, island, scans, rng, final, progress, threads)


LINEAGE_FRACTIONS = (0.25, 0.5, 0.75)
"""Where along the path an island record counts its particles' distinct ancestors."""


def lineage_counts(paths: ParticlePaths) -> list[list[int]]:
    """[scan, distinct ancestors there] at LINEAGE_FRACTIONS of ``paths``: how far back the
    filter still holds more than one hypothesis of the path (a loop closure needs them)."""
    scans = [int(fraction * (len(paths) - 1)) for fraction in LINEAGE_FRACTIONS]
    return [[scan, paths.lineages(scan)] for scan in scans] if len(paths) else []


def run_island(
    meta: dict[str, Any],
    island: Island,
    scans: ScanStream,
    rng: np.random.Generator,
    final: bool,
    progress: Progress | None = None,
    threads: int = 1,
) -> bytes:
    """Run ``island``'s filter over the window of ``scans`` a map task's ``meta`` names; returns
    the ``island`` record (only the best particle's map and path if ``final``)."""
    config = SlamConfig.from_dict(meta["config"])
    start, stop = meta["window"]
    island_filter = IslandFilter(
        island, config, scans.max_range, scans.laser_offset, rng, threads=threads
    )
    began = time.perf_counter()
    clock = ScanClock()
    for index in range(start, stop):
        island_filter.process(scans[index])
        clock.tick()
        if progress is not None:
            progress(1)
    keep = np.array([int(np.argmax(island.accumulated))]) if final else np.arange(len(island))
    out_meta = dict(
        meta,
        kind="island",
        final=final,
        kept=keep.tolist(),
        resample_count=island.resample_count,
        neff_history=island.neff_history,
        lineages=lineage_counts(island.trajectories),
        odometry_calibration=island.calibration.estimate.tolist(),
        filter_seconds=time.perf_counter() - began,
        seconds_per_scan=clock.summary(),
    )
    return encode_record(out_meta, _island_arrays(island, keep))


def _best_particle(islands: list[tuple[dict[str, Any], dict[str, np.ndarray]]]) -> tuple[int, int]:
    """(island, particle) with the highest accumulated log weight; ties go to the lowest index."""
    best = max(
        (float(arrays["accumulated"][p]), -i, -p)
        for i, (_, arrays) in enumerate(islands)
        for p in range(len(arrays["accumulated"]))
    )
    return -best[1], -best[2]


def _reseed(
    islands: list[tuple[dict[str, Any], dict[str, np.ndarray]]], config: SlamConfig, pass_index: int
) -> list[bytes]:
    """Next pass's map tasks: all particles resampled as one set and dealt out to the islands."""
    geometries = [GridGeometry.from_list(arrays["geometry"]) for _, arrays in islands]
    union = geometries[0]
    for geometry in geometries[1:]:
        union = union.union(geometry)

    def gathered(name: str) -> np.ndarray:
        return np.concatenate([arrays[name] for _, arrays in islands])

    tables, tiles = concatenate(
        [
            (regrid_tables(arrays["tables"], geometry, union), arrays["tiles"])
            for (_, arrays), geometry in zip(islands, geometries, strict=True)
        ]
    )
    weights = normalized_weights(
        gathered("log_weights"), 1.0 / (config.observation_gain * config.particles)
    )
    chosen = low_variance_resample(weights, island_rng(config, pass_index, RESEED_STREAM))
    poses, accumulated, trajectories = (
        gathered("poses"),
        gathered("accumulated"),
        gathered("trajectories"),
    )
    scan_count = islands[0][0]["scan_count"]
    records, first = [], 0
    for island_index, size in enumerate(config.island_sizes()):
        mine = chosen[first : first + size]
        first += size
        meta = _task_meta(config, pass_index + 1, island_index, scan_count)
        my_tables, my_tiles = compact(tables[mine], tiles)
        records.append(
            encode_record(
                meta,
                {
                    "poses": poses[mine],
                    "accumulated": accumulated[mine],
                    "tables": my_tables,
                    "tiles": my_tiles,
                    "geometry": np.array(union.to_list()),
                    "trajectories": trajectories[mine],
                    "last_odom": islands[0][1]["last_odom"],
                    "calibration": islands[island_index][1]["calibration"],
                },
            )
        )
    return records


Summary = tuple[dict[str, Any], dict[str, np.ndarray], bytes]
"""An island record's meta, its ``accumulated`` weights, and the record itself."""


def rank_islands(records: list[bytes]) -> tuple[list[Summary], int, int]:
    """One run's ``island`` records (any order) in island order, checked to be all of them, and
    the (island, particle) with the highest accumulated weight.

    Islands are ranked from their weights alone; no map is unpacked.
    """
    summaries = sorted(
        ((*decode_record(record, "island", ["accumulated"]), record) for record in records),
        key=lambda summary: summary[0]["island_index"],
    )
    if not summaries:
        raise ValueError("reduce got no island records")
    config = SlamConfig.from_dict(summaries[0][0]["config"])
    indices = [meta["island_index"] for meta, _, _ in summaries]
    if indices != list(range(config.island_count)):
        raise ValueError(f"reduce needs islands 0..{config.island_count - 1}, got {indices}")
    island_index, particle = _best_particle([(meta, arrays) for meta, arrays, _ in summaries])
    return summaries, island_index, particle


def island_stats(summaries: list[Summary]) -> list[dict[str, Any]]:
    """What the report shows of each island: particles, resamplings, N_eff, lineages, the odometry
    calibration learnt, filter time and seconds per scan at the start and the end."""
    return [
        {
            "island_index": meta["island_index"],
            "particles": len(arrays["accumulated"]),
            "resample_count": meta["resample_count"],
            "neff_history": meta["neff_history"],
            "lineages": meta["lineages"],
            "odometry_calibration": meta["odometry_calibration"],
            "filter_seconds": meta["filter_seconds"],
            "seconds_per_scan": meta["seconds_per_scan"],
        }
        for meta, arrays, _ in summaries
    ]


def selected_path(records: list[bytes]) -> np.ndarray:
    """(N, 3) path of the best particle of one run's final ``island`` records."""
    summaries, island_index, particle = rank_islands(records)
    meta, _, record = summaries[island_index]
    _, arrays = decode_record(record, "island", ["trajectories"])
    return arrays["trajectories"][meta["kept"].index(particle)]


def run_reduce(records: list[bytes]) -> bytes:
    """Gather one pass's ``island`` records (any order); returns the ``reduction`` record.

    Only the best island's maps are unpacked (and, if another pass follows, every island's, to
    re-seed from them).
    """
    summaries, island_index, particle = rank_islands(records)
    first_meta = summaries[0][0]
    config = SlamConfig.from_dict(first_meta["config"])
    best_meta, _, best_record = summaries[island_index]
    _, best_arrays = decode_record(best_record, "island")
    slot = best_meta["kept"].index(particle)
    final = bool(first_meta["final"])
    arrays = {
        "trajectory": best_arrays["trajectories"][slot],
        "map": dense_cells(
            best_arrays["tables"][slot],
            best_arrays["tiles"],
            GridGeometry.from_list(best_arrays["geometry"]),
        )[..., LOG_ODDS],
        "geometry": best_arrays["geometry"],
    }
    if not final:
        islands = [decode_record(record, "island") for _, _, record in summaries]
        next_tasks = _reseed(islands, config, first_meta["pass_index"])
        arrays.update(
            {f"next_task_{i}": np.frombuffer(task, np.uint8) for i, task in enumerate(next_tasks)}
        )
    meta = {
        "kind": "reduction",
        "config": first_meta["config"],
        "pass_index": first_meta["pass_index"],
        "window": first_meta["window"],
        "final": final,
        "best": {
            "island": island_index,
            "particle": particle,
            "accumulated": float(best_arrays["accumulated"][particle]),
        },
        "islands": island_stats(summaries),
    }
    return encode_record(meta, arrays)


def next_pass_tasks(reduction: bytes) -> list[bytes]:
    """The map task records a non-final ``reduction`` record carries for the next pass."""
    _, arrays = decode_record(reduction, "reduction")
    count = sum(1 for name in arrays if name.startswith("next_task_"))
    return [arrays[f"next_task_{i}"].tobytes() for i in range(count)]
