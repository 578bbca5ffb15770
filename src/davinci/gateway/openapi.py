"""The OpenAPI 3.0 document of the REST API, served at ``/api/v1/openapi.json``."""

from __future__ import annotations

from typing import Any

API_PREFIX = "/api/v1"
NAME_PATTERN = "^[A-Za-z][A-Za-z0-9_-]{0,63}$"

ERROR_STATUSES = {
    "400": "Bad request: the message names the problem",
    "401": "Missing or invalid bearer token",
    "403": "The token lacks the scope or robot",
    "404": "No such resource",
    "429": "Rate limit exceeded (see Retry-After)",
    "409": "The bag is already stored for another robot",
    "422": "No plan (the reason says why: start_in_collision, goal_unreachable, ...), or a scan "
    "that does not say where the robot is on the map",
    "503": "The ROS service or the store is unavailable",
    "504": "The ROS service did not answer within the gateway's ros_timeout_s",
}


def _json(schema: dict[str, Any]) -> dict[str, Any]:
    return {"content": {"application/json": {"schema": schema}}}


def _ref(name: str) -> dict[str, str]:
    return {"$ref": f"#/components/schemas/{name}"}


def _responses(ok: dict[str, Any], *errors: str) -> dict[str, Any]:
    responses = dict(ok)
    for status in ("400", "401", "403", "429", "504", *errors):
        responses[status] = {"description": ERROR_STATUSES[status], **_json(_ref("Error"))}
    return responses


def _query(name: str, schema: dict[str, Any], description: str) -> dict[str, Any]:
    return {
        "name": name,
        "in": "query",
        "required": False,
        "schema": schema,
        "description": description,
    }


def _path(name: str, schema: dict[str, Any]) -> dict[str, Any]:
    return {"name": name, "in": "path", "required": True, "schema": schema}


NAME = {"type": "string", "pattern": NAME_PATTERN}
TIME = {
    "type": "number",
    "minimum": 0,
    "maximum": 4294967295,
    "description": "seconds since the epoch (0 = unbounded)",
}
ROS_MESSAGE = {"type": "object", "description": "a ROS message in rosbridge JSON"}
POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 3}
MAP_QUERY = [
    _query(
        "version",
        {"type": "integer", "minimum": 0, "maximum": 4294967295},
        "map version (0 or absent: latest)",
    ),
    *(
        _query(key, {"type": "number"}, f"region {meaning} in metres (w or h 0: the whole map)")
        for key, meaning in (("x", "left"), ("y", "bottom"), ("w", "width"), ("h", "height"))
    ),
]

