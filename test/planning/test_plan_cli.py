"""``davinci plan`` as a user runs it: a PNG of the Intel map with the plan, and clear refusals."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
from PIL import Image
from testpaths import ROOT

START, GOAL = "12.7,-8.5", "3.5,-20.8"


def davinci_plan(*args) -> subprocess.CompletedProcess:
    command = [sys.executable, str(ROOT / "scripts" / "davinci"), "plan", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=300)


def test_plan_is_drawn_on_the_map(intel_map_yaml, intel_map, tmp_path) -> None:
    image_path = tmp_path / "plan.png"
    result = davinci_plan(
        intel_map_yaml, "--start", START, "--goal", GOAL, "-o", image_path, "--json"
    )
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert 19 < answer["length_m"] < 21
    image = np.asarray(Image.open(image_path).convert("RGB"))
    assert image.shape[:2] == (2 * intel_map.height, 2 * intel_map.width)
    red = (image[:, :, 0] > 180) & (image[:, :, 1] < 80) & (image[:, :, 2] < 80)
    assert red.sum() > 2 * 20 / 0.05  # the path line, about two pixels per cell along 20 m


def test_impossible_plan_says_why(intel_map_yaml, tmp_path) -> None:
    result = davinci_plan(
        intel_map_yaml, "--start", "0,-100", "--goal", GOAL, "-o", tmp_path / "x.png"
    )
    assert result.returncode == 1
    assert "start_outside_map" in result.stderr and "off the map" in result.stderr
    assert not (tmp_path / "x.png").exists()
