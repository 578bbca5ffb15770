"""One robot's log as a team's: consecutive segments, each with odometry of its own.

What the team map is measured on with real data: the segments of one long run revisit each
other's areas as several robots of one building would, and the run's reference poses still score
every robot in one frame. Each segment's odometry is re-based to start at the origin facing a
heading of its own, as a robot switched on there would report it, so nothing of the original
odometry frame survives to tell the segments where they are relative to each other.
"""

from __future__ import annotations

import itertools

import numpy as np

from davinci.io import Scan, ScanStream
from davinci.team.se2 import compose, inverse


def rebase_odometry(stream: ScanStream, start: np.ndarray) -> ScanStream:
    """The stream with its odometry moved rigidly so that its first pose is ``start``."""
    shift = compose(np.asarray(start, dtype=np.float64), inverse(stream[0].odom_pose))
    scans = [
        Scan(scan.stamp, scan.ranges, scan.angles, compose(shift, scan.odom_pose))
        for scan in stream
    ]
    return ScanStream(stream.source, stream.max_range, stream.laser_offset, scans, stream.robot)


def split_stream(stream: ScanStream, parts: int, seed: int = 0) -> list[ScanStream]:
    """``parts`` consecutive, equally long segments named robot1..robotN, each re-based to the
    origin at a heading drawn from ``seed``."""
    if not 1 <= parts <= len(stream):
        raise ValueError(f"cannot split {len(stream)} scans into {parts} robots")
    bounds = np.linspace(0, len(stream), parts + 1).round().astype(int)
    headings = np.random.default_rng(seed).uniform(-np.pi, np.pi, parts)
    robots = []
    for number, (begin, end) in enumerate(itertools.pairwise(bounds)):
        segment = rebase_odometry(stream[begin:end], np.array([0.0, 0.0, headings[number]]))
        segment.robot = f"robot{number + 1}"
        segment.source = f"{stream.source} scans {begin}-{end - 1}"
        robots.append(segment)
    return robots
