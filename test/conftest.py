"""Fixtures shared by every test package: a real roscore on loopback (paths: testpaths.py)."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Iterator

import pytest
import rospy
from testpaths import free_port


@pytest.fixture(scope="session")
def roscore(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """A real ROS master on a free loopback port; yields its URI, also exported to this process."""
    port = free_port()
    uri = f"http://127.0.0.1:{port}/"
    log_dir = tmp_path_factory.mktemp("roslog")
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(log_dir))
    env.pop("ROS_HOSTNAME", None)
    proc = subprocess.Popen(
        ["roscore", "-p", str(port)],
        env=env,
        stdout=(log_dir / "roscore.out").open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    deadline = time.monotonic() + 30
    while subprocess.run(
        ["rosparam", "get", "/rosdistro"], env=env, capture_output=True
    ).returncode:
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"roscore did not start; see {log_dir}/roscore.out")
        time.sleep(0.2)
    saved = {k: os.environ.get(k) for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_LOG_DIR")}
    os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(log_dir))
    try:
        yield uri
    finally:
        os.killpg(proc.pid, 15)
        proc.wait(timeout=30)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@pytest.fixture(scope="session")
def ros_test_node(roscore: str) -> str:
    """One rospy node for the whole test process (rospy allows a single init_node per process)."""
    if not rospy.core.is_initialized():
        rospy.init_node("davinci_tests", anonymous=True, disable_signals=True)
    return rospy.get_name()


@pytest.fixture(scope="session")
def intel_reference_map(tmp_path_factory: pytest.TempPathFactory):
    """The Intel map in intel-reference.txt's frame, as the server serves it (map_server files,
    0.05 m), rendered from the raw scans at the reference poses, leaving out every tenth scan
    (index 5 mod 10): those are the scans to localize, unseen by the map. Once per session."""
    from intel_reference import render_intel_reference_map

    return render_intel_reference_map(tmp_path_factory.mktemp("intel-map"))
