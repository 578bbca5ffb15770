"""Particle paths as a shared head and per-particle tails: the same paths as full arrays."""

import numpy as np
import pytest

from davinci.slam.paths import TAIL_CAPACITY, ParticlePaths


def run(paths, reference, rng, scans, particles):
    for _ in range(scans):
        poses = rng.standard_normal((particles, 3))
        paths.append(poses)
        reference = np.concatenate([reference, poses[:, None]], axis=1)
        # A resampling every scan, copied one particle after the other as IslandFilter does.
        for target, source in enumerate(np.sort(rng.integers(0, particles, particles))):
            paths.copy(source, target)
            reference[target] = reference[source]
    return reference


def test_paths_come_back_whole_after_resamplings():
    rng = np.random.default_rng(4)
    start = rng.standard_normal((5, 7, 3))
    paths = ParticlePaths(start)
    reference = run(paths, start, rng, 500, 5)
    assert len(paths) == 507
    np.testing.assert_array_equal(paths.of(np.arange(5)), reference)
    np.testing.assert_array_equal(paths.of(np.array([3])), reference[[3]])


def test_paths_that_share_their_past_store_it_once():
    rng = np.random.default_rng(5)
    particles, scans = 20, 2000
    paths = ParticlePaths(np.zeros((particles, 0, 3)))
    run(paths, np.zeros((particles, 0, 3)), rng, scans, particles)
    # One path of 2000 poses (24 bytes each, in a buffer at most twice as long) plus short tails,
    # not 20 whole paths (0.96 MB).
    assert paths.nbytes < 2 * scans * 24 + 4 * particles * TAIL_CAPACITY * 24


def test_lineages_count_the_distinct_ancestors_at_a_pose():
    rng = np.random.default_rng(6)
    particles = 6
    paths = ParticlePaths(np.zeros((particles, 0, 3)))
    # 300 scans: the oldest poses have moved to the shared head by now.
    reference = run(paths, np.zeros((particles, 0, 3)), rng, 300, particles)
    counts = [paths.lineages(index) for index in range(300)]
    assert counts == [len(np.unique(reference[:, index], axis=0)) for index in range(300)]
    assert counts[0] == 1  # a resampling every scan leaves one ancestor far back
    assert counts[-1] > 1  # and the last scan's particles are not all copies of one yet


def test_a_copy_joins_two_lineages_from_then_on_back():
    paths = ParticlePaths(np.zeros((3, 0, 3)))
    paths.append(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
    paths.append(np.array([[0.0, 1, 0], [1, 1, 0], [2, 1, 0]]))
    assert [paths.lineages(0), paths.lineages(1)] == [3, 3]
    paths.copy(0, 2)
    assert [paths.lineages(0), paths.lineages(1)] == [2, 2]
    paths.append(np.array([[0.0, 2, 0], [1, 2, 0], [2, 2, 0]]))
    assert [paths.lineages(1), paths.lineages(2)] == [2, 3]
    with pytest.raises(IndexError, match="pose 3 of paths 3 long"):
        paths.lineages(3)
