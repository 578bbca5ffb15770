"""Particle maps as shared copy-on-write tiles: sharing, copying on write, freeing, records."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from slam_room import ANGLES, HIT, LIMIT, MISS, room_ranges, scan_into
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.slam.config import SlamConfig
from davinci.slam.grid import LOG_ODDS, GridGeometry
from davinci.slam.island import Island, IslandFilter
from davinci.slam.occupancy import ScanUpdate, integrate_scans_with, tiles_a_beam_crosses
from davinci.slam.tiles import HIGH_WATER, ParticleMaps, compact, concatenate, own_tile

GEOMETRY = GridGeometry(-1.0, -1.0, 0.05, 160, 120)
POSE = np.array([2.0, 2.0, 0.0])


def mapped(count: int) -> ParticleMaps:
    """``count`` maps, particle 0 holding one scan of the room, the others still unknown."""
    one = ParticleMaps.empty(1, GEOMETRY)
    scan_into(one, GEOMETRY, POSE, room_ranges(POSE), ANGLES)
    tables, tiles = one.to_tiles(np.array([0]))
    maps = ParticleMaps.from_tiles(
        np.concatenate([tables, np.zeros_like(tables).repeat(count - 1, 0)]), tiles
    )
    return maps


def test_copies_share_every_tile_until_one_of_them_writes():
    maps = mapped(4)
    one_map = maps.tiles_in_use
    for target in (1, 2, 3):
        maps.copy_particle(0, target)
    assert maps.tiles_in_use == one_map  # four particles, one map's memory
    before = maps.dense(0, GEOMETRY).copy()
    pose = np.array([4.0, 1.0, np.pi])
    ranges = np.full(5, 1.0)
    # Particle 2 alone sees a short scan; only the tiles it touches are copied.
    single = ParticleMaps(maps.tables[2:3], maps.tiles, maps.references, maps.pool)
    scan_into(single, GEOMETRY, pose, ranges, np.zeros(5))
    maps.tables[2] = single.tables[0]
    np.testing.assert_array_equal(maps.dense(0, GEOMETRY), before)
    np.testing.assert_array_equal(maps.dense(3, GEOMETRY), before)
    changed = maps.dense(2, GEOMETRY)[..., LOG_ODDS] != before[..., LOG_ODDS]
    assert changed.sum() == 21  # 20 cells freed and one hit, 1 m at 0.05 m
    assert 0 < maps.tiles_in_use - one_map <= 3  # a 1 m beam crosses at most 3 tiles


def test_tiles_of_replaced_maps_are_freed_and_reused():
    maps = mapped(2)
    scan_into(maps, GEOMETRY, POSE, room_ranges(POSE), ANGLES)  # both write: particle 1 its own
    two_maps, high_water = maps.tiles_in_use, maps.pool[HIGH_WATER]
    for _ in range(20):
        maps.copy_particle(0, 1)
        scan_into(maps, GEOMETRY, POSE, room_ranges(POSE), ANGLES)
        assert maps.tiles_in_use == two_maps
    assert maps.pool[HIGH_WATER] == high_water  # freed tiles are reused: no creeping up


def test_records_carry_only_the_tiles_their_particles_use():
    maps = mapped(3)
    maps.copy_particle(0, 1)
    tables, tiles = maps.to_tiles(np.array([1, 2]))
    assert len(tiles) == maps.tiles_in_use  # particle 2 is all unknown: no tile of its own
    again = ParticleMaps.from_tiles(tables, tiles)
    np.testing.assert_array_equal(again.dense(0, GEOMETRY), maps.dense(1, GEOMETRY))
    assert not again.dense(1, GEOMETRY).any()


def test_islands_concatenate_into_one_pool():
    first, second = mapped(2), ParticleMaps.empty(1, GEOMETRY)
    scan_into(second, GEOMETRY, [3.0, 1.5, 2.5], room_ranges(np.array([3.0, 1.5, 2.5])), ANGLES)
    tables, tiles = concatenate([first.to_tiles(np.arange(2)), second.to_tiles(np.arange(1))])
    together = ParticleMaps.from_tiles(tables, tiles)
    np.testing.assert_array_equal(together.dense(0, GEOMETRY), first.dense(0, GEOMETRY))
    np.testing.assert_array_equal(together.dense(2, GEOMETRY), second.dense(0, GEOMETRY))
    _, again_tiles = compact(tables[[2]], tiles)
    assert len(again_tiles) == second.tiles_in_use


def test_a_full_pool_grows_and_keeps_its_tiles():
    maps = mapped(1)
    before = maps.dense(0, GEOMETRY).copy()
    capacity = len(maps.tiles)
    maps.reserve(capacity * 2)
    assert len(maps.tiles) >= capacity * 2
    np.testing.assert_array_equal(maps.dense(0, GEOMETRY), before)


def test_a_writer_out_of_spare_tiles_refuses_a_copy_instead_of_writing_past_them():
    maps = mapped(2)
    (writer,) = maps.writers(1, 0, 0)
    with pytest.raises(IndexError, match="refill"):
        own_tile(maps.tables[1], 0, 0, maps.tiles, maps.references, writer.spares, writer.replaced)
    maps.pool[HIGH_WATER] = len(maps.tiles)  # a pool at capacity gives no spares either
    with pytest.raises(IndexError, match="pool full"):
        maps.refill(writer)


def test_a_writer_too_small_for_one_beam_fails_instead_of_looping():
    maps = mapped(1)
    (writer,) = maps.writers(1, maps.tables.size, 1, margin=0)
    update = ScanUpdate(np.array([3.0]), np.zeros(1), 80.0, 30.0, 30.0, HIT, HIT, MISS, LIMIT)
    with pytest.raises(IndexError, match="crosses more tiles"):
        integrate_scans_with(
            maps, writer, slice(0, 1), np.array(GEOMETRY.to_list()), POSE[None], update
        )


def test_maps_updated_in_slices_on_threads_are_the_maps_updated_in_one():
    """Every particle copies exactly the tiles shared when the update began, so the slices
    change nothing: the same maps, the same tiles in use, the same records."""
    pose = np.array([3.0, 1.5, 2.5])

    def updated(parts: list[slice]) -> ParticleMaps:
        maps = mapped(5)
        for source, target in ((0, 1), (0, 3), (1, 4)):  # sharing across any split
            maps.copy_particle(source, target)
        # Writers that hold one beam's tiles: refilled, and resumed, all the time.
        step = tiles_a_beam_crosses(30.0, GEOMETRY.resolution)
        writers = maps.writers(len(parts), maps.tables.size, step, margin=0)
        laser_poses = np.tile(pose, (5, 1))
        update = ScanUpdate(room_ranges(pose), ANGLES, 80.0, 30.0, 30.0, HIT, HIT, MISS, LIMIT)
        lattice = np.array(GEOMETRY.to_list())
        with ThreadPoolExecutor(len(parts)) as threads:
            runs = [
                threads.submit(
                    integrate_scans_with, maps, writer, part, lattice, laser_poses, update
                )
                for part, writer in zip(parts, writers, strict=True)
            ]
            for run in runs:
                run.result()
        maps.settle(writers)
        return maps

    whole = updated([slice(0, 5)])
    for parts in ([slice(0, 2), slice(2, 5)], [slice(0, 1), slice(1, 3), slice(3, 5)]):
        split = updated(parts)
        assert split.tiles_in_use == whole.tiles_in_use
        for particle in range(5):
            np.testing.assert_array_equal(
                split.dense(particle, GEOMETRY), whole.dense(particle, GEOMETRY)
            )
        for mine, theirs in zip(
            split.to_tiles(np.arange(5)), whole.to_tiles(np.arange(5)), strict=True
        ):
            np.testing.assert_array_equal(mine, theirs)
    assert not np.array_equal(whole.dense(0, GEOMETRY), mapped(1).dense(0, GEOMETRY))


def test_the_reservation_before_a_map_update_covers_every_tile_it_writes():
    """Into maps that share nothing, an update owns every tile its beams cross: the bound
    reserved for it must be at least that, no-return beams (traced to the cap) included."""
    scans = open_scan_stream(INTEL_LOG)[:60]
    island = Island.starting_at(scans[0].odom_pose, 4)
    rng = np.random.default_rng(7)
    island_filter = IslandFilter(island, SlamConfig(resolution=0.05), 80.0, np.zeros(3), rng)
    island_filter.start_maps(scans[0])
    no_returns = 0
    for scan in scans[1:]:
        island.poses = scan.odom_pose + rng.normal(0.0, [0.5, 0.5, 0.3], (4, 3))
        island.maps.tables[:] = 0  # unknown again: every tile written is a fresh copy
        island.maps.references[1:] = 0
        island.maps.pool[:2] = [0, 1]
        island_filter.update_maps(scan)
        written = island.maps.tiles_in_use - 1
        _, boxes, _ = island_filter._scan_extent(island_filter._scan_update(scan))
        assert written <= island_filter._tiles_in_reach(boxes)
        no_returns += int((scan.ranges >= 80.0).sum())
    assert no_returns > 0


@pytest.mark.parametrize(
    ("tables", "tiles", "problem"),
    [
        (np.zeros((1, 2, 2)), np.ones((1, 16, 16, 4), np.int8), "tile 0"),
        (np.full((1, 2, 2), 5), np.zeros((2, 16, 16, 4), np.int8), "outside the 2 tiles"),
        (np.zeros((1, 2, 2)), np.zeros((2, 16, 16, 4), np.int8), "no table uses"),
    ],
)
def test_inconsistent_tile_records_are_refused(tables, tiles, problem):
    with pytest.raises(ValueError, match=problem):
        ParticleMaps.from_tiles(tables, tiles)
