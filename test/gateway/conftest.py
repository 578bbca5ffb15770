"""Gateway test fixtures: tokens, real bags, the real DAvinCi server node and the gateway node.

The server and gateway run as their real scripts against the session's roscore; they live for
the whole test/gateway package (the server's node and service names are unique on a ROS graph).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import rospy
from testpaths import INTEL_LOG, ROOT, free_port

from davinci.gateway.tokens import token_entry
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag

from .http_client import api, wait_for_job

# name -> (robots, scopes) of the tokens every gateway test can use
PRINCIPALS = {
    "admin": (["*"], ["read", "write"]),
    "robot1": (["robot1"], ["read", "write"]),
    "robot2": (["robot2"], ["read", "write"]),
    "reader": (["*"], ["read"]),
}


@dataclass
class Tokens:
    path: Path
    values: dict[str, str]

    def header(self, name: str) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.values[name]}"}


@pytest.fixture(scope="package")
def tokens(tmp_path_factory: pytest.TempPathFactory) -> Tokens:
    from ruamel.yaml import YAML

    path = tmp_path_factory.mktemp("tokens") / "tokens.yaml"
    values = {name: f"dvt_test-token-of-{name}-0123456789abcdef" for name in PRINCIPALS}
    entries = [token_entry(name, values[name], *PRINCIPALS[name]) for name in PRINCIPALS]
    with path.open("w") as out:
        YAML(typ="safe").dump({"tokens": entries}, out)
    return Tokens(path, values)


@pytest.fixture(scope="package")
def intel_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The first 60 scans of the Intel log as robot1's bag."""
    path = tmp_path_factory.mktemp("bags") / "intel-60.bag"
    write_bag(path, open_scan_stream(INTEL_LOG)[:60], robot="robot1")
    return path


@pytest.fixture(scope="package")
def other_intel_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Scans 60..100 of the Intel log: different content from intel_bag."""
    path = tmp_path_factory.mktemp("bags") / "intel-60-100.bag"
    write_bag(path, open_scan_stream(INTEL_LOG)[60:100], robot="robot1")
    return path


class NodeProcess:
    """A ROS node (or roslaunch) run as a subprocess in a process group of its own."""

    def __init__(self, command: list[str], log: Path, env: dict[str, str] | None = None) -> None:
        self.log = log
        self.process = subprocess.Popen(
            command,
            stdout=log.open("w"),
            stderr=subprocess.STDOUT,
            env=env or dict(os.environ),
            start_new_session=True,
        )

    @classmethod
    def script(cls, script: str, params: dict[str, object], log: Path) -> NodeProcess:
        """scripts/<script> with private parameters (``_name:=value``)."""
        # ``__name`` and the like are ROS special arguments; the rest are private parameters.
        args = [
            f"{name}:={value}" if name.startswith("__") else f"_{name}:={value}"
            for name, value in params.items()
        ]
        return cls([sys.executable, str(ROOT / "scripts" / script), *args], log)

    def check_alive(self) -> None:
        if self.process.poll() is not None:
            raise RuntimeError(f"{self.log.name} exited:\n{self.log.read_text()[-3000:]}")

    def stop(self) -> None:
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGINT)  # rospy and roslaunch stop cleanly on it
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()


@pytest.fixture(scope="package")
def server_state(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("davinci-state")


@pytest.fixture(scope="package")
def davinci_server(roscore: str, ros_test_node: str, server_state: Path) -> Iterator[NodeProcess]:
    """The real davinci_server node: 5 particles at 0.1 m keep test map jobs short."""
    node = NodeProcess.script(
        "davinci_server",
        {
            "state_dir": server_state,
            "robots": "robot1,robot2",
            "particles": 5,
            "resolution": 0.1,
            "tasks": 1,
            "default_map": "building",
        },
        server_state / "server.log",
    )
    deadline = time.monotonic() + 60
    while True:
        node.check_alive()
        try:
            rospy.wait_for_service("/davinci/list_maps", timeout=1.0)
            break
        except rospy.ROSException:
            if time.monotonic() > deadline:
                node.stop()
                raise RuntimeError(
                    f"davinci_server did not start:\n{node.log.read_text()}"
                ) from None
    yield node
    node.stop()


@dataclass
class RunningGateway:
    url: str
    node: NodeProcess
    tokens: Tokens


def wait_for_health(url: str, node: NodeProcess, context=None) -> None:
    deadline = time.monotonic() + 60
    while True:
        node.check_alive()
        try:
            with urllib.request.urlopen(f"{url}/healthz", timeout=2, context=context) as answer:
                if json.load(answer)["status"] == "ok":
                    return
        except (urllib.error.URLError, ConnectionError):
            pass
        if time.monotonic() > deadline:
            node.stop()
            raise RuntimeError(f"http_gateway did not come up:\n{node.log.read_text()}")
        time.sleep(0.2)


def start_gateway(state_dir: Path, tokens: Tokens, log: Path, **params: object) -> RunningGateway:
    port = free_port()
    node = NodeProcess.script(
        "http_gateway",
        {
            "__name": f"http_gateway_{port}",
            "state_dir": state_dir,
            "http_port": port,
            "http_bind": "127.0.0.1",
            "tokens_file": tokens.path,
            **params,
        },
        log,
    )
    scheme = "https" if params.get("tls_cert") else "http"
    return RunningGateway(f"{scheme}://127.0.0.1:{port}", node, tokens)


@pytest.fixture(scope="package")
def gateway(
    davinci_server: NodeProcess, server_state: Path, tokens: Tokens
) -> Iterator[RunningGateway]:
    """The real http_gateway node beside the server (uploads limited to 8 MB for the tests)."""
    running = start_gateway(
        server_state,
        tokens,
        server_state / "gateway.log",
        max_upload_mb=8,
        rate_per_s=1000,
        upload_idle_timeout_s=5,
    )
    wait_for_health(running.url, running.node)
    yield running
    running.node.stop()


@pytest.fixture(scope="package")
def built_map(gateway: RunningGateway, intel_bag: Path) -> dict:
    """robot1 uploads the Intel slice with build=1; the job is polled until the map is served."""
    answer = api(
        gateway, "POST", "/bags?robot=robot1&build=1", "robot1", body=intel_bag.read_bytes()
    )
    assert answer.status == 201, answer.body
    upload = answer.json()
    status = wait_for_job(gateway, upload["job_id"])
    assert status["state_name"] == "succeeded", status
    return {"upload": upload, "job": status}
