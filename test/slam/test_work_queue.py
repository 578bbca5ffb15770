"""Particles handed to threads from a shared counter: each taken once, results to the bit."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.slam.config import SlamConfig
from davinci.slam.island import Island, IslandFilter
from davinci.slam.likelihood_field import usable_beams
from davinci.slam.scan_matcher import match_particles, match_taken
from davinci.slam.work_queue import shared_counter, take_next


@njit(nogil=True)
def _take_all(counter, takers, taker, sums):
    """Take indices until none is left, adding ``taker`` to each one's ``takers`` row and
    summing square roots into its ``sums`` row (some work, so that the two threads overlap)."""
    while True:
        index = take_next(counter)
        if index >= len(takers):
            return
        takers[index] += taker
        for step in range(500):
            sums[index] += np.sqrt(step + index)


def test_two_threads_take_every_index_exactly_once():
    count, counter = 50000, shared_counter()
    takers, sums = np.zeros(count, dtype=np.int64), np.zeros(count)
    _take_all(shared_counter(), takers[:1].copy(), 1, sums[:1].copy())  # compiled before racing
    with ThreadPoolExecutor(2) as threads:
        jobs = [threads.submit(_take_all, counter, takers, taker, sums) for taker in (1, 2)]
        for job in jobs:
            job.result()
    taken_by = np.unique(takers)
    assert list(taken_by) == [1, 2]  # both took some; none missed (0) or taken twice (3)
    assert counter[0] == count + 2  # each thread took one past the end, then stopped


def test_climbs_shared_between_threads_are_the_climbs_on_one():
    scans = open_scan_stream(INTEL_LOG)[:30]
    config = SlamConfig(particles=9, resolution=0.05, seed=4)
    island = Island.starting_at(scans[0].odom_pose, config.particles)
    mapper = IslandFilter(
        island, config, scans.max_range, scans.laser_offset, np.random.default_rng(4)
    )
    for scan in scans[:-1]:
        mapper.process(scan)
    hits, directions = usable_beams(scans[-1].ranges, scans[-1].angles, scans.max_range, 30.0, 0)
    starts = island.poses + np.random.default_rng(1).normal(0.0, [0.08, 0.08, 0.04], (9, 3))
    climbs = (
        island.maps.tables,
        island.maps.tiles,
        np.array(island.geometry.to_list()),
        starts,
        scans.laser_offset,
        hits,
        directions,
        mapper.match_params,
        mapper.steps,
        config.refinements,
    )
    alone, alone_scores = match_particles(*climbs)
    shared, shared_scores = np.full_like(starts, np.nan), np.full(9, np.nan)
    counter = shared_counter()
    with ThreadPoolExecutor(2) as threads:
        jobs = [
            threads.submit(match_taken, *climbs, counter, shared, shared_scores) for _ in range(2)
        ]
        for job in jobs:
            job.result()
    np.testing.assert_array_equal(shared, alone)
    np.testing.assert_array_equal(shared_scores, alone_scores)
    assert np.abs(alone - starts).max() > 0.01  # the climbs did move the particles
