"""``/davinci/make_plan`` and ``/davinci/make_plans``: the planning service over rospy.

make_plan is nav_msgs/GetPlan's request and answer (start, goal, tolerance -> nav_msgs/Path in
the map frame) with the map, the robot and a reason when there is no plan; make_plans answers
many (robot, start, goal) triples on one map version at once. Footprints: ``~robot_radius``
(metres, every robot) and ``~robot_radii`` (``roomba1:0.17,rovio1:0.15``) of the server node.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import rospy

from davinci.planning import Plan, PlanningError
from davinci.planning.planner import BAD_REQUEST
from davinci.ros.convert import path_message, yaw_of
from davinci.ros.params import named_floats
from davinci.server.answers import answers_errors
from davinci.server.core import DavinciServer
from davinci.server.planning import PlanningConfig, PlanningService, PlanRequest
from davinci.srv import MakePlan, MakePlanResponse, MakePlans, MakePlansResponse

MAP_FRAMES = ("", "map")


def planning_config_from_params() -> PlanningConfig:
    return PlanningConfig(
        robot_radius=float(rospy.get_param("~robot_radius", PlanningConfig.robot_radius)),
        robot_radii=named_floats(rospy.get_param("~robot_radii", ""), "robot_radii"),
    )


def _xy(pose_stamped, what: str) -> tuple[float, float]:
    if pose_stamped.header.frame_id.lstrip("/") not in MAP_FRAMES:
        raise PlanningError(
            BAD_REQUEST,
            f"the {what} is in frame {pose_stamped.header.frame_id!r}; plans are in the map frame",
        )
    return pose_stamped.pose.position.x, pose_stamped.pose.position.y


def _path(plan: Plan, goal) -> object:
    return path_message(plan.points, yaw_of(goal.pose.orientation), time.time())


def refusals_answered(response_type: type) -> Callable:
    """A planning handler's refusals (PlanningError) answered as ``success: false`` with the
    message and the reason."""
    return answers_errors(response_type, PlanningError, lambda error: {"reason": error.reason})


class PlanningServices:
    def __init__(self, server: DavinciServer, config: PlanningConfig) -> None:
        self.service = PlanningService(server, config)
        rospy.Service("/davinci/make_plan", MakePlan, self.make_plan)
        rospy.Service("/davinci/make_plans", MakePlans, self.make_plans)

    @refusals_answered(MakePlanResponse)
    def make_plan(self, request) -> MakePlanResponse:
        version, plan = self.service.plan(
            request.map_name,
            request.version,
            PlanRequest(
                _xy(request.start, "start"),
                _xy(request.goal, "goal"),
                request.robot,
                request.radius,
            ),
            tolerance=request.tolerance,
            allow_unknown=request.allow_unknown,
        )
        return MakePlanResponse(
            plan=_path(plan, request.goal),
            success=True,
            message=f"{plan.length:.2f} m on map {version.name} version {version.version}",
            version=version.version,
            length=plan.length,
        )

    @refusals_answered(MakePlansResponse)
    def make_plans(self, request) -> MakePlansResponse:
        count = len(request.starts)
        if len(request.goals) != count or len(request.robots) not in (0, count):
            raise PlanningError(
                BAD_REQUEST,
                f"{count} starts, {len(request.goals)} goals and {len(request.robots)} "
                "robots: starts and goals (and robots, if given) must pair up",
            )
        robots = request.robots or [""] * count
        triples = [
            PlanRequest(_xy(start, "start"), _xy(goal, "goal"), robot)
            for robot, start, goal in zip(robots, request.starts, request.goals, strict=True)
        ]
        version, answers = self.service.plan_many(
            request.map_name,
            request.version,
            triples,
            tolerance=request.tolerance,
            allow_unknown=request.allow_unknown,
        )
        response = MakePlansResponse(success=True, version=version.version)
        for answer, goal in zip(answers, request.goals, strict=True):
            planned = isinstance(answer, Plan)
            response.plans.append(_path(answer, goal) if planned else path_message([], 0.0, 0.0))
            response.planned.append(planned)
            response.reasons.append("" if planned else answer.reason)
            response.messages.append(f"{answer.length:.2f} m" if planned else str(answer))
            response.lengths.append(answer.length if planned else 0.0)
        response.message = f"{sum(response.planned)} of {count} planned"
        return response
