"""JSON plan requests and answers of ``POST /api/v1/maps/{name}/plan`` (no Tornado here).

A single plan: ``{"start": [x, y], "goal": [x, y] or [x, y, yaw], "tolerance": 0.0,
"robot": "", "radius": 0.0, "allow_unknown": false, "version": 0}``. A batch for a team:
``{"plans": [{"robot": "r1", "start": [...], "goal": [...]}, ...], "tolerance", "allow_unknown",
"version"}``. Points are map-frame metres. Answers carry the path as ``[[x, y, yaw], ...]``.
"""

from __future__ import annotations

import math
from typing import Any

from geometry_msgs.msg import PoseStamped

from davinci.names import validate_name
from davinci.ros.convert import pose_from_xy_yaw, yaw_of

MAX_PLANS_PER_REQUEST = 200
SINGLE_FIELDS = {"start", "goal", "tolerance", "robot", "radius", "allow_unknown", "version"}
BATCH_FIELDS = {"plans", "tolerance", "allow_unknown", "version"}
STATUS_OF_REASON = {"map_unknown": 404, "bad_request": 400}
"""HTTP status of a refused plan (any other reason: 422, the request was understood)."""


class PlanRequestError(ValueError):
    """A plan request body that is not what the API takes; the message says what is wrong."""


def _number(value: Any, what: str, low: float = -math.inf, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PlanRequestError(f"{what} must be a number, got {value!r}")
    if not (math.isfinite(value) and low <= value <= high):
        raise PlanRequestError(f"{what} must be finite, from {low:g} to {high:g}; got {value!r}")
    return float(value)


def pose_of(value: Any, what: str) -> PoseStamped:
    """``[x, y]`` or ``[x, y, yaw]`` as a PoseStamped in the map frame."""
    if not isinstance(value, list) or len(value) not in (2, 3):
        raise PlanRequestError(f"{what} must be [x, y] or [x, y, yaw] in metres, got {value!r}")
    x, y, *yaw = (_number(item, what) for item in value)
    message = PoseStamped(pose=pose_from_xy_yaw(x, y, yaw[0] if yaw else 0.0))
    message.header.frame_id = "map"
    return message


def _object(body: Any, allowed: set[str]) -> dict[str, Any]:
    if not isinstance(body, dict):
        raise PlanRequestError("the request body must be a JSON object")
    unknown = sorted(set(body) - allowed)
    if unknown:
        raise PlanRequestError(f"unknown field(s) {unknown}; expected some of {sorted(allowed)}")
    return body


def _robot(value: Any) -> str:
    if value in (None, ""):
        return ""
    if not isinstance(value, str):
        raise PlanRequestError(f"robot must be a name, got {value!r}")
    try:
        return validate_name("robot", value)
    except ValueError as error:
        raise PlanRequestError(str(error)) from None


def _common(body: dict[str, Any]) -> dict[str, Any]:
    allow_unknown = body.get("allow_unknown", False)
    if not isinstance(allow_unknown, bool):
        raise PlanRequestError(f"allow_unknown must be true or false, got {allow_unknown!r}")
    version = body.get("version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or not 0 <= version < 2**32:
        raise PlanRequestError(f"version must be a whole number >= 0, got {version!r}")
    return {
        "tolerance": _number(body.get("tolerance", 0.0), "tolerance", 0.0, 100.0),
        "allow_unknown": allow_unknown,
        "version": version,
    }


def is_batch(body: Any) -> bool:
    return isinstance(body, dict) and "plans" in body


def single_request(body: Any, map_name: str) -> dict[str, Any]:
    """The davinci/MakePlan request fields of a single-plan body."""
    body = _object(body, SINGLE_FIELDS)
    for field in ("start", "goal"):
        if field not in body:
            raise PlanRequestError(f"the body needs {field}: [x, y] in metres")
    return {
        "map_name": map_name,
        "start": pose_of(body["start"], "start"),
        "goal": pose_of(body["goal"], "goal"),
        "robot": _robot(body.get("robot")),
        "radius": _number(body.get("radius", 0.0), "radius", 0.0, 5.0),
        **_common(body),
    }


def batch_request(body: Any, map_name: str) -> dict[str, Any]:
    """The davinci/MakePlans request fields of a batch body."""
    body = _object(body, BATCH_FIELDS)
    plans = body["plans"]
    if not isinstance(plans, list) or not 1 <= len(plans) <= MAX_PLANS_PER_REQUEST:
        raise PlanRequestError(f"plans must be a list of 1 to {MAX_PLANS_PER_REQUEST} requests")
    triples = []
    for number, item in enumerate(plans):
        item = _object(item, {"robot", "start", "goal"})
        if "start" not in item or "goal" not in item:
            raise PlanRequestError(f"plans[{number}] needs start and goal")
        triples.append(
            (
                _robot(item.get("robot")),
                pose_of(item["start"], f"plans[{number}].start"),
                pose_of(item["goal"], f"plans[{number}].goal"),
            )
        )
    robots, starts, goals = (list(column) for column in zip(*triples, strict=True))
    if not any(robots):
        robots = []
    elif not all(robots):
        raise PlanRequestError("give every plan a robot, or none")
    return {
        "map_name": map_name,
        "robots": robots,
        "starts": starts,
        "goals": goals,
        **_common(body),
    }


def path_json(path: Any) -> list[list[float]]:
    """A nav_msgs/Path as ``[[x, y, yaw], ...]``."""
    return [
        [pose.pose.position.x, pose.pose.position.y, yaw_of(pose.pose.orientation)]
        for pose in path.poses
    ]


def single_answer(response: Any, map_name: str) -> dict[str, Any]:
    return {
        "map": map_name,
        "version": response.version,
        "frame_id": response.plan.header.frame_id,
        "length": response.length,
        "message": response.message,
        "path": path_json(response.plan),
    }


def batch_answer(response: Any, map_name: str) -> dict[str, Any]:
    plans = [
        {"planned": planned, "reason": reason, "message": message, "length": length}
        | ({"path": path_json(path)} if planned else {})
        for planned, reason, message, length, path in zip(
            response.planned,
            response.reasons,
            response.messages,
            response.lengths,
            response.plans,
            strict=True,
        )
    ]
    return {"map": map_name, "version": response.version, "frame_id": "map", "plans": plans}
