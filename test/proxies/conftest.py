"""Fixtures for the proxy tests: emulated robots, proxy nodes as real processes, a test node."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import rosgraph
import rospy
from std_srvs.srv import Trigger

from davinci.emulators.roomba_pty import RoombaPtyEmulator
from davinci.emulators.rovio_http import RovioEmulator
from davinci.store import open_store

ROOT = Path(__file__).resolve().parents[2]
WAIT_S = 30.0  # generous: the machine is shared; nothing here asserts on speed


def wait_until(
    condition: Callable[[], Any], what: str, timeout: float = WAIT_S, log: Callable[[], str] = str
) -> Any:
    """Poll condition until it returns something truthy; fail naming what was awaited (and
    showing the log, e.g. a proxy process's output)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = condition()
        if result:
            return result
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}\n{log()}")


@contextlib.contextmanager
def recording(bag_path: Path, topics: list[str]) -> Iterator[None]:
    """The DAvinCi data collector (a real ``data_collector`` node with a local store) recording
    the robot of ``topics``; when the block ends its bag is closed, pushed to the store, and
    copied to ``bag_path``."""
    robot = next(t.split("/")[1] for t in topics if t.count("/") >= 2)
    state = bag_path.with_suffix(".state")
    collector = subprocess.Popen(
        ["rosrun", "davinci", "data_collector", f"__name:=collector_{robot}",
         f"_robots:={robot}", f"_state_dir:={state}", "_idle_close:=300"],
        stdout=bag_path.with_suffix(".log").open("w"),
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )  # fmt: skip
    close_bags = f"/collector_{robot}/close_bags"
    store = open_store("local", root=state / "store")
    try:
        rospy.wait_for_service(close_bags, timeout=WAIT_S)
        yield
        for topic in topics:  # the recorder subscribes to a robot's topics once they appear
            wait_until(lambda t=topic: _recorder_subscribed(t), f"the recorder on {topic}")
        assert rospy.ServiceProxy(close_bags, Trigger)().success
        # Listed before the collector stops: it records on into a next bag, which a slow machine
        # fills with a few messages and the shutdown pushes too.
        records = store.list(robot=robot)
    finally:
        os.killpg(collector.pid, signal.SIGINT)
        collector.wait(timeout=WAIT_S)
    assert len(records) == 1, records
    store.fetch(records[0].bag_id, bag_path)


def _recorder_subscribed(topic: str) -> bool:
    _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
    nodes = next((nodes for name, nodes in subscribers if name == topic), [])
    return any(node.startswith("/record") for node in nodes)


class TopicLog:
    """Every message received on a topic, for assertions from the test thread."""

    def __init__(self, topic: str, message_type: type) -> None:
        self.messages: list[Any] = []
        self._lock = threading.Lock()
        self._subscriber = rospy.Subscriber(topic, message_type, self._on_message, queue_size=100)

    def _on_message(self, message: Any) -> None:
        with self._lock:
            self.messages.append(message)

    def latest(self) -> Any:
        with self._lock:
            return self.messages[-1] if self.messages else None

    def count(self) -> int:
        with self._lock:
            return len(self.messages)

    def close(self) -> None:
        self._subscriber.unregister()


class ProxyProcess:
    """A proxy node script run as its own process, its log kept for assertions."""

    def __init__(self, script: str, params: dict[str, object], log_path: Path) -> None:
        self.log_path = log_path
        # A node name per robot: private parameters live on the master under the node's name
        # and would otherwise leak from one test's proxy into the next.
        args = [
            sys.executable,
            str(ROOT / "scripts" / script),
            f"__name:={script}_{params['robot']}",
        ]
        args += [f"_{key}:={value}" for key, value in params.items()]
        self.process = subprocess.Popen(
            args,
            stdout=log_path.open("w"),
            stderr=subprocess.STDOUT,
            env=dict(os.environ, PYTHONUNBUFFERED="1"),
            start_new_session=True,
        )

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def stop(self) -> int:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)  # rospy shuts down cleanly on SIGINT
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode


@pytest.fixture
def start_proxy(ros_test_node: str, tmp_path: Path) -> Iterator[Callable[..., ProxyProcess]]:
    started: list[ProxyProcess] = []

    def start(script: str, **params: object) -> ProxyProcess:
        proxy = ProxyProcess(script, params, tmp_path / f"{script}-{len(started)}.log")
        started.append(proxy)
        return proxy

    yield start
    for proxy in started:
        proxy.stop()


@pytest.fixture
def roomba(tmp_path: Path) -> Iterator[RoombaPtyEmulator]:
    with RoombaPtyEmulator(tmp_path / "roomba0") as emulator:
        yield emulator


@pytest.fixture
def rovio() -> Iterator[RovioEmulator]:
    with RovioEmulator(user="admin", password="s3cret") as emulator:
        yield emulator


@pytest.fixture
def topic_log() -> Iterator[Callable[[str, type], TopicLog]]:
    logs: list[TopicLog] = []

    def subscribe(topic: str, message_type: type) -> TopicLog:
        logs.append(TopicLog(topic, message_type))
        return logs[-1]

    yield subscribe
    for log in logs:
        log.close()
