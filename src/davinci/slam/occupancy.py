"""Occupancy grid mapping (Probabilistic Robotics Table 9.1), inverse sensor model of Table 9.2.

Each beam's passed cells get l_free and its endpoint cell gets l_occ; the prior l_0 is 0
(p = 0.5), so the update is a plain sum, clamped to +-limit so that a map can still change its mind.
A beam without a return (>= max range, or beyond the mapping cap; raycast.beam_returns) marks no
obstacle: it says nothing about where the obstacle is. It clears space only up to the bounded
``no_return_range`` (GMapping's usable range) and never past a confident obstacle (log-odds at
least ``obstacle``, a cell hit several times): such a beam left through a gap or a window, or the
pose it is traced from is a little off, and tracing it on through a known wall would paint free
space into the space outside the building (long grey rays across the map) and erode the wall the
scan matcher aligns to. A cell hit once or twice (a person, a stray reading) it still clears.
A beam with a return clears up to its endpoint whatever it crosses, so that the map can still
change its mind (an opened door, a person gone). As in GMapping, each beam updates its cells, so
a cell crossed by several beams of one scan is updated once per beam.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from davinci.slam.grid import HIT_COUNT, HIT_OFFSET_SCALE, HIT_X, LOG_ODDS, TILE, TILE_SHIFT
from davinci.slam.raycast import beam_returns, cell_of, ray_buffer, trace_cells
from davinci.slam.tiles import TILE_VALUES, ParticleMaps, TileWriter, cell_start, own_tile

HIT_MEAN_WINDOW = 16
"""A cell's mean hit position is the exact mean of its first hits, then a running mean of about
this many (a weight of 1/16 still moves the int8 mean by 1.6 mm steps at 0.05 m cells)."""


@njit(cache=True, inline="always")
def _add_log_odds(values: np.ndarray, cell: int, delta: int, limit: int) -> None:
    """Add ``delta`` to the log-odds of the cell at ``cell`` in the flat tiles ``values``,
    clamped to +-limit (inlined: it runs on every cell a beam crosses)."""
    values[cell + LOG_ODDS] = max(-limit, min(limit, values[cell + LOG_ODDS] + delta))


@njit(cache=True)
def _add_hit(values: np.ndarray, cell: int, x: float, y: float) -> None:
    """Fold the endpoint (x, y), in cells from the cell's centre, into its mean hit position."""
    count = min(values[cell + HIT_COUNT] + 1, HIT_MEAN_WINDOW)
    for axis, value in ((0, x), (1, y)):
        scaled = max(-125.0, min(125.0, value * HIT_OFFSET_SCALE))
        old = values[cell + HIT_X + axis]
        values[cell + HIT_X + axis] = math.floor(old + (scaled - old) / count + 0.5)
    values[cell + HIT_COUNT] = count


@njit(cache=True)
def integrate_scan(
    table: np.ndarray,
    tiles: np.ndarray,
    references: np.ndarray,
    spares: np.ndarray,
    replaced: np.ndarray,
    lattice: np.ndarray,
    laser_pose: np.ndarray,
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
    range_cap: float,
    no_return_range: float,
    obstacle: int,
    hit: int,
    miss: int,
    limit: int,
    cells: np.ndarray,
    first_beam: int,
) -> int:
    """Update one particle's map (tile ``table``, see davinci.slam.tiles) with one scan from
    ``first_beam`` on, copying the tiles it shares into ``spares`` (tiles.own_tile), until a beam
    could copy more tiles than ``spares`` holds or ``replaced`` can log; returns the first beam
    not mapped (the scan's beam count when all are).

    ``lattice`` is (origin x, origin y, resolution, width, height) of the grid.
    """
    origin_x, origin_y, resolution = lattice[0], lattice[1], lattice[2]
    width, height = int(lattice[3]), int(lattice[4])
    start_column, start_row = cell_of(laser_pose[0], laser_pose[1], origin_x, origin_y, resolution)
    # Flat views: one index per cell instead of four (numba checks each for wraparound).
    values, table_cells, tile_columns = tiles.reshape(-1), table.reshape(-1), table.shape[1]
    for beam in range(first_beam, ranges.shape[0]):
        reading = ranges[beam]
        returned = beam_returns(reading, max_range, range_cap)
        length = reading if returned else no_return_range
        heading = laser_pose[2] + angles[beam]
        end_x = laser_pose[0] + length * math.cos(heading)
        end_y = laser_pose[1] + length * math.sin(heading)
        end_column, end_row = cell_of(end_x, end_y, origin_x, origin_y, resolution)
        # Bresenham steps monotonically: it enters each tile row and column between the ends once.
        crossed = (
            1
            + abs((end_column >> TILE_SHIFT) - (start_column >> TILE_SHIFT))
            + abs((end_row >> TILE_SHIFT) - (start_row >> TILE_SHIFT))
        )
        if spares[0] < crossed or replaced.shape[0] - 1 - replaced[0] < crossed:
            return beam
        count, reached = trace_cells(
            start_column, start_row, end_column, end_row, width, height, cells
        )
        free_count = count - 1 if reached and returned else count
        for index in range(count):
            row, column = cells[index, 1], cells[index, 0]
            cell = cell_start(table_cells, tile_columns, row, column)
            if not returned and values[cell + LOG_ODDS] >= obstacle:
                break  # a known wall: a beam without a return clears nothing beyond it
            tile = cell // TILE_VALUES
            if references[tile] != 1:  # shared (or the unknown tile): copy on write
                fresh = own_tile(table, row, column, tiles, references, spares, replaced)
                cell += (fresh - tile) * TILE_VALUES
            if index < free_count:
                _add_log_odds(values, cell, miss, limit)
            else:
                _add_log_odds(values, cell, hit, limit)
                _add_hit(
                    values,
                    cell,
                    (end_x - origin_x) / resolution - end_column - 0.5,
                    (end_y - origin_y) / resolution - end_row - 0.5,
                )
    return ranges.shape[0]


