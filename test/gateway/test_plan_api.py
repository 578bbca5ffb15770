"""POST /api/v1/maps/{name}/plan through the real gateway and server nodes, and the web page
drawing a plan between two clicked points in headless Chromium. The Intel map (from the
reference poses) is put into the running server's map registry as map ``intel``."""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

import numpy as np
import pytest
from testpaths import INTEL_LOG, INTEL_REFERENCE

from davinci.bench.planning import random_pairs
from davinci.bench.planning_service import seed_map
from davinci.bench.reference_map import cached_map_at_poses
from davinci.maps import OccupancyMap, read_map_server

from .chromium import Chromium, DevToolsPage
from .http_client import api

START, GOAL = [12.7, -8.5], [3.5, -20.8]


@pytest.fixture(scope="module")
def intel(gateway, server_state: Path, tmp_path_factory) -> OccupancyMap:
    occ_map = read_map_server(
        cached_map_at_poses(tmp_path_factory.mktemp("intel"), INTEL_LOG, INTEL_REFERENCE)
    )
    seed_map(server_state, "intel", occ_map)
    return occ_map


def plan(gateway, body, who: str = "admin", map_name: str = "intel"):
    return api(gateway, "POST", f"/maps/{map_name}/plan", who, json_body=body)


def test_single_plan_as_json(gateway, intel) -> None:
    answer = plan(gateway, {"start": START, "goal": [*GOAL, 1.5]}, who="reader")
    assert answer.status == 200, answer.body
    body = answer.json()
    path = np.array(body["path"])
    assert body["frame_id"] == "map" and body["version"] == 1
    assert np.allclose(path[0, :2], START) and np.allclose(path[-1], [*GOAL, 1.5])
    assert body["length"] == pytest.approx(np.hypot(*np.diff(path[:, :2], axis=0).T).sum())


@pytest.mark.parametrize(
    ("body", "map_name", "who", "status", "words"),
    [
        ({"start": [0.0, -100.0], "goal": GOAL}, "intel", "admin", 422, "off the map"),
        ({"start": START, "goal": GOAL}, "nowhere", "admin", 404, "no map named"),
        ({"start": START}, "intel", "admin", 400, "needs goal"),
        ({"start": START, "goal": ["a", 1]}, "intel", "admin", 400, "must be a number"),
        ({"start": START, "goal": GOAL, "speed": 1}, "intel", "admin", 400, "unknown field"),
        ({"start": START, "goal": GOAL, "robot": "robot2"}, "intel", "robot1", 403, "robot2"),
        ({"plans": [{"start": START, "goal": GOAL}] * 201}, "intel", "admin", 400, "1 to 200"),
    ],
)
def test_refusals_say_why(gateway, intel, body, map_name, who, status, words) -> None:
    answer = plan(gateway, body, who=who, map_name=map_name)
    assert answer.status == status and words in answer.error, answer.body


def test_unreachable_goal_is_422_with_its_reason(gateway, intel) -> None:
    answer = plan(gateway, {"start": START, "goal": GOAL, "radius": 2.0})
    assert answer.status == 422
    assert answer.json()["reason"] in ("start_in_collision", "goal_in_collision")


def test_batch_of_100_for_a_team(gateway, intel) -> None:
    pairs = random_pairs(intel, 100, seed=4)
    body = {
        "plans": [
            {"robot": f"robot{1 + k % 2}", "start": list(s), "goal": list(g)}
            for k, (s, g) in enumerate(pairs.tolist())
        ]
    }
    began = time.perf_counter()
    answer = plan(gateway, body)
    print(f"100 plans over HTTP in {time.perf_counter() - began:.2f} s")
    assert answer.status == 200, answer.body
    plans = answer.json()["plans"]
    assert len(plans) == 100 and 0 < sum(p["planned"] for p in plans) < 100
    assert all(("path" in p) == p["planned"] and (p["reason"] == "") == p["planned"] for p in plans)


def test_page_draws_a_plan_between_two_clicks(gateway, intel, tmp_path) -> None:
    admin = gateway.tokens.values["admin"]
    x0, y0 = intel.origin[:2]
    pixels = [
        ((x - x0) / intel.resolution, intel.height - (y - y0) / intel.resolution)
        for x, y in (START, GOAL)
    ]
    browser = Chromium(tmp_path / "profile")

    async def drive() -> dict:
        page = await DevToolsPage.connect(browser.page_websocket_url())
        try:
            await page.navigate(f"{gateway.url}/?token={admin}")
            figure = "document.querySelector('figure[data-map=\"intel\"]')"
            await page.wait_for(f"{figure} && {figure}.querySelector('img').complete")
            for u, v in pixels:
                await page.evaluate(
                    f"""(() => {{
                    const svg = {figure}.querySelector('svg.plan');
                    const box = svg.getBoundingClientRect();
                    svg.dispatchEvent(new MouseEvent('click', {{bubbles: true,
                      clientX: box.left + {u} * box.width / {intel.width},
                      clientY: box.top + {v} * box.height / {intel.height}}}));
                    }})()"""
                )
            points = await page.wait_for(f"{figure}.dataset.planPoints")
            status = await page.evaluate(f"{figure}.dataset.planStatus")
            line = await page.evaluate(
                f"{figure}.querySelector('polyline.path').getAttribute('points')"
            )
            return {"points": int(points), "status": status, "line": line}
        finally:
            await page.close()

    try:
        seen = asyncio.run(drive())
    finally:
        browser.close()
    # Clicks land on whole screen pixels: the page's plan is the API's to within a cell or two.
    expected = plan(gateway, {"start": START, "goal": GOAL}).json()
    assert seen["points"] == pytest.approx(len(expected["path"]), abs=5)
    assert float(seen["status"].removesuffix(" m")) == pytest.approx(expected["length"], abs=0.15)
    line = np.array([[float(v) for v in point.split(",")] for point in seen["line"].split()])
    assert line[0] == pytest.approx(pixels[0], abs=1.5) and line[-1] == pytest.approx(
        pixels[1], abs=1.5
    )
