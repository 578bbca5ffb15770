"""The ``data_collector`` ROS node: per robot, a rosbag recorder plus the spool's pusher.

It records the robot's namespace (``scan``, ``odom``, camera topics when they appear, ...) and
``/tf``, ``/tf_static`` with ``rosbag record --split`` (the paper's "data collectors running as ROS
recorders"), and pushes every closed bag to the store, retrying while the store is down.

``rosbag record`` closes a split only when a message arrives after the split's duration, so the
last bag of a run would stay open while the robot is idle. The collector therefore rotates the
recorder once the robot has sent data since the last rotation and then nothing for
``idle_close`` seconds (it listens to the robot's topics itself to know), and on the
``~close_bags`` service. A new recorder starts and subscribes to every topic the old one records
before the old one is stopped, so the hand-over drops no message (at worst one lands in both
bags; the scan stream drops repeated stamps).
"""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import rosgraph
import rosnode
import rospy
from std_srvs.srv import Trigger, TriggerResponse

from davinci.collector.spool import Spool
from davinci.names import validate_name
from davinci.ros.params import open_store_from_params, robot_list

HANDOVER_TIMEOUT = 20.0
"""Seconds a new recorder gets to subscribe to the recorded topics before the old one stops."""


def topic_pattern(robot: str) -> str:
    """The topics recorded for ``robot``: everything in its namespace (scan, odom, camera topics
    when present, and what proxies publish: sensors, battery, ...) and the shared tf topics."""
    return f"/{robot}/.*|/tf|/tf_static"


class RobotCollector:
    def __init__(
        self,
        robot: str,
        spool_dir: Path,
        store,
        *,
        split_duration: float,
        split_size_mb: int,
        idle_close: float,
    ) -> None:
        self.robot = validate_name("robot", robot)
        self.spool_dir = Path(spool_dir)
        self.spool_dir.mkdir(parents=True, exist_ok=True)
        self.spool = Spool(
            self.spool_dir, robot, lambda bag: store.put(robot, bag, uploader=f"collector:{robot}")
        )
        self._split = (split_duration, split_size_mb)
        self._idle_close = idle_close
        # Unique per process: a recorder of an earlier, killed collector is told apart by name.
        self._names = (f"recorder_{robot}_{os.getpid()}_{n}" for n in itertools.count())
        stop_orphan_recorders(robot)
        for bag in self.spool.recover_active():
            rospy.logwarn(f"recovered {bag.name}, left open by an earlier recorder")
        self.recorder = self._start_recorder()
        self._last_message = 0.0
        self._unrecorded = False  # data arrived since the last rotation
        rospy.Subscriber(f"/{robot}/scan", rospy.AnyMsg, self._heard, queue_size=10)
        rospy.Subscriber(f"/{robot}/odom", rospy.AnyMsg, self._heard, queue_size=10)
        rospy.loginfo(f"recording {topic_pattern(robot)} into {self.spool_dir}")

    def _start_recorder(self) -> subprocess.Popen:
        duration, size = self._split
        self.recorder_name = next(self._names)
        command = [
            sys.executable, "-m", "davinci.collector.leash", "--",
            # Small chunks: a recorder killed outright loses only what it had not written.
            "rosbag", "record", "--split", f"--duration={duration:g}", f"--size={size}",
            "--chunksize=64",
            "-o", str(self.spool_dir / self.robot), "-e", topic_pattern(self.robot),
            f"__name:={self.recorder_name}",
        ]  # fmt: skip
        # On a leash, in a process group of its own: the collector stops it (SIGINT, so it
        # closes its bag), and the leash stops it when the collector dies, even of SIGKILL.
        return subprocess.Popen(command, stdout=subprocess.DEVNULL, start_new_session=True)

    def _heard(self, message) -> None:
        self._last_message = time.monotonic()
        self._unrecorded = True

    def tick(self) -> None:
        """Close the open bag once the robot went quiet after sending data; push closed bags."""
        if self._unrecorded and time.monotonic() - self._last_message > self._idle_close:
            self.rotate()
        self.push()

    def rotate(self) -> None:
        """Close the open bag: start the next recorder, let it subscribe, then stop this one."""
        self._unrecorded = False
        previous_name, previous = self.recorder_name, self.recorder
        open_bags = set(self.spool_dir.glob(f"{self.robot}_*.bag.active"))
        self.recorder = self._start_recorder()
        if not wait_for_subscriptions(self.recorder_name, previous_name, HANDOVER_TIMEOUT):
            rospy.logwarn(
                f"{self.recorder_name} did not subscribe to all of {previous_name}'s topics "
                f"within {HANDOVER_TIMEOUT:g} s; stopping {previous_name} anyway"
            )
        stop_recorder(previous)
        # rosbag's wrapper may exit before its recorder has renamed the bag it closed.
        deadline = time.monotonic() + HANDOVER_TIMEOUT
        while any(bag.exists() for bag in open_bags) and time.monotonic() < deadline:
            time.sleep(0.1)

    def push(self) -> None:
        result = self.spool.push_pending()
        for bag in result.pushed:
            rospy.loginfo(f"pushed {bag.name} to the store")
        for bag in result.rejected:
            rospy.logerr(f"rejected {bag.name}: see {self.spool_dir / 'rejected'}")
        if result.store_error:
            rospy.logwarn_throttle(
                10, f"{len(result.waiting)} bag(s) of {self.robot} wait: {result.store_error}"
            )
        if self.recorder.poll() is not None and not rospy.is_shutdown():
            rospy.logerr(
                f"rosbag record for {self.robot} exited ({self.recorder.returncode}); restarting it"
            )
            for bag in self.spool.recover_active():  # the bag it died with, as at start-up
                rospy.logwarn(f"recovered {bag.name}, left open by the recorder that exited")
            self.recorder = self._start_recorder()

    def stop(self) -> None:
        stop_recorder(self.recorder)
        self.spool.push_pending()


