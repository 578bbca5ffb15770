"""Particle paths as a shared head and per-particle tails: the same paths as full arrays."""

import numpy as np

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
