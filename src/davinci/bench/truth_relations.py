"""Kümmerle-style relations from a ground-truth trajectory, by a fixed rule.

Kümmerle et al. 2009 score a SLAM trajectory on relative poses between chosen pairs of scans:
mostly pairs a few seconds apart (the local alignment) and some pairs where the robot came back
after a long time (the loop closures, the global shape). With a ground truth these pairs can be
chosen by rule instead of by hand, the same for every run of a case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from davinci.eval.poses import relative_poses
from davinci.eval.relations import RELATION_FIELDS

LOCAL_SECONDS = 3.0
"""A local relation pairs a scan with the first scan at least this much later."""
LOCAL_EVERY = 5
"""Every this many scans starts a local relation."""
LOOP_SECONDS = 60.0
"""A loop relation's ends are at least this far apart in time..."""
LOOP_RADIUS = 2.0
"""...and at most this far apart in space (metres), the robot back where it was."""
LOOP_EVERY = 10
"""Every this many scans that have a return is the start of a loop relation."""


def ground_truth_relations(truth: np.ndarray) -> np.ndarray:
    """(K, 8) relations ``t1 t2 x y z roll pitch yaw`` between scans of the (N, 4) ``truth``.

    Local: scan ``i`` (every LOCAL_EVERY-th) and the first scan LOCAL_SECONDS or more after it.
    Loop: scan ``i`` (every LOOP_EVERY-th of those with a return) and, among the scans at least
    LOOP_SECONDS later, the one nearest to it, if within LOOP_RADIUS. Relative poses are
    ``x_i^-1 (+) x_j`` of the true poses, the layout of intel.relations.
    """
    truth = np.asarray(truth, dtype=np.float64)
    stamps, poses = truth[:, 0], truth[:, 1:]
    pairs = []
    for i in range(0, len(truth), LOCAL_EVERY):
        j = int(np.searchsorted(stamps, stamps[i] + LOCAL_SECONDS))
        if j < len(truth):
            pairs.append((i, j))
    loops = []
    for i in range(len(truth)):
        later = np.flatnonzero(stamps >= stamps[i] + LOOP_SECONDS)
        if len(later) == 0:
            break
        distance = np.hypot(*(poses[later, :2] - poses[i, :2]).T)
        if distance.min() <= LOOP_RADIUS:
            loops.append((i, int(later[np.argmin(distance)])))
    pairs += loops[::LOOP_EVERY]
    first, second = np.array(pairs, dtype=int).reshape(-1, 2).T
    relative = relative_poses(poses[first], poses[second])
    zeros = np.zeros(len(first))
    return np.column_stack(
        [stamps[first], stamps[second], relative[:, 0], relative[:, 1], zeros, zeros, zeros,
         relative[:, 2]]
    )  # fmt: skip


def write_relations(path: str | Path, relations: np.ndarray) -> None:
    """Write (K, 8) relations in the intel.relations layout (read by eval.load_relations)."""
    header = " ".join(RELATION_FIELDS)
    np.savetxt(path, relations, fmt="%.6f", header=header)
