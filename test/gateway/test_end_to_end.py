"""The gateway end to end: the real server and gateway nodes on a real roscore, over real sockets.

One map is built (upload with build=1, then the job polled) and then fetched in every form; bad
uploads, bad tokens and path tricks each get a clear 4xx and leave the store unchanged.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from nav_msgs.msg import MapMetaData, OccupancyGrid
from PIL import Image

from davinci.gateway.message_conversion import binary_to_message, message_to_binary
from davinci.maps import read_map_server
from davinci.srv import ListMapsRequest, ListMapsResponse
from davinci.store import open_store

from .conftest import start_gateway, wait_for_health
from .http_client import Answer, api, request


def stored_bags(state_dir: Path) -> list:
    return open_store("local", root=state_dir / "store").list()


def spooled_files(state_dir: Path) -> list[Path]:
    return sorted(path for path in (state_dir / "gateway-uploads").rglob("*") if path.is_file())


def test_upload_is_stored_intact_and_the_job_reports_progress(built_map, intel_bag, server_state):
    bag = built_map["upload"]["bag"]
    assert bag["sha256"] == hashlib.sha256(intel_bag.read_bytes()).hexdigest()
    assert bag["robot"] == "robot1" and bag["uploader"] == "robot1"
    assert bag["topics"]["/robot1/scan"] == 60
    job = built_map["job"]
    assert job["progress"] == pytest.approx(1.0)
    assert job["map_name"] == "building" and job["map_version"] >= 1
    assert [record.bag_id for record in stored_bags(server_state)] == [bag["bag_id"]]
    assert spooled_files(server_state) == []


def test_identical_reupload_returns_the_same_bag(gateway, built_map, intel_bag, server_state):
    answer = api(gateway, "POST", "/bags?robot=robot1", "robot1", body=intel_bag.read_bytes())
    assert answer.status == 200
    assert answer.json()["created"] is False
    assert answer.json()["bag"]["bag_id"] == built_map["upload"]["bag"]["bag_id"]
    assert len(stored_bags(server_state)) == 1


def test_bag_listing_filters_by_robot_and_time(gateway, built_map):
    bag = built_map["upload"]["bag"]
    assert [b["bag_id"] for b in api(gateway, "GET", "/bags?robot=robot1").json()["bags"]] == [
        bag["bag_id"]
    ]
    assert api(gateway, "GET", "/bags?robot=robot2").json()["bags"] == []
    assert api(gateway, "GET", f"/bags?start={bag['end'] + 1}").json()["bags"] == []
    assert (
        len(api(gateway, "GET", f"/bags?start={bag['start']}&end={bag['end']}").json()["bags"]) == 1
    )
    assert api(gateway, "GET", f"/bags/{bag['bag_id']}").json()["sha256"] == bag["sha256"]
    # a robot-scoped token sees only its own robots' bags
    assert api(gateway, "GET", "/bags", "robot2").json()["bags"] == []
    assert api(gateway, "GET", f"/bags/{bag['bag_id']}", "robot2").status == 404
    robots = api(gateway, "GET", "/robots").json()["robots"]
    assert [(robot["name"], robot["bags"]) for robot in robots] == [("robot1", 1)]


def served_map(server_state: Path, version: int):
    return read_map_server(server_state / "maps" / "building" / str(version) / "map.yaml")


def test_map_as_rosbridge_json(gateway, built_map, server_state):
    version = built_map["job"]["map_version"]
    answer = api(gateway, "GET", "/maps/building")
    assert answer.status == 200 and answer.headers["Content-Type"] == "application/json"
    grid = answer.json()
    expected = served_map(server_state, version)
    assert grid["info"]["width"] == expected.width and grid["info"]["height"] == expected.height
    assert grid["info"]["resolution"] == pytest.approx(expected.resolution)
    assert grid["header"]["frame_id"] == "map"
    assert set(grid["header"]["stamp"]) == {"secs", "nsecs"}
    np.testing.assert_array_equal(
        np.array(grid["data"]).reshape(expected.data.shape), expected.data
    )
    assert answer.headers["X-Map-Version"] == str(version)


def test_map_as_ros_binary(gateway, built_map, server_state):
    answer = api(gateway, "GET", "/maps/building", headers={"Accept": "application/x-ros-binary"})
    assert answer.status == 200
    assert answer.headers["Content-Type"] == "application/x-ros-binary"
    assert answer.headers["X-ROS-Type"] == "nav_msgs/OccupancyGrid"
    assert answer.headers["X-ROS-MD5"] == OccupancyGrid._md5sum
    grid = binary_to_message(OccupancyGrid, answer.body)
    expected = served_map(server_state, built_map["job"]["map_version"])
    np.testing.assert_array_equal(
        np.array(grid.data, dtype=np.int8).reshape(expected.data.shape), expected.data
    )


def test_map_as_png_with_its_trajectory(gateway, built_map, server_state):
    answer = api(gateway, "GET", "/maps/building.png")
    assert answer.status == 200 and answer.headers["Content-Type"] == "image/png"
    image = Image.open(io.BytesIO(answer.body)).convert("RGB")
    expected = served_map(server_state, built_map["job"]["map_version"])
    assert image.size == (expected.width, expected.height)
    pixels = np.asarray(image)
    red = (pixels[..., 0] > 180) & (pixels[..., 1] < 80) & (pixels[..., 2] < 80)
    assert red.sum() > 20  # the trajectory is drawn in the first trajectory colour


def test_map_as_map_server_zip(gateway, built_map, server_state, tmp_path):
    answer = api(gateway, "GET", "/maps/building.zip")
    assert answer.status == 200 and answer.headers["Content-Type"] == "application/zip"
    with zipfile.ZipFile(io.BytesIO(answer.body)) as archive:
        assert sorted(archive.namelist()) == ["map.pgm", "map.yaml"]
        archive.extractall(tmp_path)
    expected = served_map(server_state, built_map["job"]["map_version"])
    np.testing.assert_array_equal(read_map_server(tmp_path / "map.yaml").data, expected.data)


def test_map_region_and_versions(gateway, built_map, server_state):
    version = built_map["job"]["map_version"]
    expected = served_map(server_state, version)
    x, y = expected.origin[0] + 2.0, expected.origin[1] + 3.0
    answer = api(gateway, "GET", f"/maps/building?version={version}&x={x}&y={y}&w=4&h=2")
    assert answer.status == 200, answer.body
    crop = expected.crop(x, y, 4, 2)
    grid = answer.json()
    assert (grid["info"]["width"], grid["info"]["height"]) == (crop.width, crop.height)
    np.testing.assert_array_equal(np.array(grid["data"]).reshape(crop.data.shape), crop.data)
    missing = api(gateway, "GET", f"/maps/building?version={version + 5}")
    assert missing.status == 404 and f"no version {version + 5}" in missing.error
    assert api(gateway, "GET", "/maps/nowhere").status == 404
    assert api(gateway, "GET", "/maps/building?w=abc").status == 400
    assert api(gateway, "GET", "/maps/building?x=inf&w=1&h=1").status == 400
    far = api(gateway, "GET", "/maps/building?x=5000&y=5000&w=1&h=1")
    assert far.status == 400 and far.error
    listed = api(gateway, "GET", "/maps?name=building").json()["maps"]
    assert [info["version"] for info in listed] == list(range(1, version + 1))


def test_build_through_the_rest_api(gateway, built_map):
    answer = api(gateway, "POST", "/maps/lab/build", "robot1", json_body={"particles": 3})
    assert answer.status == 202, answer.body
    job_id = answer.json()["job_id"]
    status = api(gateway, "GET", f"/jobs/{job_id}").json()
    assert status["map_name"] == "lab"
    assert any(job["job_id"] == job_id for job in api(gateway, "GET", "/jobs").json()["jobs"])
    # robot1's token cannot build from robot2's data; bad fields are named
    denied = api(gateway, "POST", "/maps/lab/build", "robot1", json_body={"robots": ["robot2"]})
    assert denied.status == 403
    bad = api(gateway, "POST", "/maps/lab/build", json_body={"particles": -1})
    assert bad.status == 400 and "request.particles" in bad.error
    assert api(gateway, "POST", "/maps/lab/build", json_body={"colour": 1}).status == 400
    assert api(gateway, "POST", "/maps/lab/build", body=b"{not json").status == 400
    assert api(gateway, "GET", "/jobs/0123456789ab").status == 404


def test_a_new_gateway_lists_every_job_the_server_has(built_map, server_state, tokens):
    """The job list (the web page's Jobs card) comes from the server's /davinci/list_jobs, so a
    gateway started after the jobs ran lists them all, as the server's jobs.json holds them."""
    late = start_gateway(server_state, tokens, server_state / "late-gateway.log")
    try:
        wait_for_health(late.url, late.node)
        listed = api(late, "GET", "/jobs").json()["jobs"]
    finally:
        late.node.stop()
    on_disk = json.loads((server_state / "jobs.json").read_text())
    assert {job["job_id"] for job in listed} >= {job["job_id"] for job in on_disk}
    built = built_map["job"]
    done = next(job for job in listed if job["job_id"] == built["job_id"])
    assert (done["state_name"], done["map_version"]) == ("succeeded", built["map_version"])
    created = [job["created"]["secs"] + job["created"]["nsecs"] / 1e9 for job in listed]
    assert created == sorted(created)


# ---- generic ROS services and topics ------------------------------------------------------------


def test_service_call_in_rosbridge_json(gateway, built_map):
    answer = api(gateway, "POST", "/services/davinci/list_maps", json_body={"map_name": "building"})
    assert answer.status == 200, answer.body
    response = answer.json()
    assert response["success"] is True
    assert response["maps"][0]["name"] == "building"
    assert set(response["maps"][0]["created"]) == {"secs", "nsecs"}
    # a read-only token calls read services (the allow-list says which scope each needs)
    read = api(gateway, "POST", "/services/davinci/list_maps", "reader", json_body={})
    assert read.status == 200 and read.json()["success"] is True
    refused = api(gateway, "POST", "/services/davinci/list_maps", json_body={"map_name": "../x"})
    assert refused.status == 200 and refused.json()["success"] is False


def test_service_call_in_ros_binary(gateway, built_map):
    body = message_to_binary(ListMapsRequest(map_name="building"))
    answer = api(
        gateway,
        "POST",
        "/services/davinci/list_maps",
        body=body,
        headers={"Content-Type": "application/x-ros-binary", "Accept": "application/x-ros-binary"},
    )
    assert answer.status == 200, answer.body
    assert answer.headers["X-ROS-Type"] == ListMapsResponse._type
    assert answer.headers["X-ROS-MD5"] == ListMapsResponse._md5sum
    response = binary_to_message(ListMapsResponse, answer.body)
    assert response.success and response.maps[0].name == "building"
    truncated = api(
        gateway,
        "POST",
        "/services/davinci/list_maps",
        body=body[:-3],
        headers={"Content-Type": "application/x-ros-binary"},
    )
    assert truncated.status == 400


def test_services_outside_the_allow_list_are_not_offered(gateway):
    for path in ("/services/rosout/get_loggers", "/services/davinci_server/set_logger_level"):
        answer = api(gateway, "POST", path, json_body={})
        assert answer.status == 404 and "not offered" in answer.error
    # a generic write cannot be checked against robots: only tokens for every robot
    assert api(gateway, "POST", "/services/davinci/build_map", "robot1", json_body={}).status == 403
    assert api(gateway, "POST", "/services/davinci/build_map", "reader", json_body={}).status == 403


def test_latched_topic_reads(gateway, built_map, server_state):
    answer = api(gateway, "GET", "/topics/davinci/map_metadata")
    assert answer.status == 200, answer.body
    # The topic latches the newest map of any name: "lab" (built by an earlier test, in the
    # background) may have been published after "building". Its load time names the version.
    (latched,) = [
        info
        for info in api(gateway, "GET", "/maps").json()["maps"]
        if info["created"] == answer.json()["map_load_time"]
    ]
    expected = read_map_server(
        server_state / "maps" / latched["name"] / str(latched["version"]) / "map.yaml"
    )
    assert (answer.json()["width"], answer.json()["height"]) == (expected.width, expected.height)
    binary = api(
        gateway,
        "GET",
        "/topics/davinci/map_metadata",
        headers={"Accept": "application/x-ros-binary"},
    )
    assert binary.headers["X-ROS-Type"] == "nav_msgs/MapMetaData"
    assert binary_to_message(MapMetaData, binary.body).width == expected.width
    assert api(gateway, "GET", "/topics/rosout").status == 404


# ---- refused uploads: each a clear 4xx, nothing stored -------------------------------------------


def refused_upload(gateway, server_state, path: str, body: bytes, who: str = "admin") -> Answer:
    before = [record.bag_id for record in stored_bags(server_state)]
    answer = api(gateway, "POST", path, who, body=body)
    assert 400 <= answer.status < 500, (answer.status, answer.body)
    assert [record.bag_id for record in stored_bags(server_state)] == before
    assert spooled_files(server_state) == []
    return answer


def test_malformed_bag_is_refused(gateway, built_map, server_state):
    answer = refused_upload(gateway, server_state, "/bags?robot=robot1", b"not a bag at all" * 100)
    assert answer.status == 400 and "uploaded bag" in answer.error


def test_truncated_bag_is_refused(gateway, built_map, server_state, other_intel_bag):
    data = other_intel_bag.read_bytes()
    answer = refused_upload(gateway, server_state, "/bags?robot=robot1", data[: len(data) // 2])
    assert answer.status == 400 and "uploaded bag" in answer.error


def test_bag_without_the_robots_scans_is_refused(gateway, built_map, server_state, other_intel_bag):
    # robot1's bag uploaded as robot2: there is no /robot2/scan to build a map from
    answer = refused_upload(
        gateway, server_state, "/bags?robot=robot2", other_intel_bag.read_bytes(), "robot2"
    )
    assert answer.status == 400 and "/robot2/scan" in answer.error


def test_empty_upload_is_refused(gateway, built_map, server_state):
    answer = refused_upload(gateway, server_state, "/bags?robot=robot1", b"")
    assert answer.status == 400 and "empty" in answer.error


def test_oversize_upload_is_refused(gateway, built_map, server_state):
    answer = refused_upload(gateway, server_state, "/bags?robot=robot1", b"\0" * (9 * 2**20))
    assert answer.status == 413 and "limited to" in answer.error


# ---- tokens and scopes ---------------------------------------------------------------------------


def test_only_healthz_is_reachable_without_a_token(gateway):
    assert request("GET", f"{gateway.url}/healthz").status == 200
    for path in ("/", "/assets/app.js", "/api/v1/openapi.json", "/api/v1/maps", "/api/v1/bags"):
        answer = request("GET", f"{gateway.url}{path}")
        assert answer.status == 401, path
        assert answer.headers["WWW-Authenticate"].startswith("Bearer")
    wrong = {"Authorization": "Bearer dvt_not-a-token"}
    assert request("GET", f"{gateway.url}/api/v1/maps", headers=wrong).status == 401
    basic = {"Authorization": "Basic YWRtaW46YWRtaW4="}
    assert request("GET", f"{gateway.url}/api/v1/maps", headers=basic).status == 401


def test_scopes_and_robots(gateway, built_map, server_state, other_intel_bag):
    body = other_intel_bag.read_bytes()
    assert refused_upload(gateway, server_state, "/bags?robot=robot1", body, "reader").status == 403
    assert refused_upload(gateway, server_state, "/bags?robot=robot1", body, "robot2").status == 403
    assert api(gateway, "GET", "/maps", "reader").status == 200


def test_names_and_path_tricks(gateway, built_map, server_state, other_intel_bag):
    body = other_intel_bag.read_bytes()
    for robot in ("..", "../robot1", "robot1%2F..", "", "1robot", "a" * 65):
        answer = refused_upload(gateway, server_state, f"/bags?robot={robot}", body)
        assert answer.status == 400 and "invalid robot name" in answer.error, robot
    assert api(gateway, "POST", "/bags?robot=robot1&map=..", body=body).status == 400
    for path in (
        "/maps/..%2F..%2Fetc.png",
        "/maps/%2e%2e",
        "/maps/building%00.png",
        "/bags/..%2F..%2Fstore",
        "/topics/davinci/../rosout",
        "/services/davinci//list_maps",
    ):
        answer = api(gateway, "GET" if "services" not in path else "POST", path, body=None)
        assert answer.status in (400, 404), (path, answer.status)
    assert request("GET", f"{gateway.url}/assets/..%2Findex.html").status in (401, 404)
