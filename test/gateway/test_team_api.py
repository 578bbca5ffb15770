"""Team builds over HTTP: two robots' bags make one map, a batch refines it, and every version's
lineage (base version, bags) is in the map listing (issue 12, points 1 and 2)."""

from __future__ import annotations

from pathlib import Path

import pytest
from testpaths import INTEL_LOG

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.team.split import split_stream

from .http_client import api, wait_for_job


@pytest.fixture(scope="module")
def scout_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The first 240 Intel scans as robots scout1 and scout2 with unrelated odometry frames."""
    folder = tmp_path_factory.mktemp("scouts")
    bags = {}
    for number, robot in enumerate(split_stream(open_scan_stream(INTEL_LOG)[:240], 2, 1), 1):
        bags[f"scout{number}"] = folder / f"scout{number}.bag"
        write_bag(bags[f"scout{number}"], robot, robot=f"scout{number}")
    return bags


def _build(gateway, name: str, body: dict) -> dict:
    answer = api(gateway, "POST", f"/maps/{name}/build", json_body=body)
    assert answer.status == 202, answer.body
    status = wait_for_job(gateway, answer.json()["job_id"], timeout=900)
    assert status["state_name"] == "succeeded", status
    return status


def test_two_robots_one_map_then_a_refinement_with_its_lineage(gateway, scout_bags) -> None:
    bag_ids = {}
    for robot, bag in scout_bags.items():
        answer = api(gateway, "POST", f"/bags?robot={robot}", body=bag.read_bytes())
        assert answer.status in (200, 201), answer.body
        bag_ids[robot] = answer.json()["bag"]["bag_id"]
    # 30 particles, the default the team figures are measured at: with the server's 5 particles
    # at 0.1 m, a 120-scan batch is sometimes refused as unplaceable (seeds 0-2 x 5, 10, 30
    # particles: 1 of 9 refused at 0.1 m, none at 0.05 m), and the lineage is what is tested here.
    _build(gateway, "scouts", {"robots": ["scout1", "scout2"], "particles": 30})
    _build(gateway, "scouts", {"robots": ["scout2"], "base_map": "scouts@1", "particles": 30})
    versions = api(gateway, "GET", "/maps?name=scouts").json()["maps"]
    assert [v["version"] for v in versions] == [1, 2]
    assert versions[0]["robots"] == ["scout1", "scout2"] and versions[0]["base_map"] == ""
    assert sorted(versions[0]["bag_ids"]) == sorted(bag_ids.values())
    assert versions[1]["base_map"] == "scouts@1" and versions[1]["bag_ids"] == [bag_ids["scout2"]]
    missing = api(gateway, "POST", "/maps/scouts/build", json_body={"base_map": "nomap"})
    assert missing.status == 400 and "no map named 'nomap'" in missing.body.decode()
