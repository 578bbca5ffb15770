"""POST /api/v1/maps/{name}/localize over real HTTP: the real gateway and server nodes, the Intel
reference map (test/conftest.py) published beside the package's other maps for this module only."""

from __future__ import annotations

import math
import shutil

import pytest
from testpaths import FR079_LOG

from davinci.io import open_scan_stream
from davinci.server.maps import MapRegistry

from .http_client import api, request


def scan_json(scan, max_range: float) -> dict:
    """A sensor_msgs/LaserScan in rosbridge JSON."""
    return {
        "header": {"stamp": {"secs": int(scan.stamp), "nsecs": 0}, "frame_id": "laser"},
        "angle_min": float(scan.angles[0]),
        "angle_max": float(scan.angles[-1]),
        "angle_increment": float(scan.angles[1] - scan.angles[0]),
        "range_max": max_range,
        "ranges": [float(r) for r in scan.ranges],
    }


@pytest.fixture(scope="module")
def intel_map(davinci_server, server_state, intel_reference_map):
    registry = MapRegistry(server_state / "maps")
    registry.publish("intel", intel_reference_map.directory, "test", ["robot1"])
    yield intel_reference_map
    shutil.rmtree(server_state / "maps" / "intel")


def test_a_scan_is_localized_over_http(gateway, intel_map):
    scan, truth = intel_map.held_out[20]
    body = {"scan": scan_json(scan, intel_map.stream.max_range)}
    answer = api(gateway, "POST", "/maps/intel/localize", "reader", json_body=body)
    assert answer.status == 200, answer.body
    result = answer.json()
    assert result["success"] and result["map_name"] == "intel" and result["map_version"] == 1
    pose = result["pose"]["pose"]["pose"]
    yaw = 2 * math.atan2(pose["orientation"]["z"], pose["orientation"]["w"])
    assert math.hypot(pose["position"]["x"] - truth[0], pose["position"]["y"] - truth[1]) <= 0.1
    assert abs((yaw - truth[2] + math.pi) % (2 * math.pi) - math.pi) <= math.radians(2)
    assert result["pose"]["header"]["frame_id"] == "map"
    assert 0.6 <= result["score"] <= 1.0
    hinted = {
        **body,
        "use_hint": True,
        "hint": {"x": truth[0] + 0.2, "y": truth[1], "theta": truth[2]},
        "linear_window": 0.5,
        "angular_window": 0.2,
    }
    assert api(gateway, "POST", "/maps/intel/localize?version=1", json_body=hinted).status == 200


def test_localize_errors_over_http(gateway, intel_map):
    scan, _ = intel_map.held_out[20]
    body = {"scan": scan_json(scan, intel_map.stream.max_range)}
    missing = api(gateway, "POST", "/maps/nowhere/localize", json_body=body)
    assert missing.status == 404 and "no map named 'nowhere'" in missing.error
    version = api(gateway, "POST", "/maps/intel/localize?version=9", json_body=body)
    assert version.status == 404 and "has no version 9" in version.error
    named = api(gateway, "POST", "/maps/intel/localize", json_body={**body, "map": "other"})
    assert named.status == 400 and "leave map out of the body" in named.error
    bad = api(gateway, "POST", "/maps/intel/localize", json_body={"scan": {"ranges": "x"}})
    assert bad.status == 400
    freiburg = open_scan_stream(FR079_LOG)
    foreign = {"scan": scan_json(freiburg[2400], freiburg.max_range)}
    refused = api(gateway, "POST", "/maps/intel/localize", json_body=foreign)
    assert refused.status == 422 and refused.error.startswith("not localized"), refused.body
    url = f"{gateway.url}/api/v1/maps/intel/localize"
    assert request("POST", url, json_body=body).status == 401
    assert api(gateway, "POST", "/maps/intel/localize", json_body=body).status == 200
