"""The built-in worlds, written as floor plans (all sizes in metres, x east, y north).

Every world has enough structure for scan matching along its whole route (doors, recesses,
furniture, pillars at irregular spacings, so no two stretches look alike) and a closed route of
more than 50 m, so a SLAM run has a real loop to close.
"""

from __future__ import annotations

from collections.abc import Callable

from davinci.sim.world import Segment, World, box, make_world, pillar, wall


def office() -> World:
    """A 44 m x 28 m office floor: a corridor loop round a block of rooms, rooms along both sides.

    The corridor (2.4 m wide) runs round the central block; the route follows its centre line and
    detours through one central room that has two doors, 116 m in all.
    """
    walls: list[Segment] = box(0, 0, 44, 28)
    # South rooms (y 0..6) and north rooms (y 22..28), doors onto the corridor.
    walls += wall(
        (0, 6), (44, 6), [(3.5, 1), (9, 1), (16.5, 1), (22, 1), (30, 1), (35, 1), (41, 1)]
    )
    walls += wall(
        (0, 22), (44, 22), [(2.5, 1), (8, 1), (15.5, 1), (21, 1), (27.5, 1), (34, 1), (40.5, 1)]
    )
    walls += [(x, 0, x, 6) for x in (6, 13, 19, 27, 33, 38)]
    walls += [(x, 22, x, 28) for x in (5, 12, 18, 24, 31, 37)]
    # The central block (x 2.4..41.6, y 8.4..19.6): two rows of rooms split at y = 14.
    walls += wall(
        (2.4, 8.4),
        (41.6, 8.4),
        [(2.6, 1), (9.1, 1), (13.8, 1.2), (18.4, 1.2), (23.1, 1), (29.6, 1), (35.9, 1)],
    )
    walls += wall(
        (2.4, 19.6), (41.6, 19.6), [(3.1, 1), (9.6, 1), (15.6, 1), (22.6, 1), (29.1, 1), (35.6, 1)]
    )
    walls += wall((2.4, 8.4), (2.4, 19.6), [(2.6, 1)])
    walls += wall((41.6, 8.4), (41.6, 19.6), [(8.6, 1)])
    walls += [(2.4, 14, 41.6, 14)]
    walls += [(x, 8.4, x, 19.6) for x in (8, 15, 22, 29, 35)]
    # Desks and cabinets in the rooms.
    furniture = [
        (1, 1, 2.6, 1.8), (8, 1, 10, 1.8), (14, 3, 15.6, 4), (20, 1, 22, 2), (24, 3.5, 26, 4.3),
        (28, 1, 30, 1.8), (34, 2, 35.5, 4), (40, 1, 42, 2.2),
        (1, 26, 3, 27), (7, 24, 8.6, 25), (13, 26, 15, 27), (19.5, 24.5, 21, 26), (26, 26, 28, 27),
        (32, 24, 34, 25), (39, 26, 42, 27),
        (3.5, 15.5, 5, 17), (10, 9.5, 12, 10.5), (17.2, 9.4, 19.8, 11), (23, 11, 25, 12.5),
        (30, 16, 32, 17.5), (36, 10, 38, 11), (9, 17, 11, 18.5), (16, 17, 18, 18.5),
        (23.5, 16.5, 26, 18), (31, 9.5, 33, 10.5), (38.5, 15.5, 40.5, 17),
    ]  # fmt: skip
    # Cabinets 0.35-0.4 m deep against the corridor walls between the doors (clear of the rounded
    # corners), so that the corridors do not look alike along their length.
    furniture += [
        # south corridor: outer wall y = 6, central block y = 8.4
        (5.5, 6, 6.7, 6.35), (11, 6, 12, 6.4), (14, 6, 15.2, 6.35), (18.5, 6, 19.5, 6.35),
        (24, 6, 25.5, 6.35), (27.5, 6, 28.3, 6.35), (32, 6, 33, 6.35), (37, 6, 38.2, 6.35),
        (42.5, 6, 43.3, 6.35),
        (7, 8.05, 8, 8.4), (12.5, 8.05, 13.5, 8.4), (23.5, 8.05, 24.5, 8.4), (27, 8.05, 28.5, 8.4),
        (34, 8.05, 35.5, 8.4), (39, 8.05, 40, 8.4),
        # north corridor: outer wall y = 22, central block y = 19.6
        (4.5, 21.65, 5.5, 22), (10.5, 21.65, 12, 22), (17.5, 21.65, 18.5, 22),
        (23.5, 21.65, 24.5, 22), (29, 21.6, 30, 22), (31, 21.65, 32, 22), (36.5, 21.65, 37.5, 22),
        (8, 19.6, 9.5, 19.95), (14, 19.6, 15.5, 19.95), (20.5, 19.6, 22, 19.95),
        (27.5, 19.6, 28.5, 19.95), (34, 19.6, 35.5, 19.95), (39.2, 19.6, 40, 19.95),
        # west corridor: outer wall x = 0, central block x = 2.4
        (0, 10, 0.35, 11), (0, 14, 0.4, 15.5), (0, 17.5, 0.35, 18.5),
        (2.05, 12.5, 2.4, 13.5), (2.05, 16, 2.4, 17),
        # east corridor: outer wall x = 44, central block x = 41.6
        (43.6, 10, 44, 11.5), (43.65, 14, 44, 15), (43.65, 17.5, 44, 18.3),
        (41.6, 11, 41.95, 12), (41.6, 14, 41.95, 15),
    ]  # fmt: skip
    for x0, y0, x1, y1 in furniture:
        walls += box(x0, y0, x1, y1)
    corners = [(1.2, 7.2), (16.2, 7.2), (16.2, 12), (20.8, 12), (20.8, 7.2), (42.8, 7.2),
               (42.8, 20.8), (1.2, 20.8)]  # fmt: skip
    return make_world("office", walls, corners, office.__doc__.splitlines()[0], corner_radius=1.0)


