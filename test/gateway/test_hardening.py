"""Hostile use of the real gateway and server (real HTTP over sockets, a real roscore): limits
answered before any work, scopes on every path, one record per bag under concurrency, snapped
region requests, no token in the log, idle uploads dropped, tokens reloaded."""

from __future__ import annotations

import json
import os
import select
import socket
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict
from pathlib import Path

import pytest
import rospy
from nav_msgs.srv import GetMap
from testpaths import INTEL_LOG

from davinci.gateway.tokens import add_token
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.srv import ListMaps, ListMapsResponse
from davinci.store import open_store

from .conftest import start_gateway, wait_for_health
from .http_client import api, request


@pytest.fixture(scope="module")
def robot2_bag(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("robot2") / "robot2.bag"
    write_bag(path, open_scan_stream(INTEL_LOG)[100:140], robot="robot2")
    return path


@pytest.fixture(scope="module")
def robot2_uploaded(gateway, robot2_bag) -> dict:
    answer = api(gateway, "POST", "/bags?robot=robot2", "robot2", body=robot2_bag.read_bytes())
    assert answer.status in (200, 201), answer.body
    return answer.json()["bag"]


@pytest.mark.parametrize(
    ("body", "limit"),
    [
        ({"robots": [f"r{k:06d}" for k in range(300_000)]}, "max_robots_per_job"),
        ({"particles": 4294967295}, "max_particles"),
        ({"passes": 4294967295}, "max_passes"),
    ],
    ids=["300000-robots", "4294967295-particles", "4294967295-passes"],
)
def test_oversize_builds_are_400_naming_the_limit(gateway, body, limit):
    jobs_before = len(api(gateway, "GET", "/jobs").json()["jobs"])
    started = time.monotonic()
    answer = api(gateway, "POST", "/maps/building/build", json_body=body)
    assert answer.status == 400, answer.body
    assert limit in answer.error
    assert time.monotonic() - started < 60  # refused on sizes, not after reading the store
    assert len(api(gateway, "GET", "/jobs").json()["jobs"]) == jobs_before


@pytest.mark.parametrize(
    ("path", "body", "limit"),
    [
        ("/services/davinci/list_maps", b"[" * 5000 + b"]" * 5000, "max_json_depth"),
        ("/maps/building/build", b'{"particles": 1' + b"0" * 400 + b"}", "max_number_digits"),
        ("/maps/building/build", b'{"particles": 1e400}', "out of range"),
        ("/services/davinci/list_bags", b'{"start": {"secs": NaN}}', "not JSON"),
    ],
    ids=["5000-deep", "10**400", "1e400", "NaN"],
)
def test_hostile_json_bodies_are_400_not_500(gateway, path, body, limit):
    answer = api(gateway, "POST", path, body=body, headers={"Content-Type": "application/json"})
    assert answer.status == 400, answer.body
    assert limit in answer.error


def test_generic_service_calls_keep_to_the_tokens_robots(gateway, built_map, robot2_uploaded):
    other = api(
        gateway, "POST", "/services/davinci/list_bags", "robot1", json_body={"robot": "robot2"}
    )
    assert other.status == 403 and "robot 'robot2'" in other.error
    every = api(gateway, "POST", "/services/davinci/list_bags", "robot1", json_body={})
    assert every.status == 200
    robots = {bag["robot"] for bag in every.json()["bags"]}
    assert robots == {"robot1"}
    admin = api(gateway, "POST", "/services/davinci/list_bags", "admin", json_body={})
    assert {bag["robot"] for bag in admin.json()["bags"]} >= {"robot1", "robot2"}


def test_another_robots_bag_is_validated_as_ones_own_and_never_shown(
    gateway, robot2_bag, robot2_uploaded
):
    answer = api(gateway, "POST", "/bags?robot=robot1", "robot1", body=robot2_bag.read_bytes())
    assert answer.status == 400
    assert "no topic /robot1/scan" in answer.error
    assert robot2_uploaded["bag_id"] not in answer.body.decode()


def test_concurrent_uploads_of_one_bag_give_exactly_one_201(gateway, server_state, tmp_path):
    bag = tmp_path / "fresh.bag"
    write_bag(bag, open_scan_stream(INTEL_LOG)[200:230], robot="robot1")
    body = bag.read_bytes()
    with ThreadPoolExecutor(8) as pool:
        answers = list(
            pool.map(
                lambda _: api(gateway, "POST", "/bags?robot=robot1", "robot1", body=body), range(8)
            )
        )
    assert sorted(answer.status for answer in answers) == [200] * 7 + [201]
    assert len({answer.json()["bag"]["bag_id"] for answer in answers}) == 1
    bag_id = answers[0].json()["bag"]["bag_id"]
    stored = open_store("local", root=server_state / "store").list(robot="robot1")
    assert [record.bag_id for record in stored].count(bag_id) == 1
    assert api(gateway, "GET", f"/bags/{bag_id}", "robot1").status == 200


def test_a_robot_token_cannot_publish_another_robots_map(
    gateway, built_map, robot2_bag, robot2_uploaded
):
    build = api(gateway, "POST", "/maps/building/build", "robot2", json_body={"robots": ["robot2"]})
    assert build.status == 403 and "maps:building" in build.error
    upload = api(gateway, "POST", "/bags?robot=robot2&build=1", "robot2", body=b"not looked at")
    assert upload.status == 403 and "maps:building" in upload.error
    # A new map is the robot's own to make; a write scope for the map lets another robot in.
    mine = api(
        gateway,
        "POST",
        "/maps/robot2_only/build",
        "robot2",
        json_body={"start": {"secs": 1}, "end": {"secs": 2}},
    )
    assert mine.status == 400 and "no bags of robot2 between" in mine.error
    team = add_token(
        gateway.tokens.path, "robot2-team", ["robot2"], ["read", "write", "maps:building"]
    )
    time.sleep(1.5)  # the gateway looks at the tokens file at most once a second
    allowed = request(
        "POST",
        f"{gateway.url}/api/v1/maps/building/build",
        headers={"Authorization": f"Bearer {team}"},
        json_body={"robots": ["robot2"], "start": {"secs": 1}, "end": {"secs": 2}},
    )
    assert allowed.status == 400 and "no bags of robot2 between" in allowed.error


def test_tokens_added_to_the_file_work_without_a_restart(gateway):
    late = add_token(gateway.tokens.path, "late-robot", ["robot1"], ["read"])
    deadline = time.monotonic() + 10
    while True:
        answer = request(
            "GET", f"{gateway.url}/api/v1/robots", headers={"Authorization": f"Bearer {late}"}
        )
        if answer.status == 200 or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    assert answer.status == 200, answer.body


def test_region_requests_are_snapped_to_cells_before_caching(gateway, built_map):
    regions = set()
    bodies = set()
    for n in range(1, 6):
        answer = api(gateway, "GET", f"/maps/building.png?x=-1&y=-1&w=5.00000{n}&h=4.0000{n}")
        assert answer.status == 200, answer.body
        regions.add(answer.headers["X-Map-Region"])
        bodies.add(answer.body)
    assert len(regions) == 1 and len(bodies) == 1
    _, _, width, height = map(float, regions.pop().split(","))
    assert 5.0 < width <= 5.2 + 1e-9 and 4.0 < height <= 4.2 + 1e-9  # whole 0.1 m cells


def test_a_token_in_the_address_never_reaches_the_log(gateway):
    token = gateway.tokens.values["reader"]
    port = int(gateway.url.rsplit(":", 1)[1])
    with socket.create_connection(("127.0.0.1", port)) as raw:
        raw.sendall(f"GET /?token={token} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
        assert raw.recv(4096).startswith(b"HTTP/1.1 302")
        raw.sendall(f"GET /api/v1/nowhere?token={token} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
        assert b"401" in raw.recv(4096).split(b"\r\n")[0]
    time.sleep(1.0)
    # rospy's log of the node (0644, in ROS_LOG_DIR) has tornado's access and error lines.
    log = (Path(os.environ["ROS_LOG_DIR"]) / f"http_gateway_{port}.log").read_text()
    assert "GET /?token=[redacted]" in log and "nowhere?token=[redacted]" in log
    assert token not in log


def test_an_idle_upload_is_dropped_and_its_spool_file_deleted(gateway, server_state):
    port = int(gateway.url.rsplit(":", 1)[1])
    header = gateway.tokens.header("robot1")["Authorization"]
    with socket.create_connection(("127.0.0.1", port)) as raw:
        raw.sendall(
            f"POST /api/v1/bags?robot=robot1 HTTP/1.1\r\nHost: x\r\nAuthorization: {header}\r\n"
            "Content-Length: 100000\r\n\r\n".encode()
            + b"\0" * 1000
        )
        raw.settimeout(60)
        started = time.monotonic()
        assert raw.recv(4096) == b""  # closed by the gateway
        waited = time.monotonic() - started
    assert waited < 45
    spool = server_state / "gateway-uploads"
    assert [path for path in spool.rglob("*") if path.is_file()] == []


def test_a_chunked_upload_far_over_the_limit_gets_a_413_naming_it(gateway, server_state):
    port = int(gateway.url.rsplit(":", 1)[1])
    header = gateway.tokens.header("robot1")["Authorization"]
    chunk = b"\0" * 2**20
    answer = b""
    with socket.create_connection(("127.0.0.1", port)) as raw:
        raw.sendall(
            f"POST /api/v1/bags?robot=robot1 HTTP/1.1\r\nHost: x\r\nAuthorization: {header}\r\n"
            "Transfer-Encoding: chunked\r\n\r\n".encode()
        )
        for _ in range(64):  # 64 MB against the fixture's 8 MB limit, with no Content-Length
            if select.select([raw], [], [], 0.05)[0]:
                answer = raw.recv(65536)
                break
            try:
                raw.sendall(f"{len(chunk):x}\r\n".encode() + chunk + b"\r\n")
            except (BrokenPipeError, ConnectionResetError):
                break
        if not answer and select.select([raw], [], [], 10)[0]:
            answer = raw.recv(65536)
    assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
    assert b"the limit is 8388608" in answer
    time.sleep(0.5)
    assert [path for path in (server_state / "gateway-uploads").rglob("*") if path.is_file()] == []


@pytest.fixture(scope="module")
def gateway_with_test_services(davinci_server, ros_test_node, server_state, tokens):
    """A second gateway whose allow-list adds two services of this test process: one that
    answers after 8 s, and a nav_msgs/GetMap that has no map (as the server's static_map)."""

    def slow(request):
        time.sleep(8)
        return ListMapsResponse(success=True, message="late")

    def no_map(request):
        raise rospy.ServiceException("no map named 'nowhere' (maps: none)")

    services = [
        rospy.Service("/hardening/slow_list_maps", ListMaps, slow),
        rospy.Service("/hardening/static_map", GetMap, no_map),
    ]
    allowed = {"/hardening/slow_list_maps": "read", "/hardening/static_map": "read"}
    running = start_gateway(
        server_state,
        tokens,
        server_state / "gateway-test-services.log",
        services=json.dumps(allowed),
        ros_timeout_s=2,
    )
    wait_for_health(running.url, running.node)
    yield running
    running.node.stop()
    for service in services:
        service.shutdown()


def test_a_slow_ros_call_is_a_504_and_blocks_no_one_else(gateway_with_test_services, built_map):
    running = gateway_with_test_services
    finished: list[str] = []

    def slow_call() -> int:
        answer = api(running, "POST", "/services/hardening/slow_list_maps", json_body={})
        finished.append("slow")
        return answer

    with ThreadPoolExecutor(3) as pool:
        slow = [pool.submit(slow_call) for _ in range(3)]
        time.sleep(0.3)
        maps = api(running, "GET", "/maps")
        finished.append("maps")
        answers = [future.result() for future in slow]
    assert maps.status == 200
    assert finished[0] == "maps"  # answered while the slow calls were still waiting
    for answer in answers:
        assert answer.status == 504
        assert "did not answer within 2 s (ros_timeout_s)" in answer.error


def test_static_map_where_no_map_exists_is_404(gateway_with_test_services):
    answer = api(gateway_with_test_services, "POST", "/services/hardening/static_map", json_body={})
    assert answer.status == 404, answer.body
    assert "no map named 'nowhere'" in answer.error


def test_a_restarted_gateway_sweeps_what_a_killed_one_left(
    davinci_server, tokens, intel_bag, tmp_path
):
    state = tmp_path / "state"
    store = open_store("local", root=state / "store")
    kept = store.put("robot1", intel_bag)
    folder = (Path(store.location) / kept.path).parent
    dead = state / "gateway-uploads" / "999999999"  # a pid no process has
    dead.mkdir(parents=True)
    (dead / "a1b2.bag").write_bytes(b"half an upload")
    debris = [folder / ".9f3c.bag.k2j1", folder / "00000000000000ab.bag"]
    for path in debris:
        path.write_bytes(b"left by a kill -9")
        os.utime(path, (time.time() - 3600, time.time() - 3600))
    running = start_gateway(state, tokens, tmp_path / "gateway.log")
    try:
        wait_for_health(running.url, running.node)
        assert not dead.exists()
        assert not any(path.exists() for path in debris)
        assert api(running, "GET", f"/bags/{kept.bag_id}").json() == asdict(kept)
    finally:
        running.node.stop()
