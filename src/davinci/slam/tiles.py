"""The particles' maps as copy-on-write tiles, shared between particles (GMapping's map patches).

Resampling copies particles, and a copy's map is at first its parent's. Instead of K full grids,
the maps of an island are tiles of TILE x TILE cells in one pool, and each particle has a table
of the tiles its map is made of. Copying a particle copies its table; a tile shared by several
particles is duplicated only when one of them writes into it. An island's maps then cost one
map plus what each particle changed since its lineage split from the others, not K maps (Grisetti
et al. 2007, Sec. V; GMapping keeps reference-counted patches the same way).

Each cell holds CHANNELS int8 values (see davinci.slam.grid): log-odds, the mean hit offset x, y
and the number of hits averaged. Tile UNKNOWN (index 0 of every pool) is all zero and shared by
every map wherever nothing was written: reading a cell never needs a branch, and writing into
an unknown tile is copy on write like writing into any shared tile.

A map update runs on several threads, each over a slice of the maps through its own
TileWriter: spare tiles it takes from the pool as it needs them, and a log of the shared tiles
it replaced, whose references are given back only when every slice is done (own_tile). Each
map then copies exactly the tiles that were shared when the update began, whatever the split.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from davinci.slam.grid import CHANNELS, TILE, TILE_SHIFT, GridGeometry

TILE_MASK = TILE - 1
TILE_VALUES = TILE * TILE * CHANNELS
"""int8 values per tile: tile t's cells are values [t * TILE_VALUES, (t + 1) * TILE_VALUES) of
``tiles.reshape(-1)``."""
UNKNOWN = 0
"""The all-zero tile; its reference count is EVERYONE, never counted up or down."""
EVERYONE = 2**30
FREE_COUNT, HIGH_WATER, FREE_STACK = 0, 1, 2
"""Layout of ParticleMaps.pool, one int64 array so that the numba kernels can update it."""
MIN_CAPACITY = 65536
"""Tiles (64 MiB) of address space a pool starts with at least; only tiles written take memory."""
SPARE_MARGIN = 256
"""Spare tiles a TileWriter is filled with beyond the most one beam can copy, so that an update
that copies much (the first after a resampling) goes back to the pool only every few hundred
tiles, and the rest once."""


def table_shape(geometry: GridGeometry) -> tuple[int, int]:
    """(rows, columns) of tiles covering the grid."""
    return (math.ceil(geometry.height / TILE), math.ceil(geometry.width / TILE))


@njit(cache=True)
def cell_value(table: np.ndarray, tiles: np.ndarray, row: int, column: int, channel: int) -> int:
    """One channel of cell (row, column) of the map ``table`` (a cell inside the grid)."""
    return tiles[
        table[row >> TILE_SHIFT, column >> TILE_SHIFT], row & TILE_MASK, column & TILE_MASK, channel
    ]


@njit(cache=True, inline="always")
def cell_start(table_cells: np.ndarray, tile_columns: int, row: int, column: int) -> int:
    """Where cell (row, column)'s first channel is in ``tiles.reshape(-1)``, for the map whose
    ``table.reshape(-1)`` is ``table_cells`` (``tile_columns`` = table.shape[1]).

    Inlined (numba IR), so a kernel pays no call per cell.
    """
    tile = table_cells[(row >> TILE_SHIFT) * tile_columns + (column >> TILE_SHIFT)]
    in_tile = ((row & TILE_MASK) << TILE_SHIFT) + (column & TILE_MASK)
    return tile * TILE_VALUES + in_tile * CHANNELS


@njit(cache=True)
def own_tile(
    table: np.ndarray,
    row: int,
    column: int,
    tiles: np.ndarray,
    references: np.ndarray,
    spares: np.ndarray,
    replaced: np.ndarray,
) -> int:
    """Give the map ``table`` its own copy of the shared tile holding cell (row, column) (copy
    on write) in the top tile of ``spares``; returns the copy's index.

    ``spares`` and ``replaced`` are a :class:`TileWriter`'s (a count, then tiles). The shared
    tile's reference is only logged in ``replaced`` and given back after the whole update
    (:meth:`ParticleMaps.settle`): until then no reference count changes but the fresh tiles',
    so maps sharing tiles can be updated on several threads at once, and each map copies
    exactly the tiles that were shared when the update began, whatever the split.

    Kernels call it only when the tile's reference count is not 1, testing that inline: numba
    makes a call on every cell cost about ten times the cell update itself.
    """
    # numba does not check bounds: fail rather than corrupt.
    if spares[0] == 0:
        raise IndexError("no spare tile left: ParticleMaps.refill was not called")
    if replaced[0] + 1 >= replaced.shape[0]:
        raise IndexError("replaced-tile log full: more copies than the update's bound")
    tile_row, tile_column = row >> TILE_SHIFT, column >> TILE_SHIFT
    shared, fresh = table[tile_row, tile_column], spares[spares[0]]
    spares[0] -= 1
    tiles[fresh] = tiles[shared]
    references[fresh] = 1
    if shared != UNKNOWN:
        replaced[0] += 1
        replaced[replaced[0]] = shared
    table[tile_row, tile_column] = fresh
    return fresh


@njit(cache=True)
def _free(tile: int, pool: np.ndarray) -> None:
    pool[FREE_STACK + pool[FREE_COUNT]] = tile
    pool[FREE_COUNT] += 1


@njit(cache=True)
def _settle(spares: np.ndarray, replaced: np.ndarray, references: np.ndarray, pool: np.ndarray):
    """Give back the references of the tiles ``replaced`` logs, then the unused ``spares``."""
    for index in range(1, replaced[0] + 1):
        tile = replaced[index]
        references[tile] -= 1
        if references[tile] == 0:
            _free(tile, pool)
    for index in range(spares[0], 0, -1):
        _free(spares[index], pool)
    replaced[0] = spares[0] = 0


@njit(cache=True)
def _share(table: np.ndarray, references: np.ndarray) -> None:
    for tile in table.ravel():
        if tile != UNKNOWN:
            references[tile] += 1


@njit(cache=True)
def _release(table: np.ndarray, references: np.ndarray, pool: np.ndarray) -> None:
    for tile in table.ravel():
        if tile != UNKNOWN:
            references[tile] -= 1
            if references[tile] == 0:
                _free(tile, pool)


@dataclass
class TileWriter:
    """One thread's share of a map update: the spare tiles its copies go into, taken from the
    pool as they are needed, and the shared tiles those copies replaced (own_tile)."""

    spares: np.ndarray
    """int64: how many spare tiles, then the stack of them."""
    replaced: np.ndarray
    """int64: how many tiles replaced, then their indices in the order they were copied."""


@dataclass
class ParticleMaps:
    """K particle maps over one grid: tile tables into a shared, reference-counted tile pool."""

    tables: np.ndarray
    """(K, tile rows, tile columns) int32 tile indices."""
    tiles: np.ndarray
    """(capacity, TILE, TILE, CHANNELS) int8. np.zeros leaves never-used tiles unallocated."""
    references: np.ndarray
    """(capacity,) int32: how many tables hold each tile (0: free or never used)."""
    pool: np.ndarray
    """(2 + capacity,) int64: free tile count, high-water mark, then the stack of free tiles."""
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)
    """Held while a TileWriter takes tiles from the pool (writers on several threads)."""

    @classmethod
    def empty(cls, count: int, geometry: GridGeometry) -> ParticleMaps:
        """``count`` maps of nothing but unknown cells."""
        tables = np.full((count, *table_shape(geometry)), UNKNOWN, np.int32)
        return cls.from_tiles(tables, _zero_tiles(1))

    @classmethod
    def from_dense(cls, count: int, cells: np.ndarray) -> ParticleMaps:
        """``count`` maps that all start as ``cells`` ((H, W, CHANNELS) int8, a grid's cells
        from row 0), sharing its tiles: a map to continue from costs one copy, not ``count``."""
        if cells.ndim != 3 or cells.shape[2] != CHANNELS:
            raise ValueError(f"cells must be (H, W, {CHANNELS}), got {cells.shape}")
        height, width = cells.shape[:2]
        rows, columns = -(-height // TILE), -(-width // TILE)
        padded = np.zeros((rows * TILE, columns * TILE, CHANNELS), np.int8)
        padded[:height, :width] = cells
        grid = padded.reshape(rows, TILE, columns, TILE, CHANNELS).transpose(0, 2, 1, 3, 4)
        grid = grid.reshape(rows * columns, TILE, TILE, CHANNELS)
        known = grid.reshape(len(grid), -1).any(axis=1)
        table = np.full(rows * columns, UNKNOWN, np.int32)
        table[known] = np.arange(1, known.sum() + 1)
        tables = np.broadcast_to(table.reshape(rows, columns), (count, rows, columns))
        return cls.from_tiles(tables, np.concatenate([_zero_tiles(1), grid[known]]))

    @classmethod
    def from_tiles(cls, tables: np.ndarray, tiles: np.ndarray) -> ParticleMaps:
        """Maps from ``tables`` into ``tiles`` as :func:`compact` gives them: tile 0 unknown,
        every other tile used by some table."""
        tables = np.ascontiguousarray(tables, dtype=np.int32)
        if len(tiles) == 0 or tiles[UNKNOWN].any():
            raise ValueError("tile 0 of a map's tiles must be the unknown (all-zero) tile")
        if tables.size and (tables.min() < 0 or tables.max() >= len(tiles)):
            raise ValueError(f"tile tables index outside the {len(tiles)} tiles given")
        references = np.bincount(tables.ravel(), minlength=len(tiles)).astype(np.int32)
        if np.any(references[1:] == 0):
            raise ValueError("tile pool holds tiles no table uses")
        references[UNKNOWN] = EVERYONE
        # Room for every particle to own one full map before the pool must grow.
        capacity = max(len(tiles), tables[0].size * len(tables), MIN_CAPACITY)
        maps = cls(tables, _zero_tiles(capacity), np.zeros(capacity, np.int32), _pool(capacity))
        maps.tiles[: len(tiles)] = tiles
        maps.references[: len(tiles)] = references
        maps.pool[HIGH_WATER] = len(tiles)
        return maps

    def __len__(self) -> int:
        return len(self.tables)

    @property
    def tiles_in_use(self) -> int:
        """Tiles held by some map, the unknown tile included."""
        return int(self.pool[HIGH_WATER] - self.pool[FREE_COUNT])

    def reserve(self, tiles: int) -> None:
        """Make sure ``tiles`` more tiles can be written before the kernels next run."""
        capacity = len(self.tiles)
        available = capacity - self.pool[HIGH_WATER] + self.pool[FREE_COUNT]
        if available >= tiles:
            return
        grown = capacity + max(tiles - available, capacity // 2)
        used = int(self.pool[HIGH_WATER])
        pool_tiles, references, pool = _zero_tiles(grown), np.zeros(grown, np.int32), _pool(grown)
        pool_tiles[:used] = self.tiles[:used]
        references[:capacity] = self.references
        pool[: len(self.pool)] = self.pool
        self.tiles, self.references, self.pool = pool_tiles, references, pool

    def writers(
        self, parts: int, copies: int, step: int, margin: int = SPARE_MARGIN
    ) -> list[TileWriter]:
        """``parts`` TileWriters (one a thread) for an update that copies at most ``copies``
        tiles in all and at most ``step`` at a time, each holding ``step + margin`` spare tiles
        when full; the pool is grown first to hold every tile they can take. Hand them back to
        :meth:`settle` when every map is updated."""
        stack = step + margin
        self.reserve(copies + parts * stack)
        return [
            TileWriter(np.zeros(1 + stack, np.int64), np.zeros(1 + stack, np.int64))
            for _ in range(parts)
        ]

    def refill(self, writer: TileWriter) -> None:
        """Fill ``writer``'s spare tiles up, from the free stack's top, then never-used tiles,
        and make room to log as many replaced tiles."""
        spares, stack = writer.spares, len(writer.spares) - 1
        logged = int(writer.replaced[0])
        if len(writer.replaced) - 1 - logged < stack:
            writer.replaced = np.concatenate(
                [writer.replaced, np.zeros(max(stack, logged), np.int64)]
            )
        with self.lock:
            wanted = stack - int(spares[0])
            free = int(self.pool[FREE_COUNT])
            reused = min(wanted, free)
            fresh = int(self.pool[HIGH_WATER])
            if fresh + wanted - reused > len(self.tiles):
                raise IndexError("tile pool full: ParticleMaps.writers was given too few tiles")
            taken = np.concatenate(
                [
                    self.pool[FREE_STACK + free - reused : FREE_STACK + free],
                    np.arange(fresh, fresh + wanted - reused),
                ]
            )
            self.pool[FREE_COUNT] = free - reused
            self.pool[HIGH_WATER] = fresh + wanted - reused
        spares[1 + spares[0] :] = taken
        spares[0] = stack

    def settle(self, writers: list[TileWriter]) -> None:
        """Close an update begun with :meth:`writers`: the replaced tiles lose the references
        of the maps that copied them (freed when no map is left), the unused spares go back."""
        for writer in writers:
            _settle(writer.spares, writer.replaced, self.references, self.pool)

    def copy_particle(self, source: int, target: int) -> None:
        """Make ``target``'s map ``source``'s (shared until either writes)."""
        _share(self.tables[source], self.references)
        _release(self.tables[target], self.references, self.pool)
        self.tables[target] = self.tables[source]

    def regrown(self, old: GridGeometry, new: GridGeometry) -> None:
        """Place the maps in the larger grid ``new``; the new cells are unknown."""
        self.tables = regrid_tables(self.tables, old, new)

    def dense(self, particle: int, geometry: GridGeometry) -> np.ndarray:
        """The particle's map as one (H, W, CHANNELS) int8 array."""
        return dense_cells(self.tables[particle], self.tiles, geometry)

    def to_tiles(self, particles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(tables, tiles) of ``particles`` with only the tiles they use: what a record carries."""
        return compact(self.tables[particles], self.tiles)


def regrid_tables(tables: np.ndarray, old: GridGeometry, new: GridGeometry) -> np.ndarray:
    """Tile tables (K, rows, columns) of grid ``old`` placed in the larger grid ``new``, whose
    origin is ``old``'s moved by whole tiles; the new tiles are unknown."""
    column, row = old.offset_in(new)
    if column % TILE or row % TILE:
        raise ValueError(f"grid moved by ({column}, {row}) cells, not by whole {TILE}-cell tiles")
    grown = np.full((len(tables), *table_shape(new)), UNKNOWN, np.int32)
    rows, columns = tables.shape[1:]
    grown[:, row // TILE : row // TILE + rows, column // TILE : column // TILE + columns] = tables
    return grown


def compact(tables: np.ndarray, tiles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(tables, tiles) renumbered to hold only the tiles the tables use: the unknown tile first,
    the others in the order the tables first use them. Which pool slot a tile had (it depends
    on how an update was split between threads) does not show in the record."""
    flat = np.concatenate([[UNKNOWN], tables.ravel()])
    used, first = np.unique(flat, return_index=True)
    by_first_use = used[np.argsort(first)]
    numbers = np.zeros(int(used[-1]) + 1, np.int32)
    numbers[by_first_use] = np.arange(len(by_first_use), dtype=np.int32)
    return numbers[tables], tiles[by_first_use]


def concatenate(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One (tables, tiles) pair from several compact ones with the same table shape (the
    islands' maps): one unknown tile, then each part's other tiles."""
    tables, offset = [], 0
    for part_tables, part_tiles in parts:
        tables.append(np.where(part_tables == UNKNOWN, UNKNOWN, part_tables + offset))
        offset += len(part_tiles) - 1
    tiles = [_zero_tiles(1)] + [part_tiles[1:] for _, part_tiles in parts]
    return np.concatenate(tables).astype(np.int32), np.concatenate(tiles)


def dense_cells(table: np.ndarray, tiles: np.ndarray, geometry: GridGeometry) -> np.ndarray:
    """One map (a tile table into ``tiles``) as a (H, W, CHANNELS) int8 array."""
    rows, columns = table.shape
    cells = tiles[table].transpose(0, 2, 1, 3, 4).reshape(rows * TILE, columns * TILE, CHANNELS)
    return cells[: geometry.height, : geometry.width]


def _zero_tiles(count: int) -> np.ndarray:
    return np.zeros((count, TILE, TILE, CHANNELS), np.int8)


def _pool(capacity: int) -> np.ndarray:
    return np.zeros(FREE_STACK + capacity, np.int64)