def corridor_loop() -> World:
    """A 40 m x 26 m ring corridor, 2.2 m wide, round a pillared hall: a 122 m loop.

    The walls have doorway niches and deeper alcoves at irregular spacings; wide doorways in the
    inner wall look into the hall (pillars and shelves), so the corridor is never featureless.
    """
    # The outer wall runs clockwise and the inner one anticlockwise, so "left" is away from the
    # corridor for both and recesses go into the walls. A depth of 0 is a doorway.
    niche, door = 0.35, 0.0
    walls: list[Segment] = []
    walls += wall(
        (0, 0), (0, 26), [(5, 1, niche), (9.5, 1.6, 2.5), (17, 1, niche), (21.5, 1.2, niche)]
    )
    walls += wall(
        (0, 26),
        (40, 26),
        [
            (4, 1, niche),
            (8.5, 1, niche),
            (14, 2, 3),
            (22, 1, niche),
            (27.5, 1, niche),
            (31, 1.6, 2),
            (36, 1, niche),
        ],
    )
    walls += wall((40, 26), (40, 0), [(6, 1, niche), (13, 1.6, 2.5), (19, 1, niche)])
    walls += wall(
        (40, 0),
        (0, 0),
        [
            (5, 1, niche),
            (11, 1, niche),
            (16.5, 2, 2.5),
            (24, 1, niche),
            (29, 1, niche),
            (35, 1.6, 2),
        ],
    )
    walls += wall(
        (2.2, 2.2), (37.8, 2.2), [(7, 1.5, door), (15, 1, niche), (22, 1.5, door), (30, 1, niche)]
    )
    walls += wall((37.8, 2.2), (37.8, 23.8), [(6, 1, niche), (14, 1.5, door)])
    walls += wall(
        (37.8, 23.8), (2.2, 23.8), [(5, 1, niche), (12, 1.5, door), (20, 1, niche), (27, 1.5, door)]
    )
    walls += wall((2.2, 23.8), (2.2, 2.2), [(8, 1.5, door), (15, 1, niche)])
    for x in (8, 16, 24, 32):
        for y in (8, 13, 18):
            walls += pillar(x, y, 0.3)
    shelves = [(10, 4.5, 14, 5.5), (26, 19.5, 30, 20.5), (18, 10, 22, 11), (4, 15, 5, 19),
               (34, 6, 35, 9)]  # fmt: skip
    # Cabinets and benches 0.35 m deep against both corridor walls, between the openings, so that
    # every few metres of corridor look different along its length.
    cabinets = [
        # south: outer wall y = 0, inner wall y = 2.2
        (1.5, 0, 2.5, 0.35), (7, 0, 8.2, 0.35), (13, 0, 14.4, 0.35), (19.5, 0, 20.3, 0.35),
        (26, 0, 27.2, 0.35), (31.5, 0, 32.3, 0.35), (37, 0, 38, 0.35),
        (4, 1.85, 5, 2.2), (12, 1.85, 13.5, 2.2), (20, 1.85, 21, 2.2), (28, 1.85, 29, 2.2),
        (35, 1.85, 36, 2.2),
        # north: outer wall y = 26, inner wall y = 23.8
        (1.5, 25.65, 2.5, 26), (10, 25.65, 11.5, 26), (17, 25.65, 18.5, 26),
        (24.5, 25.65, 25.5, 26), (33, 25.65, 34, 26), (38, 25.65, 39, 26),
        (35, 23.8, 36, 24.15), (29, 23.8, 30.5, 24.15), (21.5, 23.8, 22.5, 24.15),
        (14, 23.8, 15, 24.15), (5, 23.8, 6.5, 24.15),
        # west: outer wall x = 0, inner wall x = 2.2
        (0, 2.5, 0.35, 3.5), (0, 12, 0.35, 13.5), (0, 19, 0.35, 20), (0, 23.5, 0.35, 24.3),
        (1.85, 4, 2.2, 5), (1.85, 11, 2.2, 12), (1.85, 19, 2.2, 20.5),
        # east: outer wall x = 40, inner wall x = 37.8
        (39.65, 2.5, 40, 3.5), (39.65, 9.5, 40, 10.5), (39.65, 16, 40, 17),
        (39.65, 22.5, 40, 23.5),
        (37.8, 4, 38.15, 5), (37.8, 11.5, 38.15, 12.5), (37.8, 19, 38.15, 20),
    ]  # fmt: skip
    for x0, y0, x1, y1 in shelves + cabinets:
        walls += box(x0, y0, x1, y1)
    corners = [(1.1, 1.1), (38.9, 1.1), (38.9, 24.9), (1.1, 24.9)]
    return make_world(
        "corridor-loop", walls, corners, corridor_loop.__doc__.splitlines()[0], corner_radius=0.9
    )


