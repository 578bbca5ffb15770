"""Ray casting and the inverse range-sensor model on small grids."""

import numpy as np
from slam_room import ANGLES, HIT, MISS, RESOLUTION, room_ranges, scan_into

from davinci.io import Scan, ScanStream
from davinci.slam.config import SlamConfig
from davinci.slam.grid import HIT_COUNT, HIT_X, LOG_ODDS, GridGeometry
from davinci.slam.known_poses import map_with_known_poses
from davinci.slam.raycast import scan_extent, trace_cells
from davinci.slam.tiles import ParticleMaps


def cells(start, end, width=20, height=20):
    buffer = np.empty((64, 2), dtype=np.int64)
    count, reached = trace_cells(*start, *end, width, height, buffer)
    return [tuple(cell) for cell in buffer[:count]], reached


def test_a_horizontal_ray_visits_every_cell_once():
    visited, reached = cells((2, 3), (7, 3))
    assert visited == [(c, 3) for c in range(2, 8)]
    assert reached


def test_a_diagonal_ray_steps_diagonally():
    visited, reached = cells((0, 0), (4, 4))
    assert visited == [(i, i) for i in range(5)]
    assert reached


def test_a_steep_ray_visits_one_cell_per_row_and_stays_on_the_line():
    visited, _ = cells((0, 0), (2, 6))
    assert [row for _, row in visited] == list(range(7))
    for column, row in visited:
        assert abs(column - row / 3) <= 0.5


def test_a_ray_leaving_the_grid_stops_at_the_border():
    visited, reached = cells((17, 5), (30, 5))
    assert visited == [(c, 5) for c in range(17, 20)]
    assert not reached


def scan_grid(*readings, max_range=80.0, cap=3.0, no_return_range=None, obstacle=HIT):
    geometry = GridGeometry(0.0, 0.0, 0.1, 50, 50)
    maps = ParticleMaps.empty(1, geometry)
    # Laser in the middle of cell (10, 25) looking along +x, the beams in turn.
    pose = np.array([1.05, 2.55, 0.0])
    scan_into(
        maps,
        geometry,
        pose,
        readings,
        np.zeros(len(readings)),
        cap,
        max_range=max_range,
        no_return_range=no_return_range,
        obstacle=obstacle,
    )
    cells = maps.dense(0, geometry)[25]
    return cells[:, LOG_ODDS], cells[:, HIT_X:]


def test_a_return_frees_the_cells_before_it_and_marks_its_endpoint():
    row, offsets = scan_grid(1.02)  # endpoint x = 2.07 -> cell 20, 0.02 m (0.2 cells) past centre
    assert (row[10:20] == MISS).all()
    assert row[20] == HIT
    np.testing.assert_array_equal(offsets[20], [50, 0, 1])  # 0.2 cells * 250, one hit
    assert (offsets[:20] == 0).all()
    assert (row[21:] == 0).all() and (row[:10] == 0).all()


def test_a_cell_keeps_the_exact_mean_of_its_first_hits():
    _, offsets = scan_grid(1.01, 1.03, 1.02)  # 0.1, 0.3 and 0.2 cells past the centre of cell 20
    np.testing.assert_array_equal(offsets[20], [50, 0, 3])  # mean 0.2 cells, three hits


def test_a_max_range_reading_clears_up_to_the_cap_and_marks_nothing():
    row, _ = scan_grid(81.83)  # no return: clear 3.0 m -> cells 10..40
    assert (row[10:41] == MISS).all()
    assert (row[41:] == 0).all()
    assert row.max() == 0


def test_a_no_return_beam_clears_only_up_to_the_no_return_range():
    row, _ = scan_grid(81.83, no_return_range=2.0)  # clear 2.0 m -> cells 10..30
    assert (row[10:31] == MISS).all()
    assert (row[31:] == 0).all()


def test_a_no_return_beam_stops_before_a_known_obstacle():
    row, offsets = scan_grid(1.02, 81.83)  # a wall at cell 20, then a beam without a return
    assert (row[10:20] == 2 * MISS).all()
    assert row[20] == HIT and offsets[20, 2] == 1
    assert (row[21:] == 0).all()  # nothing painted free behind the wall


def test_a_no_return_beam_clears_a_cell_not_yet_confident():
    row, _ = scan_grid(1.02, 81.83, obstacle=2 * HIT)  # one hit is not yet a wall
    assert row[20] == HIT + MISS and (row[21:31] == MISS).all()


