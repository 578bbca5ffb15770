"""`catkin_make install` gives a package that runs from its install space alone: `davinci map`,
the server and its HTTP gateway (with the web page's static files), none of it read from the
checkout."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from testpaths import INTEL_LOG, ROOT, free_port

from davinci.io import open_scan_stream
from davinci.io.carmen import write_carmen

PACKAGE_PARTS = (
    "package.xml",
    "CMakeLists.txt",
    "setup.py",
    "msg",
    "srv",
    "src",
    "scripts",
    "launch",
)


def in_install_space(install: Path, command: str, env: dict, **kwargs):
    """``command`` in bash with only the install space sourced (not the checkout's devel)."""
    return subprocess.run(
        ["bash", "-c", f"source {install}/setup.bash && {command}"], env=env, text=True, **kwargs
    )


def test_catkin_make_install_runs_map_server_and_gateway(tmp_path: Path) -> None:
    workspace, install = tmp_path / "ws", tmp_path / "install"
    (workspace / "src" / "davinci").mkdir(parents=True)
    for part in PACKAGE_PARTS:
        (workspace / "src" / "davinci" / part).symlink_to(ROOT / part)
    build = subprocess.run(
        [
            "catkin_make",
            "-C",
            str(workspace),
            "install",
            f"-DPYTHON_EXECUTABLE={sys.executable}",
            f"-DCMAKE_INSTALL_PREFIX={install}",
            "-DCATKIN_ENABLE_TESTING=OFF",
        ],
        cwd=workspace,
        env=dict(os.environ, PATH="/usr/bin:/bin"),
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    # A shell that never sourced the checkout: ROS's own setup, then the install space.
    env = {k: v for k, v in os.environ.items() if not k.startswith(("ROS_", "CMAKE_", "PYTHON"))}
    env["PATH"] = f"{Path(sys.executable).parent}:/usr/bin:/bin"
    env.update(HOME=str(tmp_path / "home"), ROS_LOG_DIR=str(tmp_path / "roslog"))
    probe = in_install_space(
        install,
        "rospack find davinci && python -c 'import davinci.slam.mapreduce as m, "
        "davinci.gateway.page as p, davinci.server.core; print(m.__file__); print(p.STATIC_DIR)'",
        env,
        capture_output=True,
    )
    assert probe.returncode == 0, probe.stderr
    share, mapping_file, static_dir = probe.stdout.split()
    assert share == str(install / "share" / "davinci")
    assert Path(mapping_file).is_relative_to(install) and not Path(mapping_file).is_symlink()
    assert {p.name for p in Path(static_dir).iterdir()} >= {"index.html", "app.js", "style.css"}

    log = tmp_path / "intel-head.clf"
    write_carmen(log, open_scan_stream(INTEL_LOG)[:30])
    mapped = in_install_space(
        install,
        f"rosrun davinci davinci map {log} -o {tmp_path / 'out'} --particles 2 --seed 1",
        env,
        capture_output=True,
        timeout=600,
    )
    assert mapped.returncode == 0, mapped.stderr[-2000:]
    assert "scans: 30 in " in mapped.stdout and (tmp_path / "out" / "map.yaml").is_file()

    tokens = tmp_path / "tokens.yaml"
    token = in_install_space(
        install, f"rosrun davinci davinci token create t --file {tokens}", env,
        capture_output=True, check=True,
    ).stdout.strip()  # fmt: skip
    port, master = free_port(), f"http://127.0.0.1:{free_port()}/"
    env.update(ROS_MASTER_URI=master, ROS_IP="127.0.0.1")
    launch = subprocess.Popen(
        [
            "bash",
            "-c",
            f"source {install}/setup.bash && exec roslaunch davinci server.launch "
            f"state_dir:={tmp_path / 'state'} tokens_file:={tokens} http_port:={port}",
        ],
        env=env,
        stdout=(tmp_path / "launch.log").open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        page = f"http://127.0.0.1:{port}/"
        deadline = time.monotonic() + 180
        while True:
            assert launch.poll() is None, (tmp_path / "launch.log").read_text()[-3000:]
            try:
                request = urllib.request.Request(page, headers={"Authorization": f"Bearer {token}"})
                with urllib.request.urlopen(request, timeout=5) as response:
                    html = response.read().decode()
                break
            except OSError:
                assert time.monotonic() < deadline, (tmp_path / "launch.log").read_text()[-3000:]
                time.sleep(1)
        assert "<html" in html.lower()
        # The gateway may answer before the server node has offered its services.
        deadline = time.monotonic() + 120
        while True:
            listed = in_install_space(
                install, "rosservice call /davinci/list_maps '{}'", env, capture_output=True,
                timeout=60,
            )  # fmt: skip
            if listed.returncode == 0 or time.monotonic() > deadline:
                break
            time.sleep(1)
        assert listed.returncode == 0, listed.stderr
        nodes = in_install_space(install, "rosnode list", env, capture_output=True).stdout
        assert {"/davinci_server", "/data_collector", "/http_gateway"} <= set(nodes.split())
        running = in_install_space(
            install, "rosnode info /davinci_server | grep Pid", env, capture_output=True
        ).stdout
        pid = int(running.split()[-1])
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().decode()
        assert str(install / "lib" / "davinci" / "davinci_server") in cmdline
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        launch.wait(timeout=60)
