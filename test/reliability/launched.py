"""The whole server as ``roslaunch server.launch`` starts it, on a ROS master of its own and
reached over HTTP only, with what the fault tests need: node pids, kills, process lookups."""

from __future__ import annotations

import contextlib
import os
import signal
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path

from gateway.conftest import NodeProcess, RunningGateway, Tokens, wait_for_health
from gateway.http_client import api
from testpaths import free_port


@dataclass
class Launched:
    """server.launch (server, collector, gateway) on its own master."""

    gateway: RunningGateway
    launch: NodeProcess
    master_uri: str
    state_dir: Path

    def node_pid(self, node: str) -> int | None:
        """The pid of a live node, asked of the node itself through the master."""
        try:
            code, _, uri = xmlrpc.client.ServerProxy(self.master_uri).lookupNode("/test", node)
            if code != 1:
                return None
            return xmlrpc.client.ServerProxy(uri).getPid("/test")[2]
        except OSError:
            return None

    def wait_for_node(self, node: str, other_than: int | None = None, timeout: float = 120) -> int:
        deadline = time.monotonic() + timeout
        while True:
            pid = self.node_pid(node)
            if pid is not None and pid != other_than:
                return pid
            assert time.monotonic() < deadline, f"{node} did not come (back) up"
            time.sleep(0.3)

    def kill(self, node: str) -> int:
        pid = self.wait_for_node(node)
        os.kill(pid, signal.SIGKILL)
        return pid

    def wait_for_server(self, timeout: float = 120) -> None:
        deadline = time.monotonic() + timeout
        while api(self.gateway, "GET", "/maps").status != 200:
            assert time.monotonic() < deadline, self.launch.log.read_text()[-3000:]
            time.sleep(0.5)


def launch_server(tmp_path: Path, tokens: Tokens, **args: object) -> Launched:
    """server.launch with ``args``, once its gateway answers and reaches the server."""
    master_port, http_port = free_port(), free_port()
    master_uri = f"http://127.0.0.1:{master_port}/"
    env = dict(os.environ, ROS_MASTER_URI=master_uri, ROS_IP="127.0.0.1")
    env["ROS_LOG_DIR"] = str(tmp_path / "roslog")
    state = tmp_path / "state"
    command = ["roslaunch", "-p", str(master_port), "davinci", "server.launch"]
    settings = {"state_dir": state, "http_port": http_port, "tokens_file": tokens.path, **args}
    command += [f"{name}:={value}" for name, value in settings.items()]
    launch = NodeProcess(command, tmp_path / "roslaunch.log", env)
    running = Launched(
        RunningGateway(f"http://127.0.0.1:{http_port}", launch, tokens), launch, master_uri, state
    )
    wait_for_health(running.gateway.url, launch)
    running.wait_for_server()
    return running


def process_state(pid: int) -> str | None:
    """The state letter of process ``pid`` (``Z`` for a zombie), None if there is none."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def alive(pid: int) -> bool:
    return process_state(pid) not in (None, "Z")


def processes_with(text: str) -> list[int]:
    """Live processes whose command line holds ``text``."""
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        with contextlib.suppress(OSError):
            command = entry.joinpath("cmdline").read_bytes().replace(b"\0", b" ").decode()
            if text in command and alive(int(entry.name)):
                found.append(int(entry.name))
    return found