def wait_for_subscriptions(new: str, old: str, timeout: float) -> bool:
    """Wait until recorder ``new`` subscribes to every published topic recorder ``old`` records
    (a topic nobody publishes any more has nothing left to lose)."""
    master = rosgraph.Master(rospy.get_name())
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        publishers, subscribers, _ = master.getSystemState()
        published = {topic for topic, nodes in publishers if nodes}
        by_node = {
            name: {t for t, nodes in subscribers if f"/{name}" in nodes} for name in (new, old)
        }
        if by_node[old] & published <= by_node[new]:
            return True
        time.sleep(0.1)
    return False


def stop_orphan_recorders(robot: str, timeout: float = 30.0) -> None:
    """Stop recorders of ``robot`` that a killed collector left running, and wait until they are
    gone: they close their bags on the way out, which then go to the store like any other."""

    def orphans() -> list[str]:
        return [name for name in rosnode.get_node_names() if name.startswith(f"/recorder_{robot}_")]

    found = orphans()
    if not found:
        return
    rospy.logwarn(f"stopping recorders left by an earlier collector: {found}")
    rosnode.kill_nodes(found)
    deadline = time.monotonic() + timeout
    while orphans() and time.monotonic() < deadline:
        time.sleep(0.2)
    time.sleep(1.0)  # the process renames its bag after leaving the master


def stop_recorder(recorder: subprocess.Popen) -> None:
    """Stop a recorder so that it closes its bag (rosbag record does on SIGINT; the leash
    passes it on), and kill its whole process group if it does not."""
    if recorder.poll() is None:
        recorder.send_signal(signal.SIGINT)
        try:
            recorder.wait(timeout=40)
        except subprocess.TimeoutExpired:
            os.killpg(recorder.pid, signal.SIGKILL)
            recorder.wait()


class CollectorNode:
    """The node: one :class:`RobotCollector` per robot, a timer, and ``~close_bags``."""

    def __init__(self, collectors: list[RobotCollector], period: float) -> None:
        self.collectors = collectors
        self._lock = threading.Lock()  # the timer and the service run on different threads
        rospy.Service("~close_bags", Trigger, self.close_bags)
        rospy.Timer(rospy.Duration(period), lambda event: self.tick())
        rospy.on_shutdown(self.stop)

    def tick(self) -> None:
        with self._lock:
            for collector in self.collectors:
                collector.tick()

    def close_bags(self, request) -> TriggerResponse:
        """Close every robot's open bag now and push it (e.g. before asking for a map)."""
        with self._lock:
            for collector in self.collectors:
                collector.rotate()
                collector.push()
        waiting = sum(len(c.spool.closed_bags()) for c in self.collectors)
        if waiting:
            return TriggerResponse(success=False, message=f"{waiting} bag(s) wait for the store")
        return TriggerResponse(success=True, message="all recorded bags are in the store")

    def stop(self) -> None:
        with self._lock:
            for collector in self.collectors:
                collector.stop()


def main() -> int:
    rospy.init_node("data_collector")
    state_dir = Path(rospy.get_param("~state_dir", str(Path.home() / ".davinci")))
    store = open_store_from_params(state_dir)
    spool_root = Path(rospy.get_param("~spool_dir", str(state_dir / "spool")))
    collectors = [
        RobotCollector(
            robot,
            spool_root / robot,
            store,
            split_duration=float(rospy.get_param("~split_duration", 60.0)),
            split_size_mb=int(rospy.get_param("~split_size_mb", 256)),
            idle_close=float(rospy.get_param("~idle_close", 10.0)),
        )
        for robot in robot_list(rospy.get_param("~robots", "robot1"))
    ]
    CollectorNode(collectors, period=float(rospy.get_param("~push_period", 2.0)))
    rospy.spin()
    return 0
