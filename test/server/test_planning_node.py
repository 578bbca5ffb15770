"""/davinci/make_plan and /davinci/make_plans of the server as roslaunch starts it, on the Intel
map (seeded into its registry), over a real roscore."""

from __future__ import annotations

import numpy as np
import pytest
import rospy
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.bench.planning import random_pairs
from davinci.bench.planning_service import call_batch, pose_stamped, served
from davinci.bench.reference_map import cached_map_at_poses
from davinci.maps import read_map_server
from davinci.ros.convert import path_points
from davinci.srv import MakePlan, MakePlans

START, GOAL = (12.7, -8.5), (3.5, -20.8)


@pytest.fixture(scope="module")
def intel_server(ros_test_node, tmp_path_factory):
    occ_map = read_map_server(
        cached_map_at_poses(tmp_path_factory.mktemp("intel"), INTEL_LOG, INTEL_REFERENCE)
    )
    with served(occ_map) as server:
        yield occ_map, server


def make_plan(**fields):
    return rospy.ServiceProxy("/davinci/make_plan", MakePlan)(**fields)


def test_make_plan_answers_a_path_in_the_map_frame(intel_server) -> None:
    answer = make_plan(start=pose_stamped(*START), goal=pose_stamped(*GOAL, 1.0), robot="robot1")
    assert answer.success, answer.message
    assert answer.plan.header.frame_id == "map" and answer.version == 1
    points = path_points(answer.plan)
    assert np.allclose(points[0], START) and np.allclose(points[-1], GOAL)
    assert answer.length == pytest.approx(np.hypot(*np.diff(points, axis=0).T).sum(), rel=1e-6)
    q = answer.plan.poses[-1].pose.orientation
    assert 2 * np.arctan2(q.z, q.w) == pytest.approx(1.0, abs=1e-6)
    # ~robot_radii (robot1:0.2,wide:0.45) sets a robot's footprint; a request's radius overrides it.
    wide = make_plan(start=pose_stamped(*START), goal=pose_stamped(*GOAL), robot="wide")
    override = make_plan(
        start=pose_stamped(*START), goal=pose_stamped(*GOAL), robot="robot1", radius=0.45
    )
    assert (wide.success, wide.length, wide.reason) == (
        override.success,
        override.length,
        override.reason,
    )
    assert (wide.success, wide.length) != (answer.success, answer.length)


@pytest.mark.parametrize(
    ("fields", "reason", "words"),
    [
        ({"map_name": "nowhere"}, "map_unknown", "no map named 'nowhere'"),
        ({"goal": pose_stamped(100.0, 100.0)}, "goal_outside_map", "off the map"),
        ({"version": 7}, "map_unknown", "has no version 7"),
    ],
)
def test_make_plan_refusals_name_the_reason(intel_server, fields, reason, words) -> None:
    request = {"start": pose_stamped(*START), "goal": pose_stamped(*GOAL), **fields}
    answer = make_plan(**request)
    assert not answer.success and answer.reason == reason and words in answer.message


def test_make_plans_answers_a_batch_of_100(intel_server) -> None:
    occ_map, _ = intel_server
    pairs = random_pairs(occ_map, 100, seed=3)
    response, seconds = call_batch(pairs)
    print(f"100 plans in one make_plans call: {seconds:.2f} s")
    assert response.success and len(response.plans) == 100
    assert 0 < sum(response.planned) < 100
    answers = zip(response.planned, response.reasons, response.plans, strict=True)
    for planned, reason, path in answers:
        assert planned == (reason == "") == bool(path.poses)


def test_make_plans_refuses_unpaired_starts_and_goals(intel_server) -> None:
    response = rospy.ServiceProxy("/davinci/make_plans", MakePlans)(
        starts=[pose_stamped(*START)] * 2, goals=[pose_stamped(*GOAL)]
    )
    assert not response.success and response.reason == "bad_request"
    assert "must pair up" in response.message
