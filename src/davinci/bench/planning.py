"""Global planning on the Intel map at 0.05 m: correctness against an independent shortest path,
planning time, the library search measured against the compiled A*, and a batch of 100 plans.

For random start/goal pairs among the map's known cells: every plan must be collision-free in the
inflated map (checked by dense sampling of the path, not by the planner's own traversal), its
length within 2 % (plus one cell) of scipy.sparse.csgraph.dijkstra on the same 8-connected grid,
and every pair dijkstra cannot connect (or whose end is blocked) must be refused with a reason.
"""

from __future__ import annotations

import itertools
import math
import os
import statistics
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from davinci.bench.reference_map import cached_map_at_poses
from davinci.maps import OccupancyMap, read_map_server
from davinci.planning import Costmap, PlanningError, inflate, make_plan

DATASETS = Path(__file__).resolve().parents[4] / "shared" / "datasets" / "intel"
RADIUS = 0.2
LENGTH_TOLERANCE = 0.02
PAIRS = 1000
BATCH = 100
TARGETS = "median <= 50 ms, p99 <= 200 ms per plan; 100 plans in one batch request <= 2 s"


def intel_map(cache_dir: Path | None = None) -> OccupancyMap:
    """The Intel map at 0.05 m from the reference poses (davinci.bench.reference_map), cached."""
    cache = cache_dir or Path(tempfile.gettempdir()) / "davinci-intel-reference-map"
    return read_map_server(
        cached_map_at_poses(cache, DATASETS / "intel-raw.clf", DATASETS / "intel-reference.txt")
    )


def grid_graph(blocked: np.ndarray, length_only: bool = True) -> coo_matrix:
    """The 8-connected grid of free cells as a sparse graph (node = row * width + col): steps of
    1 and sqrt 2 cells, a diagonal only where both cells beside it are free."""
    height, width = blocked.shape
    free = ~blocked
    index = np.arange(height * width).reshape(height, width)
    rows, cols, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        here = (slice(0, height - dr), slice(max(0, -dc), width - max(0, dc)))
        there = (slice(dr, height), slice(max(0, dc), width - max(0, -dc)))
        ok = free[here] & free[there]
        if dr and dc:  # the cells beside a diagonal step: (r, c + dc) and (r + dr, c)
            ok &= free[here[0], there[1]] & free[there[0], here[1]]
        ia, ib = index[here][ok], index[there][ok]
        step = math.sqrt(2.0) if dr and dc else 1.0
        rows += [ia, ib]
        cols += [ib, ia]
        weights += [np.full(len(ia), step)] * 2
    n = height * width
    return coo_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()


def collision_free(costmap: Costmap, blocked: np.ndarray, points: np.ndarray) -> bool:
    """Every point every 1/10 cell along the polyline lies in a free cell."""
    step = costmap.resolution / 10
    samples = [points[:1]]
    for a, b in itertools.pairwise(points):
        count = max(1, math.ceil(float(np.hypot(*(b - a))) / step))
        samples.append(a + (np.arange(1, count + 1)[:, None] / count) * (b - a))
    cells = costmap.cells_of(np.concatenate(samples))
    inside = (
        (cells >= 0).all(axis=1)
        & (cells[:, 0] < blocked.shape[1])
        & (cells[:, 1] < blocked.shape[0])
    )
    return bool(inside.all() and not blocked[cells[:, 1], cells[:, 0]].any())


def random_pairs(occ_map: OccupancyMap, count: int, seed: int) -> np.ndarray:
    """(count, 2, 2) start and goal points, uniform over the map's free cells (so some lie in
    the inflation of obstacles, and some in free pockets no path reaches)."""
    rng = np.random.default_rng(seed)
    rows, cols = np.nonzero(occ_map.data == 0)
    chosen = rng.integers(0, len(rows), size=2 * count)
    cells = np.column_stack((cols[chosen], rows[chosen])) + rng.random((2 * count, 2))
    return occ_map.grid_to_world(cells).reshape(count, 2, 2)


@dataclass
class Checked:
    planned: int = 0
    refused: dict[str, int] = field(default_factory=dict)
    collisions: int = 0
    too_long: int = 0
    wrongly_refused: int = 0
    wrongly_planned: int = 0
    worst_ratio: float = 0.0
    seconds: list[float] = field(default_factory=list)
    planned_seconds: list[float] = field(default_factory=list)

    @property
    def correct(self) -> bool:
        return not (
            self.collisions or self.too_long or self.wrongly_refused or self.wrongly_planned
        )