@njit(cache=True, nogil=True)
def integrate_scans(
    tables: np.ndarray,
    tiles: np.ndarray,
    references: np.ndarray,
    spares: np.ndarray,
    replaced: np.ndarray,
    lattice: np.ndarray,
    laser_poses: np.ndarray,
    cells: np.ndarray,
    first_particle: int,
    first_beam: int,
    ranges: np.ndarray,
    angles: np.ndarray,
    max_range: float,
    range_cap: float,
    no_return_range: float,
    obstacle: int,
    hit: int,
    miss: int,
    limit: int,
) -> tuple[int, int]:
    """Update the maps (K tables) with the same scan, each seen from its own laser pose, from
    beam ``first_beam`` of map ``first_particle`` on, until the writer (``spares``,
    ``replaced``) runs short; returns (map, beam) to go on from, (K, 0) when all are done.

    Releases the GIL: threads update disjoint slices of the maps at once, each with its own
    TileWriter and ray buffer ``cells``.
    """
    beam = first_beam
    for particle in range(first_particle, tables.shape[0]):
        beam = integrate_scan(
            tables[particle],
            tiles,
            references,
            spares,
            replaced,
            lattice,
            laser_poses[particle],
            ranges,
            angles,
            max_range,
            range_cap,
            no_return_range,
            obstacle,
            hit,
            miss,
            limit,
            cells,
            beam,
        )
        if beam < ranges.shape[0]:
            return particle, beam
        beam = 0
    return tables.shape[0], 0


class ScanUpdate(NamedTuple):
    """One scan and the inverse sensor model it is mapped with: what integrate_scans takes
    after the maps, the writer, the grid and the laser poses."""

    ranges: np.ndarray
    angles: np.ndarray
    max_range: float
    range_cap: float
    no_return_range: float
    obstacle: int
    """Fixed-point log-odds (grid.to_fixed_log_odds), as the next three."""
    hit: int
    miss: int
    limit: int

    @property
    def beams(self) -> tuple:
        """Where the beams are traced to, as raycast.scan_extent takes it: ranges, angles, max
        range, range cap, no-return range."""
        return tuple(self[:5])


def integrate_scans_with(
    maps: ParticleMaps,
    writer: TileWriter,
    part: slice,
    lattice: np.ndarray,
    laser_poses: np.ndarray,
    update: ScanUpdate,
) -> None:
    """Integrate ``update`` into the maps ``part`` of ``maps``, seen from ``laser_poses`` (K,
    3), through ``writer`` (one of ParticleMaps.writers, settled when every part is done),
    refilling it from the pool whenever it runs short."""
    tables, cells = maps.tables[part], ray_buffer(update.range_cap, lattice[2])
    particle, beam = 0, 0
    while particle < len(tables):
        maps.refill(writer)
        stalled = particle, beam
        particle, beam = integrate_scans(
            tables,
            maps.tiles,
            maps.references,
            writer.spares,
            writer.replaced,
            lattice,
            laser_poses[part],
            cells,
            particle,
            beam,
            *update,
        )
        if (particle, beam) == stalled:  # fail rather than loop for ever
            raise IndexError(f"beam {beam} crosses more tiles than a TileWriter holds")


def tiles_a_beam_crosses(length: float, resolution: float) -> int:
    """The most tiles a beam at most ``length`` long enters (integrate_scan's 1 + tile rows +
    tile columns between its ends, each at most length / resolution + 1 cells apart)."""
    return 2 * ((math.ceil(length / resolution) + 1) // TILE + 1) + 1
