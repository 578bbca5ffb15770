"""`make demo` as a newcomer runs it: the pipeline ends in a served map, and no link it prints
is dead by the time it is read."""

from __future__ import annotations

import os
import signal
import subprocess
import time
import urllib.request
from pathlib import Path


def test_demo_without_serve_prints_files_not_links_to_a_stopped_server(tmp_path: Path) -> None:
    done = subprocess.run(
        ["davinci", "demo", "--no-serve", "-o", str(tmp_path / "demo")],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    ending = done.stdout.split("5/5 ", 1)[1]
    assert ending.startswith("the map was built and served")
    assert "http://" not in ending and "rosservice" not in ending and "ROS_MASTER_URI" not in ending
    assert "`davinci demo --serve` keeps it running" in ending
    map_png = next(line.split()[-1] for line in ending.splitlines() if "map image:" in line)
    assert Path(map_png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_with_serve_keeps_its_links_alive_until_stopped(tmp_path: Path) -> None:
    out = (tmp_path / "demo.out").open("w+")
    demo = subprocess.Popen(
        ["davinci", "demo", "--serve", "-o", str(tmp_path / "demo")],
        stdin=subprocess.DEVNULL,
        stdout=out,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 900
        while "Ctrl-C stops it" not in (tmp_path / "demo.out").read_text():
            assert demo.poll() is None and time.monotonic() < deadline
            time.sleep(1)
        ending = (tmp_path / "demo.out").read_text().split("5/5 ", 1)[1]
        page = next(line.split()[-1] for line in ending.splitlines() if "web page:" in line)
        time.sleep(2)  # the links stay alive after they are printed
        # As a browser opens it: the token becomes a cookie, then a redirect to the page.
        browser = urllib.request.build_opener(urllib.request.HTTPCookieProcessor())
        with browser.open(page, timeout=30) as response:
            assert response.status == 200 and "<html" in response.read().decode().lower()
    finally:
        if demo.poll() is None:
            os.killpg(demo.pid, signal.SIGTERM)
    assert demo.wait(timeout=120) == 0