def warehouse() -> World:
    """A 40 m x 30 m hall: shelf rows, pillars and pallets; a 104 m loop round the shelves.

    Open space, so many beams reach far or return nothing within range.
    """
    walls: list[Segment] = []
    walls += wall((0, 0), (0, 30), [(7, 1.2, 0.6), (20, 1.2, 0.6)])
    walls += wall((0, 30), (40, 30), [(12, 3, 1.5), (28, 3, 1.5)])
    walls += wall((40, 30), (40, 0), [(9, 1.2, 0.6)])
    walls += wall((40, 0), (0, 0), [(8, 4, 2), (21, 4, 2)])  # loading docks
    for y0 in (11, 14.5, 18):
        walls += box(11, y0, 29, y0 + 1)
    for x in (8, 16, 24, 32):
        for y in (8, 22):
            walls += box(x - 0.25, y - 0.25, x + 0.25, y + 0.25)
    pallets = [
        (1, 10, 2.2, 11),
        (1, 18, 2.2, 19.2),
        (37.8, 12, 39, 13),
        (37.8, 20, 39, 21.5),
        (14, 1, 15.2, 2),
        (30, 1, 31.5, 2.2),
        (34, 27, 40, 30),
        (6, 27.6, 8, 29),
    ]
    for x0, y0, x1, y1 in pallets:
        walls += box(x0, y0, x1, y1)
    corners = [(4, 4), (36, 4), (36, 26), (4, 26)]
    return make_world(
        "warehouse", walls, corners, warehouse.__doc__.splitlines()[0], corner_radius=2.0
    )


