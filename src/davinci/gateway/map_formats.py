"""A served map (nav_msgs/OccupancyGrid) in each form the gateway offers.

- ``json``: rosbridge-style JSON of the OccupancyGrid (davinci.gateway.message_conversion);
- ``ros``: its ROS 1 binary serialisation (``application/x-ros-binary``);
- ``png``: a picture for people, the map version's trajectory drawn on it when there is one;
- ``zip``: ``map.yaml`` + ``map.pgm`` exactly as map_server's map_saver writes them.

Encoded bodies are kept in a byte-bounded LRU cache: a map version never changes, so the key
(map, version, region, form) names one body for good.
"""

from __future__ import annotations

import io
import json
import tempfile
import threading
import zipfile
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path

import numpy as np
from nav_msgs.msg import OccupancyGrid

from davinci.gateway.message_conversion import message_to_binary, message_to_json
from davinci.maps import render_png, write_map_server
from davinci.ros.convert import occupancy_map

FORMS = ("json", "ros", "png", "zip")
CONTENT_TYPES = {
    "json": "application/json",
    "ros": "application/x-ros-binary",
    "png": "image/png",
    "zip": "application/zip",
}


def encode_map(grid: OccupancyGrid, form: str, trajectory: np.ndarray | None = None) -> bytes:
    """The body of ``grid`` in ``form`` (one of :data:`FORMS`)."""
    if form == "json":
        return json.dumps(message_to_json(grid), separators=(",", ":")).encode()
    if form == "ros":
        return message_to_binary(grid)
    occ_map = occupancy_map(grid)
    with tempfile.TemporaryDirectory(prefix="davinci-gateway-map-") as tmp:
        if form == "png":
            trajectories = [trajectory] if trajectory is not None else []
            return Path(render_png(Path(tmp) / "map.png", occ_map, trajectories)).read_bytes()
        if form == "zip":
            files = write_map_server(tmp, occ_map)
            body = io.BytesIO()
            with zipfile.ZipFile(body, "w", zipfile.ZIP_DEFLATED) as archive:
                for path in files:
                    archive.write(path, path.name)
            return body.getvalue()
    raise ValueError(f"unknown map form {form!r}: use one of {FORMS}")


class BodyCache:
    """Encoded bodies by key, least recently used dropped first beyond ``max_bytes``."""

    def __init__(self, max_bytes: int) -> None:
        self.max_bytes = max_bytes
        self._bodies: OrderedDict[Hashable, bytes] = OrderedDict()
        self._size = 0
        self._lock = threading.Lock()
        self._making: dict[Hashable, threading.Lock] = {}

    def get_or_make(self, key: Hashable, make: Callable[[], bytes]) -> bytes:
        """The body of ``key``, made by ``make`` once however many requests ask at the same time
        (fifty clients asking for a new map version must not encode it fifty times)."""
        with self._lock:
            if key in self._bodies:
                self._bodies.move_to_end(key)
                return self._bodies[key]
            making = self._making.setdefault(key, threading.Lock())
        with making:
            with self._lock:
                if key in self._bodies:
                    return self._bodies[key]
            try:
                body = make()  # outside the cache lock: encoding a large map takes a while
            finally:  # a failed key keeps nothing behind
                with self._lock:
                    self._making.pop(key, None)
            with self._lock:
                self._bodies[key] = body
                self._size += len(body)
                while self._size > self.max_bytes and len(self._bodies) > 1:
                    _, dropped = self._bodies.popitem(last=False)
                    self._size -= len(dropped)
        return body
