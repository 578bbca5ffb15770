"""Revisit consistency: a path that puts walls where earlier visits saw them scores better."""

from __future__ import annotations

import numpy as np
import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.eval.revisits import revisit_score
from davinci.io import open_scan_stream
from davinci.io.trajectory import read_trajectory


@pytest.fixture(scope="module")
def intel():
    return open_scan_stream(INTEL_LOG), read_trajectory(INTEL_REFERENCE)


def scored(stream, trajectory):
    return revisit_score(stream.scans, trajectory, stream.laser_offset, stream.max_range)


def test_a_path_scaled_by_one_percent_scores_worse(intel) -> None:
    # Weakly: the nearest other visit's return is mostly seen from close by, where a scale error
    # moves both ends alike; it still costs a millimetre at the median.
    stream, reference = intel
    scaled = reference.copy()
    centre = reference[:, 1:3].mean(axis=0)
    scaled[:, 1:3] = centre + 0.99 * (reference[:, 1:3] - centre)
    original, shrunk = scored(stream, reference), scored(stream, scaled)
    assert original.median < 0.012  # a few millimetres: the SICK's range noise and the cells
    assert shrunk.median > original.median + 0.001


def test_a_loop_closed_one_degree_off_scores_worse(intel) -> None:
    stream, reference = intel
    bent = reference.copy()
    half = len(reference) // 2
    pivot, turn = reference[half, 1:3], np.radians(1.0)
    cos, sin = np.cos(turn), np.sin(turn)
    offsets = reference[half:, 1:3] - pivot
    bent[half:, 1] = pivot[0] + cos * offsets[:, 0] - sin * offsets[:, 1]
    bent[half:, 2] = pivot[1] + sin * offsets[:, 0] + cos * offsets[:, 1]
    bent[half:, 3] += turn
    original, wrong = scored(stream, reference), scored(stream, bent)
    assert wrong.median > original.median + 0.002
    assert wrong.p90 > original.p90 + 0.01


def test_a_run_that_never_comes_back_is_named(intel) -> None:
    stream = intel[0]
    first, last = stream.scans[0], stream.scans[-1]
    apart = np.array([[first.stamp, 0.0, 0.0, 0.0], [last.stamp, 1000.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="never comes back"):
        revisit_score([first, last], apart, stream.laser_offset, stream.max_range)


def test_scans_without_a_pose_are_named(intel) -> None:
    stream, reference = intel
    with pytest.raises(ValueError, match="no scan has a trajectory pose"):
        scored(stream, reference[:2] + np.array([1e6, 0.0, 0.0, 0.0]))
