"""Planar transforms and local submaps."""

from __future__ import annotations

import numpy as np

from davinci.io import ScanStream
from davinci.team.config import TeamConfig
from davinci.team.se2 import compose, inverse, relative, transform_points
from davinci.team.split import rebase_odometry, split_stream
from davinci.team.submaps import submap_at, submap_centres, voxel_points


def test_compose_inverse_and_relative_agree() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.uniform(-3, 3, (2, 20, 3))  # headings within [-pi, pi), as compose gives them
    assert np.allclose(compose(a, inverse(a)), 0, atol=1e-12)
    assert np.allclose(compose(a, relative(a, b)), b, atol=1e-12)
    point = np.array([[1.0, 2.0]])
    assert np.allclose(transform_points(a[0], point), compose(a[0], [1.0, 2.0, 0.0])[:2])


def test_voxel_points_keep_one_point_per_voxel() -> None:
    points = np.array([[0.01, 0.01], [0.02, 0.03], [0.5, 0.5], [0.51, 0.52], [-0.05, 0.0]])
    kept = voxel_points(points, 0.1)
    assert kept.tolist() == [[0.01, 0.01], [0.5, 0.5], [-0.05, 0.0]]


def test_split_robots_start_at_the_origin_with_their_own_heading(
    intel_stream: ScanStream,
) -> None:
    robots = split_stream(intel_stream, 3, seed=4)
    assert [robot.robot for robot in robots] == ["robot1", "robot2", "robot3"]
    assert sum(len(robot) for robot in robots) == len(intel_stream)
    headings = [robot[0].odom_pose[2] for robot in robots]
    assert len(set(np.round(headings, 6))) == 3
    for robot in robots:
        assert np.allclose(robot[0].odom_pose[:2], 0.0)
        # A rigid move: every step of the odometry is what it was.
        original = intel_stream.odom_poses()
        first = [s.stamp for s in intel_stream].index(robot[0].stamp)
        steps = relative(robot.odom_poses()[:-1], robot.odom_poses()[1:])
        before = relative(
            original[first : first + len(robot) - 1], original[first + 1 : first + len(robot)]
        )
        assert np.allclose(steps, before, atol=1e-9)
    moved = rebase_odometry(robots[0], np.array([1.0, 2.0, 0.5]))
    assert np.allclose(moved[0].odom_pose, [1.0, 2.0, 0.5])


def test_a_submap_is_the_scans_round_its_centre_in_the_centre_frame(
    intel_stream: ScanStream,
) -> None:
    config = TeamConfig()
    stream = intel_stream[:60]
    path = stream.odom_poses()
    submap = submap_at(stream, path, 30, config)
    assert submap.centre == 30
    assert 100 < len(submap.points) <= config.max_points
    # The same scans seen from a frame moved rigidly give the same submap.
    shifted = compose(np.array([3.0, -1.0, 1.0]), path)
    again = submap_at(stream, shifted, 30, config)
    assert np.allclose(np.sort(again.points, axis=0), np.sort(submap.points, axis=0), atol=1e-9)
    assert submap_centres(300, 20, config) == list(range(10, 290, 20))
    assert submap_centres(5, 20, config) == [2]