def check_pairs(costmap: Costmap, pairs: np.ndarray) -> Checked:
    """Plan every pair and check it against dijkstra on the same grid (see the module doc)."""
    blocked = costmap.blocked(False)
    graph = grid_graph(blocked)
    width = blocked.shape[1]
    checked = Checked()
    for start, goal in pairs:
        began = time.perf_counter()
        try:
            plan = make_plan(costmap, start, goal)
        except PlanningError as error:
            plan, reason = None, error.reason
        checked.seconds.append(time.perf_counter() - began)
        (sc, sr), (gc, gr) = costmap.cells_of(np.array([start, goal]))
        possible = not (blocked[sr, sc] or blocked[gr, gc])
        shortest = math.inf
        if possible:
            limit = np.inf if plan is None else 1.5 * plan.length / costmap.resolution + 2
            distances = dijkstra(graph, indices=sr * width + sc, limit=limit)
            shortest = distances[gr * width + gc] * costmap.resolution
        if plan is None:
            checked.refused[reason] = checked.refused.get(reason, 0) + 1
            checked.wrongly_refused += math.isfinite(shortest)
            continue
        checked.planned += 1
        checked.planned_seconds.append(checked.seconds[-1])
        checked.wrongly_planned += not math.isfinite(shortest)
        checked.collisions += not collision_free(costmap, blocked, plan.points)
        slack = LENGTH_TOLERANCE * shortest + math.sqrt(2) * costmap.resolution
        checked.too_long += plan.length > shortest + slack
        if shortest > 1.0:
            checked.worst_ratio = max(checked.worst_ratio, plan.length / shortest)
    return checked


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def library_search_ms(costmap: Costmap, pairs: np.ndarray, count: int = 50) -> list[float]:
    """Milliseconds of scipy.sparse.csgraph.dijkstra answering a query from each of the first
    ``count`` free starts of ``pairs`` (the graph built once, predecessors kept for the path)."""
    blocked = costmap.blocked(False)
    graph, width = grid_graph(blocked), blocked.shape[1]
    starts = costmap.cells_of(pairs[:, 0])
    free = starts[~blocked[starts[:, 1], starts[:, 0]]][:count]
    times = []
    for sc, sr in free:
        began = time.perf_counter()
        dijkstra(graph, indices=sr * width + sc, return_predecessors=True)
        times.append(1000 * (time.perf_counter() - began))
    return times


def run() -> str:
    from davinci.bench.planning_service import batch_seconds  # ROS: only when benchmarking

    occ_map = intel_map()
    began = time.perf_counter()
    costmap = inflate(occ_map, RADIUS)
    inflate_ms = 1000 * (time.perf_counter() - began)
    pairs = random_pairs(occ_map, PAIRS, seed=0)
    check_pairs(costmap, pairs[:3])  # compile the numba kernels outside the timings
    checked = check_pairs(costmap, pairs)
    all_ms = [1000 * seconds for seconds in checked.seconds]
    planned_ms = [1000 * seconds for seconds in checked.planned_seconds]
    library_ms = library_search_ms(costmap, pairs)
    batch = batch_seconds(occ_map, random_pairs(occ_map, BATCH, seed=2))
    load = os.getloadavg()[0]
    refused = ", ".join(f"{reason} {count}" for reason, count in sorted(checked.refused.items()))
    rows = [
        ("costmap inflation (one distance transform)", f"{inflate_ms:.0f} ms"),
        ("plans made / refused", f"{checked.planned} / {len(pairs) - checked.planned} ({refused})"),
        ("paths entering an inflated cell", f"{checked.collisions}"),
        (
            "paths longer than dijkstra + 2 % (+ one cell)",
            f"{checked.too_long} (worst length / dijkstra {checked.worst_ratio:.3f})",
        ),
        (
            "wrongly refused / wrongly planned",
            f"{checked.wrongly_refused} / {checked.wrongly_planned}",
        ),
        (
            "time per request, median / p99 (all)",
            f"{percentile(all_ms, 50):.1f} / {percentile(all_ms, 99):.1f} ms",
        ),
        (
            "time per plan made, median / p99",
            f"{percentile(planned_ms, 50):.1f} / {percentile(planned_ms, 99):.1f} ms",
        ),
        (
            "scipy.sparse.csgraph.dijkstra, one query from a free start, median / p99 (50)",
            f"{percentile(library_ms, 50):.1f} / {percentile(library_ms, 99):.1f} ms",
        ),
        (
            f"{BATCH} plans in one /davinci/make_plans call, median / best of {len(batch.wall)}",
            f"{statistics.median(batch.wall):.2f} / {min(batch.wall):.2f} s ({batch.planned} "
            f"planned; first call, inflating: {batch.first:.2f} s)",
        ),
        (
            "server CPU seconds per batch call, median (2 threads search)",
            f"{statistics.median(batch.server_cpu):.2f} s",
        ),
        ("machine load average (1 min) at the end, on 2 cores", f"{load:.1f}"),
    ]
    table = "\n".join(f"| {name} | {value} |" for name, value in rows)
    return f"""## Global planning (Intel map, 0.05 m)

`davinci.bench.planning`: {PAIRS} random start/goal pairs over the free cells of the Intel map
({occ_map.width} x {occ_map.height} cells, mapped at the reference poses), robot radius {RADIUS} m;
the batch goes to the server started with roslaunch, over ROS. Targets: {TARGETS}.

| measure | value |
|---|---|
{table}
"""