SCHEMAS: dict[str, Any] = {
    "Error": {
        "type": "object",
        "required": ["error", "status"],
        "properties": {"error": {"type": "string"}, "status": {"type": "integer"}},
    },
    "Bag": {
        "type": "object",
        "required": ["bag_id", "robot", "sha256", "size", "start", "end", "topics"],
        "properties": {
            "bag_id": {"type": "string"},
            "robot": {"type": "string"},
            "path": {"type": "string"},
            "sha256": {"type": "string"},
            "size": {"type": "integer"},
            "start": {"type": "number"},
            "end": {"type": "number"},
            "topics": {"type": "object", "additionalProperties": {"type": "integer"}},
            "types": {"type": "object", "additionalProperties": {"type": "string"}},
            "uploader": {"type": "string"},
            "uploaded": {"type": "number"},
        },
    },
    "Upload": {
        "type": "object",
        "required": ["bag", "created"],
        "properties": {
            "bag": _ref("Bag"),
            "created": {"type": "boolean"},
            "job_id": {"type": "string"},
        },
    },
    "JobStatus": {
        "type": "object",
        "description": "davinci/JobStatus in rosbridge JSON",
        "required": ["job_id", "state_name", "progress"],
        "properties": {
            "job_id": {"type": "string"},
            "state": {"type": "integer"},
            "state_name": {"type": "string", "enum": ["queued", "running", "succeeded", "failed"]},
            "progress": {"type": "number"},
            "message": {"type": "string"},
            "map_name": {"type": "string"},
            "map_version": {"type": "integer"},
        },
    },
    "PlanRequest": {
        "type": "object",
        "description": "one plan (start and goal) or a batch (plans); points in map-frame metres",
        "properties": {
            "start": POINT,
            "goal": POINT,
            "tolerance": {"type": "number", "minimum": 0, "maximum": 100},
            "robot": NAME,
            "radius": {"type": "number", "minimum": 0, "maximum": 5},
            "allow_unknown": {"type": "boolean"},
            "version": {"type": "integer", "minimum": 0, "maximum": 4294967295},
            "plans": {
                "type": "array",
                "minItems": 1,
                "maxItems": 200,
                "items": {
                    "type": "object",
                    "required": ["start", "goal"],
                    "properties": {"robot": NAME, "start": POINT, "goal": POINT},
                },
            },
        },
    },
    "Plan": {
        "type": "object",
        "description": "a plan ([[x, y, yaw], ...] in path), or with plans: one answer each",
        "properties": {
            "map": {"type": "string"},
            "version": {"type": "integer"},
            "frame_id": {"type": "string"},
            "length": {"type": "number"},
            "path": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
            "plans": {"type": "array", "items": {"type": "object"}},
        },
    },
    "BuildRequest": {
        "type": "object",
        "description": "davinci/BuildMap request fields (map_name comes from the path)",
        "additionalProperties": False,
        "properties": {
            "robots": {"type": "array", "items": NAME},
            "bag_ids": {"type": "array", "items": {"type": "string"}},
            "start": {"$ref": "#/components/schemas/RosTime"},
            "end": {"$ref": "#/components/schemas/RosTime"},
            "particles": {"type": "integer", "minimum": 0, "maximum": 4294967295},
            "mode": {"type": "string", "enum": ["", "rbpf", "faithful"]},
            "passes": {"type": "integer", "minimum": 0, "maximum": 4294967295},
            "tasks": {"type": "integer", "minimum": 0, "maximum": 4294967295},
            "seed": {"type": "integer"},
        },
    },
    "Pose2D": {
        "type": "object",
        "additionalProperties": False,
        "properties": {
            "x": {"type": "number"},
            "y": {"type": "number"},
            "theta": {"type": "number"},
        },
    },
    "LocalizeRequest": {
        "type": "object",
        "description": "davinci/Localize request fields (the map comes from the path)",
        "additionalProperties": False,
        "required": ["scan"],
        "properties": {
            "scan": {
                "type": "object",
                "description": "sensor_msgs/LaserScan in rosbridge JSON (at most 8192 beams)",
            },
            "laser_offset": {"$ref": "#/components/schemas/Pose2D"},
            "use_hint": {"type": "boolean"},
            "hint": {"$ref": "#/components/schemas/Pose2D"},
            "linear_window": {"type": "number", "minimum": 0, "maximum": 100},
            "angular_window": {"type": "number", "minimum": 0, "maximum": 3.141592653589793},
        },
    },
    "Localized": {
        "type": "object",
        "description": "davinci/Localize response in rosbridge JSON",
        "required": ["success", "pose", "score"],
        "properties": {
            "success": {"type": "boolean"},
            "message": {"type": "string"},
            "pose": {"type": "object", "description": "geometry_msgs/PoseWithCovarianceStamped"},
            "score": {"type": "number"},
            "map_name": {"type": "string"},
            "map_version": {"type": "integer"},
        },
    },
    "RosTime": {
        "type": "object",
        "additionalProperties": False,
        "properties": {
            "secs": {"type": "integer", "minimum": 0, "maximum": 4294967295},
            "nsecs": {"type": "integer", "minimum": 0, "maximum": 999999999},
        },
    },
}


