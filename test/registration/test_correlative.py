"""The global scan-to-map matcher on the real Intel map and on synthetic rooms.

Intel: the map is rendered at the reference poses without the held-out scans (test/conftest.py),
so a held-out scan's reference pose is where it must be found. Targets (issue 12): within
0.10 m / 2 deg, and a scan that does not say where it is gives None, not a wrong pose.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_maps import ANGLES, CORRIDOR_POSES, CORRIDOR_WALLS, corridor_scan, room_map
from testpaths import FR079_LOG

from davinci.io import Scan, ScanStream, open_scan_stream
from davinci.registration import SCAN_TUNING, GlobalMatcher, Match, Refusal, scan_points
from davinci.sim.raycast import cast_rays
from davinci.sim.world import box

TOLERANCE_M, TOLERANCE_RAD = 0.10, math.radians(2.0)


def pose_error(found: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    turn = (found[2] - truth[2] + math.pi) % (2 * math.pi) - math.pi
    return float(np.hypot(*(found[:2] - truth[:2]))), abs(turn)


def points_of(scan: Scan, stream: ScanStream) -> np.ndarray:
    return scan_points(scan.ranges, scan.angles, stream.max_range, stream.laser_offset)


@pytest.fixture(scope="module")
def intel(intel_reference_map):
    return intel_reference_map, GlobalMatcher(intel_reference_map.map, **SCAN_TUNING)


def test_held_out_scans_are_found_anywhere_on_the_map_or_refused(intel) -> None:
    reference, matcher = intel
    queries = reference.held_out[::4]  # 23 scans spread over the whole log
    found = wrong = 0
    for scan, truth in queries:
        match = matcher.match(points_of(scan, reference.stream))
        if match is None:
            continue
        distance, turn = pose_error(match.pose, truth)
        if distance <= TOLERANCE_M and turn <= TOLERANCE_RAD:
            found += 1
            assert 0.6 <= match.score <= 1.0
            assert np.all(np.linalg.eigvalsh(match.covariance) > 0)
            assert math.sqrt(match.covariance[0, 0]) < 0.1
        else:
            wrong += 1
    assert wrong == 0, "a wrong pose was reported instead of a failure"
    assert found >= 0.95 * len(queries) - 1, f"found {found} of {len(queries)}"


def test_a_hint_limits_the_search(intel) -> None:
    reference, matcher = intel
    scan, truth = reference.held_out[30]
    points = points_of(scan, reference.stream)
    near = truth + np.array([0.3, -0.2, 0.1])
    match = matcher.match(points, hint=(near, 0.5, 0.3))
    assert match is not None
    distance, turn = pose_error(match.pose, truth)
    assert distance <= TOLERANCE_M and turn <= TOLERANCE_RAD
    # The right place but headings a quarter turn away from the true one: nothing fits there.
    turned = truth + np.array([0.0, 0.0, math.pi / 2])
    assert matcher.match(points, hint=(turned, 0.5, 0.2)) is None


def test_a_scan_from_another_building_is_refused(intel) -> None:
    _, matcher = intel
    freiburg = open_scan_stream(FR079_LOG)
    for scan in freiburg[::600]:  # 8 scans over the whole Freiburg 079 log
        assert matcher.match(points_of(scan, freiburg)) is None


def test_too_few_or_structureless_points_are_refused(intel) -> None:
    _, matcher = intel
    assert matcher.match(np.array([[1.0, 0.0], [0.0, 1.0]])) is None
    ring = 25.0 * np.column_stack([np.cos(ANGLES), np.sin(ANGLES)])  # nothing is this far away
    assert matcher.match(ring) is None


def test_a_symmetric_room_is_ambiguous_without_a_hint_and_found_with_one() -> None:
    walls = np.array(box(0.0, 0.0, 8.0, 5.0))
    poses = np.array([[2.0, 2.5, 0.0], [6.0, 2.5, math.pi], [4.0, 1.5, 1.0]])
    occupancy, _ = room_map(walls, poses)
    matcher = GlobalMatcher(occupancy)
    truth = np.array([3.0, 2.0, 0.4])
    ranges = cast_rays(truth[None], ANGLES, walls, 30.0)[0]
    points = scan_points(ranges, ANGLES, 80.0)
    # The room turned by half a turn about its centre looks the same from (5, 3, 0.4 + pi).
    assert matcher.match(points) is None
    match = matcher.match(points, hint=(truth + np.array([0.2, 0.2, 0.2]), 0.5, 0.5))
    assert match is not None
    distance, turn = pose_error(match.pose, truth)
    assert distance <= 0.05 and turn <= math.radians(1.0)


def test_an_asymmetric_room_is_found_without_a_hint_also_on_a_rotated_grid() -> None:
    walls = np.array([*box(0.0, 0.0, 8.0, 5.0), *box(5.0, 3.0, 6.0, 4.0)])
    poses = np.array([[2.0, 2.5, 0.0], [6.0, 1.5, math.pi], [2.0, 4.0, -1.0]])
    occupancy, _ = room_map(walls, poses)
    truth = np.array([3.0, 1.5, 2.0])
    points = scan_points(cast_rays(truth[None], ANGLES, walls, 30.0)[0], ANGLES, 80.0)
    match = GlobalMatcher(occupancy).match(points)
    assert match is not None
    distance, turn = pose_error(match.pose, truth)
    assert distance <= 0.05 and turn <= math.radians(1.0)
    assert match.score > 0.7  # the map saw the inner box from three poses only
    # The same cells on a grid whose origin is turned: the answer stays in the map frame.
    yaw = 0.3
    origin = (1.0, -2.0, yaw)
    rotated = type(occupancy)(occupancy.data, occupancy.resolution, origin)
    turn_by = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    moved = np.array(origin[:2]) + turn_by @ (truth[:2] - np.array(occupancy.origin[:2]))
    match = GlobalMatcher(rotated).match(points)
    assert match is not None
    distance, turn = pose_error(match.pose, np.array([*moved, truth[2] + yaw]))
    assert distance <= 0.05 and turn <= math.radians(1.0)


def test_a_featureless_corridor_is_refused_with_its_uncertainty_along_the_corridor() -> None:
    walls = CORRIDOR_WALLS
    occupancy, _ = room_map(walls, CORRIDOR_POSES)
    matcher = GlobalMatcher(occupancy, **SCAN_TUNING)
    truth = np.array([20.0, 1.0, 0.05])
    points = corridor_scan(walls, truth)
    # Anywhere on the map: poses metres apart along the corridor fit as well.
    anywhere = matcher.locate(points)
    assert isinstance(anywhere, Refusal) and anywhere.reason.startswith("ambiguous"), anywhere
    # Near a hint, no distinct rival: the covariance says the corridor's axis is unknown.
    near = matcher.locate(points, hint=(truth + np.array([0.1, 0.05, 0.02]), 0.3, 0.2))
    assert isinstance(near, Refusal) and "position standard deviation" in near.reason, near
    sd, along = near.match.position_sd()
    assert sd > 3 * SCAN_TUNING["max_position_sd"]
    assert abs(along[0]) > 0.99  # along x, the corridor's axis
    across = math.sqrt(near.match.covariance[1, 1])
    assert across < 0.03 and near.match.heading_sd() < SCAN_TUNING["max_heading_sd"]
    # The lenient default tuning (submaps) does not refuse, but still reports the doubt.
    loose = GlobalMatcher(occupancy).match(points, hint=(truth, 0.3, 0.2))
    assert loose is not None and loose.position_sd()[0] > across


def test_a_corridor_with_a_cabinet_in_view_is_found_with_a_small_covariance() -> None:
    walls = np.array([*CORRIDOR_WALLS, *box(23.0, 1.6, 23.5, 2.0)])
    occupancy, _ = room_map(walls, CORRIDOR_POSES)
    truth = np.array([20.0, 1.0, 0.05])
    match = GlobalMatcher(occupancy, **SCAN_TUNING).locate(corridor_scan(walls, truth))
    assert isinstance(match, Match), match
    distance, turn = pose_error(match.pose, truth)
    assert distance <= 0.05 and turn <= math.radians(1.0)
    assert match.position_sd()[0] <= SCAN_TUNING["max_position_sd"]


def test_scan_points_keep_returns_and_apply_the_laser_offset() -> None:
    ranges = np.array([1.0, 80.0, np.nan, 2.0])
    angles = np.array([0.0, 0.5, 1.0, math.pi / 2])
    points = scan_points(ranges, angles, 80.0, laser_offset=(0.2, 0.1, math.pi / 2))
    np.testing.assert_allclose(points, [[0.2, 1.1], [-1.8, 0.1]], atol=1e-12)


def test_bad_input_is_named() -> None:
    walls = np.array(box(0.0, 0.0, 4.0, 3.0))
    occupancy, _ = room_map(walls, np.array([[2.0, 1.5, 0.0]]))
    with pytest.raises(ValueError, match="unknown matcher tuning"):
        GlobalMatcher(occupancy, sigmaa=0.1)
    matcher = GlobalMatcher(occupancy)
    with pytest.raises(ValueError, match="points must be finite"):
        matcher.match(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="min_score"):
        matcher.match(np.zeros((5, 2)), min_score=2.0)
    blank = type(occupancy)(np.zeros_like(occupancy.data), 0.05, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="no occupied cells"):
        GlobalMatcher(blank)