def long_corridor() -> World:
    """A 60 m x 6 m floor: two plain corridors 58 m long, 2 m wide, joined at the ends: 122 m.

    Almost featureless: bare walls, a handful of doorways far apart and nothing on the walls, so
    along the corridor only the doorways and the end walls (when within range) fix the position.
    """
    walls: list[Segment] = []
    walls += wall((0, 0), (60, 0), [(13, 1), (31.5, 1), (47, 1)])
    walls += wall((60, 6), (0, 6), [(17, 1), (38, 1)])
    walls += [(0, 0, 0, 6), (60, 0, 60, 6)]
    walls += wall((2, 2), (58, 2), [(24, 1)])
    walls += box(2, 2, 58, 4)[1:]
    corners = [(1, 1), (59, 1), (59, 5), (1, 5)]
    return make_world(
        "long-corridor", walls, corners, long_corridor.__doc__.splitlines()[0], corner_radius=0.9
    )


def hall() -> World:
    """A 44 m x 34 m open hall with a few pillars and stands: a 105 m loop through open space.

    Most walls are 5-20 m from the robot and the pillars and stands are sparse, so each scan holds
    few, far features, noisier the farther they are.
    """
    walls: list[Segment] = []
    walls += wall((0, 0), (44, 0), [(10, 3, 1.5), (30, 2)])
    walls += wall((44, 0), (44, 34), [(12, 2, 1)])
    walls += wall((44, 34), (0, 34), [(9, 4, 2), (27, 1.5)])
    walls += wall((0, 34), (0, 0), [(20, 2, 1)])
    for x, y in [(14, 12), (22, 17), (30, 12), (15, 23), (29, 22.5), (22, 9)]:
        walls += pillar(x, y, 0.4)
    stands = [(2, 2, 4, 3), (40, 30, 42.5, 32), (1, 26, 2, 30), (19, 31.5, 24, 33), (41, 4, 43, 6)]
    for x0, y0, x1, y1 in stands:
        walls += box(x0, y0, x1, y1)
    corners = [(6, 6), (38, 6), (38, 28), (6, 28)]
    return make_world("hall", walls, corners, hall.__doc__.splitlines()[0], corner_radius=2.0)


ROOM_WIDTH = 6.0
"""Metres along the corridor of each of the identical rooms."""


def _identical_rooms(x0: float, count: int, corridor_y: float, depth: float) -> list[Segment]:
    """``count`` identical rooms side by side from ``x0``, their doors in the wall at
    ``corridor_y``, reaching ``depth`` metres away from the corridor (negative: south of it)."""
    far = corridor_y + depth
    doors = [(ROOM_WIDTH * k + 1.5, 1.0) for k in range(count)]
    walls = wall((x0, corridor_y), (x0 + ROOM_WIDTH * count, corridor_y), doors)
    walls += [(x0 + ROOM_WIDTH * k, corridor_y, x0 + ROOM_WIDTH * k, far) for k in range(count + 1)]
    desk_near, desk_far = sorted((corridor_y + 0.4 * depth, corridor_y + 0.6 * depth))
    for k in range(count):
        left = x0 + ROOM_WIDTH * k
        walls += box(left + 3, desk_near, left + 5, desk_far)
    return walls