def openapi_document(services: dict[str, str], topics: tuple[str, ...]) -> dict[str, Any]:
    """The document for a gateway offering ``services`` and ``topics`` (their allow-lists)."""
    binary = {"application/x-ros-binary": {"schema": {"type": "string", "format": "binary"}}}
    message_response = {
        "200": {
            "description": "the message; headers X-ROS-Type and X-ROS-MD5 with ROS binary",
            "content": {"application/json": {"schema": ROS_MESSAGE}, **binary},
        }
    }
    paths: dict[str, Any] = {
        "/healthz": {
            "get": {
                "summary": "Liveness (the only path reachable without a token)",
                "security": [],
                "responses": {"200": {"description": "alive", **_json({"type": "object"})}},
            }
        },
        f"{API_PREFIX}/openapi.json": {
            "get": {
                "summary": "This document",
                "responses": _responses(
                    {"200": {"description": "OpenAPI 3.0", **_json({"type": "object"})}}
                ),
            }
        },
        f"{API_PREFIX}/robots": {
            "get": {
                "summary": "Robots with bags in the store",
                "responses": _responses(
                    {"200": {"description": "robots", **_json({"type": "object"})}}, "503"
                ),
            }
        },
        f"{API_PREFIX}/bags": {
            "get": {
                "summary": "Stored bags, filtered by robot and time",
                "parameters": [
                    _query("robot", NAME, "only this robot's bags"),
                    _query("start", TIME, "bags ending after this time"),
                    _query("end", TIME, "bags starting before this time"),
                ],
                "responses": _responses(
                    {
                        "200": {
                            "description": "bags, oldest first",
                            **_json(
                                {
                                    "type": "object",
                                    "properties": {"bags": {"type": "array", "items": _ref("Bag")}},
                                }
                            ),
                        }
                    },
                    "503",
                ),
            },
            "post": {
                "summary": "Upload a bag (validated before it is stored; same content, same id)",
                "parameters": [
                    {**_query("robot", NAME, "the robot that recorded it"), "required": True},
                    _query("build", {"type": "integer", "enum": [0, 1]}, "1: queue a map job"),
                    _query("map", NAME, "the map the job builds (default: the server's)"),
                ],
                "requestBody": {
                    "required": True,
                    "content": {
                        "application/octet-stream": {
                            "schema": {"type": "string", "format": "binary"}
                        }
                    },
                },
                "responses": _responses(
                    {
                        "200": {"description": "already stored", **_json(_ref("Upload"))},
                        "201": {"description": "stored", **_json(_ref("Upload"))},
                        "413": {
                            "description": "larger than the upload limit",
                            **_json(_ref("Error")),
                        },
                    },
                    "404",
                    "409",
                    "503",
                ),
            },
        },
        f"{API_PREFIX}/bags/{{bag_id}}": {
            "get": {
                "summary": "One stored bag's record",
                "parameters": [_path("bag_id", {"type": "string"})],
                "responses": _responses(
                    {"200": {"description": "the bag", **_json(_ref("Bag"))}}, "404", "503"
                ),
            }
        },
        f"{API_PREFIX}/maps": {
            "get": {
                "summary": "Map versions (davinci/MapInfo)",
                "parameters": [_query("name", NAME, "only this map")],
                "responses": _responses(
                    {"200": {"description": "map versions", **_json({"type": "object"})}}, "503"
                ),
            }
        },
        f"{API_PREFIX}/maps/{{name}}": {
            "get": {
                "summary": "A map as nav_msgs/OccupancyGrid (rosbridge JSON, or ROS binary)",
                "parameters": [_path("name", NAME), *MAP_QUERY],
                "responses": _responses(message_response, "404", "503"),
            }
        },
        f"{API_PREFIX}/maps/{{name}}.png": {
            "get": {
                "summary": "A map as a PNG picture with its trajectory",
                "parameters": [_path("name", NAME), *MAP_QUERY],
                "responses": _responses(
                    {"200": {"description": "PNG", "content": {"image/png": {}}}}, "404", "503"
                ),
            }
        },
        f"{API_PREFIX}/maps/{{name}}.zip": {
            "get": {
                "summary": "A map as map_server YAML + PGM in a zip",
                "parameters": [_path("name", NAME), *MAP_QUERY],
                "responses": _responses(
                    {"200": {"description": "zip", "content": {"application/zip": {}}}},
                    "404",
                    "503",
                ),
            }
        },
        f"{API_PREFIX}/maps/{{name}}/build": {
            "post": {
                "summary": "Queue a FastSLAM map-building job",
                "parameters": [_path("name", NAME)],
                "requestBody": {"required": False, **_json(_ref("BuildRequest"))},
                "responses": _responses(
                    {
                        "202": {
                            "description": "queued",
                            **_json({"type": "object", "required": ["job_id"]}),
                        }
                    },
                    "404",
                    "503",
                ),
            }
        },
        f"{API_PREFIX}/maps/{{name}}/localize": {
            "post": {
                "summary": "Where a robot is on a map, from one laser scan (no hint needed)",
                "parameters": [_path("name", NAME), MAP_QUERY[0]],
                "requestBody": {"required": True, **_json(_ref("LocalizeRequest"))},
                "responses": _responses(
                    {
                        "200": {
                            "description": "the pose in the map frame",
                            **_json(_ref("Localized")),
                        }
                    },
                    "404",
                    "422",
                    "503",
                ),
            }
        },
        f"{API_PREFIX}/maps/{{name}}/plan": {
            "post": {
                "summary": "Global plan(s) on a map for a robot's footprint (read scope)",
                "parameters": [_path("name", NAME)],
                "requestBody": {"required": True, **_json(_ref("PlanRequest"))},
                "responses": _responses(
                    {"200": {"description": "planned", **_json(_ref("Plan"))}},
                    "404",
                    "422",
                    "503",
                ),
            }
        },
        f"{API_PREFIX}/jobs": {
            "get": {
                "summary": "Every job the server has (its jobs.json), oldest first",
                "responses": _responses(
                    {"200": {"description": "jobs", **_json({"type": "object"})}}
                ),
            }
        },
        f"{API_PREFIX}/jobs/{{job_id}}": {
            "get": {
                "summary": "A job's state and progress",
                "parameters": [_path("job_id", {"type": "string"})],
                "responses": _responses(
                    {"200": {"description": "status", **_json(_ref("JobStatus"))}}, "404", "503"
                ),
            }
        },
    }
    for service, scope in services.items():
        paths[f"{API_PREFIX}/services{service}"] = {
            "post": {
                "summary": f"Call the ROS service {service} ({scope} scope)",
                "requestBody": {
                    "required": False,
                    "content": {"application/json": {"schema": ROS_MESSAGE}, **binary},
                },
                "responses": _responses(message_response, "404", "503"),
            }
        }
    for topic in topics:
        paths[f"{API_PREFIX}/topics{topic}"] = {
            "get": {
                "summary": f"The latest message on {topic}",
                "responses": _responses(message_response, "404", "503"),
            }
        }
    return {
        "openapi": "3.0.3",
        "info": {
            "title": "DAvinCi gateway",
            "version": "1.0.0",
            "description": "ROS messages and bags over HTTP for robots, people and services.",
        },
        "servers": [{"url": "/"}],
        "components": {
            "schemas": SCHEMAS,
            "securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}},
        },
        "security": [{"bearer": []}],
        "paths": paths,
    }
