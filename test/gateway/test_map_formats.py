"""The four map forms from one OccupancyGrid, and the cache of encoded bodies."""

from __future__ import annotations

import io
import json
import subprocess
import threading
import time
import zipfile

import numpy as np
import pytest
from nav_msgs.msg import OccupancyGrid
from PIL import Image
from testpaths import INTEL_LOG

from davinci.gateway.map_formats import BodyCache, encode_map
from davinci.gateway.message_conversion import binary_to_message
from davinci.io import open_scan_stream
from davinci.io.carmen import write_carmen
from davinci.io.trajectory import read_trajectory
from davinci.maps import OccupancyMap, read_map_server
from davinci.ros.convert import occupancy_grid
from davinci.server.maps import MapRegistry


@pytest.fixture
def grid() -> OccupancyGrid:
    data = np.full((30, 40), -1, dtype=np.int8)
    data[5:25, 5:35] = 0
    data[5, 5:35] = 100
    return occupancy_grid(OccupancyMap(data, 0.1, (-2.0, -1.5, 0.0)), 1_700_000_000.5)


def test_json_and_binary_carry_the_same_grid(grid):
    as_json = json.loads(encode_map(grid, "json"))
    assert as_json["info"]["width"] == 40 and as_json["info"]["height"] == 30
    assert as_json["header"]["stamp"] == {"secs": 1_700_000_000, "nsecs": 500_000_000}
    assert as_json["data"] == list(grid.data)
    decoded = binary_to_message(OccupancyGrid, encode_map(grid, "ros"))
    assert list(decoded.data) == list(grid.data)
    assert decoded.info.resolution == pytest.approx(0.1) and decoded.header == grid.header


def test_png_draws_the_trajectory(grid):
    plain = np.asarray(Image.open(io.BytesIO(encode_map(grid, "png"))).convert("RGB"))
    trajectory = np.array([[0.0, -1.0, -0.5, 0.0], [1.0, 1.0, 0.5, 0.0]])
    drawn = np.asarray(Image.open(io.BytesIO(encode_map(grid, "png", trajectory))).convert("RGB"))
    assert plain.shape == drawn.shape == (30, 40, 3)
    assert (plain != drawn).any(axis=2).sum() > 5


def test_zip_holds_map_server_files(grid, tmp_path):
    with zipfile.ZipFile(io.BytesIO(encode_map(grid, "zip"))) as archive:
        archive.extractall(tmp_path)
    loaded = read_map_server(tmp_path / "map.yaml")
    assert loaded.width == 40 and loaded.origin == pytest.approx((-2.0, -1.5, 0.0))
    assert (loaded.data == 100).sum() == 30


def test_unknown_form(grid):
    with pytest.raises(ValueError, match="unknown map form 'gif'"):
        encode_map(grid, "gif")


def test_cache_makes_each_body_once_under_concurrency():
    cache = BodyCache(max_bytes=10)
    calls = []

    def make() -> bytes:
        calls.append(1)
        time.sleep(0.05)  # long enough for every thread to be waiting on it
        return b"body"

    bodies = []
    threads = [
        threading.Thread(target=lambda: bodies.append(cache.get_or_make("k", make)))
        for _ in range(8)
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert bodies == [b"body"] * 8 and len(calls) == 1


def test_cache_drops_least_recently_used_beyond_its_size():
    cache = BodyCache(max_bytes=10)
    cache.get_or_make("a", lambda: b"aaaa")
    cache.get_or_make("b", lambda: b"bbbb")
    cache.get_or_make("a", lambda: b"new!")  # a hit: a becomes the most recent
    cache.get_or_make("c", lambda: b"cccc")  # 12 bytes: b goes
    assert cache.get_or_make("a", lambda: b"miss") == b"aaaa"
    assert cache.get_or_make("b", lambda: b"made") == b"made"


def test_cache_keeps_nothing_for_a_key_whose_making_failed():
    cache = BodyCache(max_bytes=100)

    def failing() -> bytes:
        raise OSError("the server went away")

    for _ in range(3):
        with pytest.raises(OSError):
            cache.get_or_make(("map", 1, "png"), failing)
    assert cache._making == {} and len(cache._bodies) == 0  # no per-key lock left behind
    assert cache.get_or_make(("map", 1, "png"), lambda: b"made") == b"made"


def test_davinci_maps_png_is_the_served_png(tmp_path):
    """map.png of `davinci map` and the PNG the server serves (the web page's thumbnail is that
    URL) show the same map, pixel for pixel, trajectory and all."""
    log = tmp_path / "intel-head.clf"
    write_carmen(log, open_scan_stream(INTEL_LOG)[:60])
    out = tmp_path / "run"
    command = ["davinci", "map", str(log), "-o", str(out), "--particles", "3"]
    subprocess.run([*command, "--resolution", "0.1", "--seed", "1"], check=True, timeout=600)
    registry = MapRegistry(tmp_path / "maps")
    version = registry.publish("building", out, "job-1", ["robot1"])
    served = occupancy_grid(registry.load(version), 1_700_000_000.0)
    trajectory = read_trajectory(registry.directory(version) / "trajectory.txt")
    body = encode_map(served, "png", trajectory)
    written = np.asarray(Image.open(out / "map.png").convert("RGB"))
    np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(body)).convert("RGB")), written)
    shades = set(np.unique(written[(written[..., 0] == written[..., 1])][:, 0]))
    assert shades == {0, 205, 255}  # free, unknown and occupied only, as map_server loads it