def test_a_return_beyond_an_obstacle_still_clears_it():
    row, _ = scan_grid(1.02, 2.02)  # the obstacle at cell 20 is gone: the map changes its mind
    assert row[20] == HIT + MISS
    assert (row[21:30] == MISS).all() and row[30] == HIT


def test_a_return_beyond_the_cap_is_treated_as_no_return():
    row, _ = scan_grid(5.0)
    assert row.max() == 0 and (row[10:41] == MISS).all()


def test_log_odds_saturate_at_the_limit():
    geometry = GridGeometry(0.0, 0.0, 0.1, 30, 5)
    maps = ParticleMaps.empty(1, geometry)
    for _ in range(30):
        scan_into(maps, geometry, [0.05, 0.25, 0.0], [1.0], [0.0], limit=50)
    grid = maps.dense(0, geometry)[..., LOG_ODDS]
    assert grid[2, 10] == 50
    assert grid[2, 0] == -30  # 30 misses of -1, below the limit


def test_growing_a_grid_keeps_every_cell_where_it_was_in_the_world():
    old = GridGeometry(0.0, 0.0, 0.1, 32, 32)
    maps = ParticleMaps.empty(1, old)
    scan_into(maps, old, [1.05, 2.55, 0.0], [1.02], [0.0])
    before = maps.dense(0, old)
    new = old.grown_to_cover(np.array([[-1.0, 2.0]]), margin=0.5)
    assert new.origin_x < -1.0 and new.width > 32
    assert round((new.origin_x - old.origin_x) / 0.1) % 16 == 0  # grown by whole tiles
    maps.regrown(old, new)
    after = maps.dense(0, new)
    column, row = new.cells_of(np.array([[2.07, 2.55]]))[0]
    assert after[row, column, LOG_ODDS] == HIT
    assert after.astype(int).sum() == before.astype(int).sum()


def test_maps_from_known_poses_paint_nothing_behind_a_wall_either():
    """The team map renders with the same update: a beam without a return seen after a wall
    (three scans of it: a confident obstacle) clears up to the wall and no further."""
    angles = np.linspace(-0.1, 0.1, 5)
    walls = [Scan(float(t), np.full(5, 2.0), angles, np.zeros(3)) for t in range(3)]
    gone = Scan(3.0, np.full(5, 81.83), angles, np.zeros(3))
    stream = ScanStream("four scans", 80.0, np.zeros(3), [*walls, gone])
    log_odds, geometry = map_with_known_poses(
        [(stream, np.zeros((4, 3)))], SlamConfig(resolution=0.1)
    )
    (laser, row), (near_wall, _) = geometry.cells_of(np.array([[0.0, 0.0], [2.0, 0.0]]))
    along = log_odds[row]
    wall = int(np.argmax(along))
    assert abs(wall - near_wall) <= 1 and (along[laser : wall - 1] < 0).all()  # beams fan out
    assert wall + 10 < len(along) and (along[wall + 1 :] == 0).all()


def test_a_scans_extent_is_where_the_map_update_writes():
    """scan_extent's boxes are computed as the update traces the beams: the cells a scan
    changes lie in the pose's box, and its hits and laser span exactly the mapped box."""
    geometry = GridGeometry(-1.0, -1.0, RESOLUTION, 160, 120)
    pose = np.array([2.0, 2.0, 0.3])
    ranges = room_ranges(pose)
    ranges[::7] = 80.0  # no return: cleared up to the no-return range, no hit
    maps = ParticleMaps.empty(1, geometry)
    scan_into(maps, geometry, pose, ranges, ANGLES, no_return_range=1.5)
    boxes, mapped = scan_extent(pose[None], ranges, ANGLES, 80.0, 30.0, 1.5)
    written = np.argwhere(maps.dense(0, geometry)[..., LOG_ODDS] != 0)[:, ::-1]  # (column, row)
    low, high = geometry.cells_of(boxes.reshape(2, 2))
    assert np.all(written.min(axis=0) >= low) and np.all(written.max(axis=0) <= high)
    hits = np.argwhere(maps.dense(0, geometry)[..., HIT_COUNT] > 0)[:, ::-1]
    laser = geometry.cells_of(pose[None, :2])
    spanned = np.concatenate([hits, laser])
    np.testing.assert_array_equal(
        geometry.cells_of(mapped.reshape(2, 2)), [spanned.min(axis=0), spanned.max(axis=0)]
    )
