"""Semi-real runs: a real log's scans kept, its odometry replaced by simulated faulty odometry.

A corrected (SLAM-aligned) pose per scan is the ground truth; the odometry the robot would have
reported driving that path with badly calibrated, slipping, bumping wheels is sampled from it by
:func:`davinci.sim.odometry.sample_odometry`, so the real scans meet synthetic odometry faults of a
known size.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from davinci.io.stream import Scan, ScanStream
from davinci.sim.odometry import OdometryErrors, relative_motion, sample_odometry

ENCODER_PERIOD = 0.05
"""Seconds between the synthetic encoder updates that the noise applies to (as the simulator's)."""


def turn_drive_turn(poses: np.ndarray, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A path through the (T, 3) ``poses`` in small encoder steps, and where each pose is on it.

    Between two poses the robot turns in place by ``rot1``, drives ``trans`` straight and turns by
    ``rot2`` (the decomposition of Probabilistic Robotics Table 5.5), each part in ``steps[k]``
    equal steps for the k-th of the T - 1 gaps: a path a differential drive can drive, unlike a
    straight interpolation of x, y and theta, which slides sideways.
    """
    rot1, trans, rot2 = relative_motion(poses)
    path = [poses[:1]]
    for k, count in enumerate(steps):
        x, y, theta = poses[k]
        fraction = np.arange(1, count + 1) / count
        heading = theta + rot1[k]
        along = trans[k] * fraction
        path += [
            np.column_stack([np.full(count, x), np.full(count, y), theta + rot1[k] * fraction]),
            np.column_stack(
                [x + along * np.cos(heading), y + along * np.sin(heading), np.full(count, heading)]
            ),
            np.column_stack(
                [np.full(count, x + trans[k] * np.cos(heading)),
                 np.full(count, y + trans[k] * np.sin(heading)), heading + rot2[k] * fraction]
            ),
        ]  # fmt: skip
    at_pose = np.concatenate([[0], np.cumsum(3 * np.asarray(steps))])
    return np.concatenate(path), at_pose


def with_synthetic_odometry(
    stream: ScanStream,
    truth: np.ndarray,
    errors: OdometryErrors,
    rng: np.random.Generator,
    encoder_period: float = ENCODER_PERIOD,
) -> ScanStream:
    """``stream`` with each scan's odometry pose replaced by faulty odometry along ``truth``.

    ``truth`` is (N, 4) ``stamp x y theta``, one row per scan of ``stream`` at its stamps. Between
    scans the robot drives :func:`turn_drive_turn` in steps of about ``encoder_period`` seconds,
    so the per-step noise of Table 5.6 accumulates as a robot's encoders' would; the odometry
    starts at the first true pose.
    """
    truth = np.asarray(truth, dtype=np.float64)
    stamps = stream.stamps()
    if truth.shape != (len(stream), 4) or not np.allclose(truth[:, 0], stamps, atol=1e-6):
        raise ValueError(
            f"ground truth must be one stamp x y theta row per scan ({len(stream)}) at the scan "
            f"stamps, got shape {truth.shape}"
        )
    steps = np.maximum(1, np.round(np.diff(stamps) / (3 * encoder_period))).astype(int)
    path, at_scan = turn_drive_turn(truth[:, 1:], steps)
    odometry = sample_odometry(path, errors, rng)[at_scan]
    scans = [
        Scan(scan.stamp, scan.ranges, scan.angles, odometry[i]) for i, scan in enumerate(stream)
    ]
    return replace(stream, scans=scans, source=f"{stream.source} with synthetic odometry")
