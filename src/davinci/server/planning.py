"""Global planning as a server service: costmaps of served map versions, per-robot footprints.

No ROS here (davinci.server.planning_node is the transport). A costmap is inflated once per
(map, version, radius) and kept in a small LRU cache, so a team planning on the latest map pays
for the distance transform once; a new map version gets new costmaps.
"""

from __future__ import annotations

import math
import os
import threading
from collections import OrderedDict
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from davinci.planning import Costmap, Plan, PlanningError, inflate, make_plan
from davinci.planning.planner import BAD_REQUEST
from davinci.server.core import DavinciServer, RequestError
from davinci.server.maps import MapVersion

MAP_UNKNOWN = "map_unknown"
MAX_BATCH = 1000
"""Plans one batch request may ask for (each is bounded in time by the map's size)."""
MAX_RADIUS_M = 5.0
COSTMAP_CACHE = 16
BATCH_THREADS = min(4, os.cpu_count() or 1)
"""Plans of one batch searched at once (the compiled search releases the GIL)."""


@dataclass(frozen=True)
class PlanningConfig:
    robot_radius: float = 0.2
    """Footprint (inscribed) radius in metres of a robot ``robot_radii`` does not name."""
    robot_radii: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for robot, radius in {"~robot_radius": self.robot_radius, **self.robot_radii}.items():
            check_radius(radius, robot)


def check_radius(radius: float, whose: str) -> float:
    if not (math.isfinite(radius) and 0 <= radius <= MAX_RADIUS_M):
        raise ValueError(f"footprint radius of {whose} must be 0..{MAX_RADIUS_M} m, got {radius}")
    return float(radius)


@dataclass(frozen=True)
class PlanRequest:
    start: tuple[float, float]
    goal: tuple[float, float]
    robot: str = ""
    radius: float = 0.0
    """> 0: this footprint radius instead of the robot's."""


class PlanningService:
    def __init__(self, server: DavinciServer, config: PlanningConfig) -> None:
        self.server = server
        self.config = config
        self._lock = threading.Lock()
        self._costmaps: OrderedDict[tuple[str, int, float], Costmap] = OrderedDict()

    def radius_for(self, robot: str, override: float = 0.0) -> float:
        if override > 0:
            try:
                return check_radius(override, "the request")
            except ValueError as error:
                raise PlanningError(BAD_REQUEST, str(error)) from None
        return self.config.robot_radii.get(robot, self.config.robot_radius)

    def map_version(self, map_name: str, version: int) -> MapVersion:
        try:
            return self.server.map_version(map_name, version)
        except RequestError as error:
            raise PlanningError(MAP_UNKNOWN, str(error)) from None

    def costmap(self, version: MapVersion, radius: float) -> Costmap:
        key = (version.name, version.version, radius)
        with self._lock:
            if key in self._costmaps:
                self._costmaps.move_to_end(key)
                return self._costmaps[key]
        costmap = inflate(self.server.maps.load(version), radius)
        with self._lock:
            self._costmaps[key] = costmap
            while len(self._costmaps) > COSTMAP_CACHE:
                self._costmaps.popitem(last=False)
        return costmap

    def plan(
        self,
        map_name: str,
        version: int,
        request: PlanRequest,
        *,
        tolerance: float = 0.0,
        allow_unknown: bool = False,
    ) -> tuple[MapVersion, Plan]:
        """One plan; PlanningError (with its reason) when it cannot be made."""
        found = self.map_version(map_name, version)
        return found, self._plan_on(found, request, tolerance, allow_unknown)

    def plan_many(
        self,
        map_name: str,
        version: int,
        requests: Sequence[PlanRequest],
        *,
        tolerance: float = 0.0,
        allow_unknown: bool = False,
    ) -> tuple[MapVersion, list[Plan | PlanningError]]:
        """A plan (or the reason there is none) for each request, all on one map version."""
        if len(requests) > MAX_BATCH:
            raise PlanningError(
                BAD_REQUEST, f"{len(requests)} plans asked for; one request may ask for {MAX_BATCH}"
            )
        found = self.map_version(map_name, version)
        for radius in {self.radius_for(request.robot, request.radius) for request in requests}:
            self.costmap(found, radius)  # inflated once, before the threads share it

        def answer(request: PlanRequest) -> Plan | PlanningError:
            try:
                return self._plan_on(found, request, tolerance, allow_unknown)
            except PlanningError as error:
                return error

        with ThreadPoolExecutor(BATCH_THREADS, thread_name_prefix="plan") as pool:
            return found, list(pool.map(answer, requests))

    def _plan_on(
        self, version: MapVersion, request: PlanRequest, tolerance: float, allow_unknown: bool
    ) -> Plan:
        costmap = self.costmap(version, self.radius_for(request.robot, request.radius))
        return make_plan(
            costmap, request.start, request.goal, tolerance=tolerance, allow_unknown=allow_unknown
        )
