"""The planning service on a real server (real store, map registry): costmaps cached per map
version and footprint, batches answered per plan, refusals with reasons."""

from __future__ import annotations

import numpy as np
import pytest

from davinci.bench.planning_service import seed_map
from davinci.maps import OccupancyMap
from davinci.planning import PlanningError
from davinci.server.building import build_map_files
from davinci.server.core import DavinciServer, ServerConfig
from davinci.server.planning import MAX_BATCH, PlanningConfig, PlanningService, PlanRequest


def room(door: bool = True) -> OccupancyMap:
    """4 m x 2 m at 0.05 m, a wall at x = 2 m with (or without) a door."""
    data = np.zeros((40, 80), dtype=np.int8)
    data[[0, 39], :] = data[:, [0, 79]] = data[:, 40] = 100
    if door:
        data[14:26, 40] = 0
    return OccupancyMap(data, 0.05, (0.0, 0.0, 0.0))


@pytest.fixture
def service(tmp_path, store) -> PlanningService:
    state = tmp_path / "state"
    seed_map(state, "room", room())
    server = DavinciServer(ServerConfig(state_dir=state, robots=["robot1"]), store, build_map_files)
    return PlanningService(server, PlanningConfig(0.15, {"wide": 0.35}))


def test_costmaps_are_cached_per_version_and_radius(service, tmp_path) -> None:
    version = service.map_version("room", 0)
    assert service.costmap(version, 0.15) is service.costmap(version, 0.15)
    assert service.costmap(version, 0.35) is not service.costmap(version, 0.15)
    seed_map(tmp_path / "state", "room", room(door=False))  # version 2: no door
    newer = service.map_version("room", 0)
    assert newer.version == 2 and service.costmap(newer, 0.15) is not service.costmap(version, 0.15)
    through_door = PlanRequest((0.5, 0.5), (3.5, 1.5), "robot1")
    assert service.plan("room", 1, through_door)[1].length > 3.0
    with pytest.raises(PlanningError, match="unreachable"):
        service.plan("room", 2, through_door)


def test_robot_radii_and_overrides(service) -> None:
    assert service.radius_for("robot1") == 0.15 and service.radius_for("wide") == 0.35
    assert service.radius_for("wide", 0.1) == 0.1
    with pytest.raises(PlanningError, match="footprint radius"):
        service.radius_for("robot1", 50.0)
    # The door (0.6 m) is too narrow for the wide robot's 0.7 m.
    with pytest.raises(PlanningError) as caught:
        service.plan("room", 0, PlanRequest((0.5, 0.5), (3.5, 1.5), "wide"))
    assert caught.value.reason == "goal_unreachable"


def test_batches_answer_every_request_and_are_bounded(service) -> None:
    requests = [
        PlanRequest((0.5, 0.5), (3.5, 1.5)),
        PlanRequest((2.0, 0.3), (3.5, 1.5)),  # in the wall
        PlanRequest((0.5, 0.5), (1.5, 1.5), "wide"),
    ] * 10
    version, answers = service.plan_many("room", 0, requests)
    assert version.version == 1 and len(answers) == 30
    reasons = [getattr(answer, "reason", "") for answer in answers[:3]]
    assert reasons == ["", "start_in_collision", ""]
    with pytest.raises(PlanningError, match=f"one request may ask for {MAX_BATCH}"):
        service.plan_many("room", 0, requests[:1] * (MAX_BATCH + 1))
    with pytest.raises(PlanningError) as caught:
        service.plan_many("nowhere", 0, requests)
    assert caught.value.reason == "map_unknown"