def repeated_rooms() -> World:
    """A 50 m x 20 m floor of 16 identical rooms off a corridor loop: a 105 m loop.

    Every room has the same door at the same place and the same desk, 6 m apart on both sides,
    so one stretch of corridor looks like the next: only the end walls tell them apart.
    """
    walls: list[Segment] = box(0, 0, 50, 20)
    walls += _identical_rooms(2, 8, 6, -6)
    walls += _identical_rooms(2, 8, 14, 6)
    walls += [(0, 6, 2, 6), (0, 14, 2, 14)]
    walls += box(2.4, 8.4, 47.6, 11.6)
    corners = [(1.2, 7.2), (48.8, 7.2), (48.8, 12.8), (1.2, 12.8)]
    return make_world(
        "repeated-rooms", walls, corners, repeated_rooms.__doc__.splitlines()[0], corner_radius=1.0
    )


def big_loop() -> World:
    """A 64 m x 34 m building: a 2.4 m corridor ring round a courtyard block, a 185 m loop.

    Doorways and niches at irregular spacings keep it matchable, but the loop is long enough for
    odometry errors to pile up to metres before it closes.
    """
    niche, door = 0.35, 0.0
    walls: list[Segment] = []
    walls += wall(
        (0, 0), (0, 34), [(4, 1, niche), (11, 1.6, 2), (19.5, 1, niche), (27, 1.2, niche)]
    )
    walls += wall(
        (0, 34),
        (64, 34),
        [(6, 1, niche), (13.5, 2, 2.5), (22, 1, niche), (33, 1, niche), (41.5, 1.6, 2),
         (50, 1, niche), (58, 1, niche)],
    )  # fmt: skip
    walls += wall((64, 34), (64, 0), [(7, 1, niche), (15, 1.6, 2.5), (26, 1, niche)])
    walls += wall(
        (64, 0),
        (0, 0),
        [(5, 1, niche), (12.5, 1, niche), (21, 2, 2.5), (30, 1, niche), (38, 1, niche),
         (47, 1.6, 2), (56, 1, niche)],
    )  # fmt: skip
    walls += wall(
        (2.4, 2.4), (61.6, 2.4), [(9, 1.5, door), (20, 1, niche), (33, 1.5, door), (47, 1, niche)]
    )
    walls += wall((61.6, 2.4), (61.6, 31.6), [(8, 1, niche), (18, 1.5, door)])
    walls += wall(
        (61.6, 31.6),
        (2.4, 31.6),
        [(7, 1, niche), (16, 1.5, door), (29, 1, niche), (40, 1.5, door), (51, 1, niche)],
    )
    walls += wall((2.4, 31.6), (2.4, 2.4), [(10, 1.5, door), (21, 1, niche)])
    # The courtyard block behind the inner wall: a few boxes seen through its doorways.
    for x0, y0, x1, y1 in [(8, 5, 12, 6), (30, 5, 31, 9), (56, 14, 58, 20), (14, 27, 19, 28),
                           (40, 26, 41, 29), (5, 12, 6, 16)]:  # fmt: skip
        walls += box(x0, y0, x1, y1)
    cabinets = [(3, 0, 4, niche), (26, 0, 27.5, niche), (44, 0, 45, niche),
                (17, 34 - niche, 18.5, 34), (37, 34 - niche, 38, 34), (0, 14, niche, 15.5),
                (64 - niche, 20, 64, 21)]  # fmt: skip
    for x0, y0, x1, y1 in cabinets:
        walls += box(x0, y0, x1, y1)
    corners = [(1.2, 1.2), (62.8, 1.2), (62.8, 32.8), (1.2, 32.8)]
    return make_world(
        "big-loop", walls, corners, big_loop.__doc__.splitlines()[0], corner_radius=1.0
    )


WORLDS: dict[str, Callable[[], World]] = {
    "office": office,
    "corridor-loop": corridor_loop,
    "warehouse": warehouse,
    "long-corridor": long_corridor,
    "hall": hall,
    "repeated-rooms": repeated_rooms,
    "big-loop": big_loop,
}
"""The built-in worlds by name."""


def get_world(name: str) -> World:
    """The built-in world called ``name``."""
    if name not in WORLDS:
        raise ValueError(f"unknown world {name!r}; choose one of {', '.join(WORLDS)}")
    return WORLDS[name]()
