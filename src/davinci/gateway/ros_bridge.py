"""The gateway's ROS side: calls to ROS services and the latest messages of latched topics.

Every method blocks (rospy is synchronous); the Tornado handlers run them on a thread pool. The
DAvinCi server is reached only through its ROS interface (davinci.server.node), so the gateway is a
transport like the node, never a second owner of the job queue.
"""

from __future__ import annotations

import io
import struct
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FuturesTimeout
from typing import Any

import genpy
import rospy
import rosservice
import rostopic

from davinci.gateway.message_conversion import ConversionError

SERVER_NAMESPACE = "/davinci"
# The server's messages for requests naming something that does not exist (davinci.server.core).
NOT_FOUND_MESSAGES = ("unknown job id", "no map named", "has no version", "unknown bag id")
STORE_UNAVAILABLE = "the store is unavailable"  # davinci.server.core.STORE_UNAVAILABLE
# How /davinci/localize begins an answer without a pose (davinci.server.node.NOT_LOCALIZED).
NOT_LOCALIZED_MESSAGE = "not localized"


class RosUnavailable(RuntimeError):
    """A service or topic that is not (or no longer) offered on the ROS graph."""


class RosTimeout(RosUnavailable):
    """A ROS call that did not answer within the bridge's timeout."""


class ServerRefused(ValueError):
    """The DAvinCi server answered ``success: false``; the message is its reason."""

    @property
    def not_found(self) -> bool:
        return any(phrase in str(self) for phrase in NOT_FOUND_MESSAGES)

    @property
    def unavailable(self) -> bool:
        """The server could not reach its store: a 503, as the gateway's own store errors."""
        return str(self).startswith(STORE_UNAVAILABLE)


class LatchedTopic:
    """The newest message of one topic, kept up to date by a subscriber."""

    def __init__(self, topic: str, message_class: type[genpy.Message]) -> None:
        self.message_class = message_class
        self._received = threading.Event()
        self._latest: genpy.Message | None = None
        self._subscriber = rospy.Subscriber(topic, message_class, self._store)

    def _store(self, message: genpy.Message) -> None:
        self._latest = message
        self._received.set()

    def latest(self, timeout: float) -> genpy.Message | None:
        self._received.wait(timeout)
        return self._latest


class RosBridge:
    """ROS calls with a deadline: each runs on the bridge's own threads and is given up after
    ``timeout_s`` (rospy's service calls have no timeout of their own), so a server that is
    slow to answer one client leaves the gateway's workers free for the others."""

    def __init__(self, timeout_s: float = 30.0, threads: int = 32) -> None:
        self.timeout_s = timeout_s
        self._calls = ThreadPoolExecutor(threads, thread_name_prefix="ros-call")
        self._lock = threading.Lock()
        self._service_classes: dict[str, type] = {}
        self._topics: dict[str, LatchedTopic] = {}

    # ---- services ------------------------------------------------------------------------------

    def service_class(self, service: str) -> type:
        """The service type offered at ``service`` (asked of its provider once, then cached)."""
        with self._lock:
            if service in self._service_classes:
                return self._service_classes[service]
        try:
            found = self._bounded(service, rosservice.get_service_class_by_name, service)
        except (rosservice.ROSServiceException, rosservice.ROSServiceIOException) as error:
            raise RosUnavailable(f"service {service} is not available: {error}") from None
        with self._lock:
            self._service_classes[service] = found
        return found

    def call(self, service: str, request: genpy.Message) -> genpy.Message:
        """Call ``service`` with ``request``; RosUnavailable if no node offers it, RosTimeout
        if it does not answer in time, ServerRefused if it raised an error naming something
        that does not exist (nav_msgs/GetMap has no other way to say "no such map")."""
        service_class = self.service_class(service)
        proxy = rospy.ServiceProxy(service, service_class)
        try:
            request.serialize(io.BytesIO())  # a field out of its type's range is the client's
        except (genpy.SerializationError, struct.error, TypeError, ValueError) as error:
            message = f"the request does not fit {service_class._type}: {error}"
            raise ConversionError(message) from None
        try:
            rospy.wait_for_service(service, timeout=self.timeout_s)
            return self._bounded(service, proxy, request)
        except rospy.ServiceException as error:
            if ServerRefused(str(error)).not_found:
                raise ServerRefused(str(error)) from None
            raise RosUnavailable(f"service {service} failed: {error}") from None
        except rospy.ROSException as error:
            raise RosUnavailable(f"service {service} failed: {error}") from None

    def _bounded(self, service: str, function: Callable[..., Any], *args: Any) -> Any:
        future = self._calls.submit(function, *args)
        try:
            return future.result(timeout=self.timeout_s)
        except FuturesTimeout:
            future.cancel()
            raise RosTimeout(
                f"service {service} did not answer within {self.timeout_s:g} s (ros_timeout_s)"
            ) from None

    def call_server(self, name: str, **fields: Any) -> genpy.Message:
        """Call the DAvinCi server's ``/davinci/<name>``; ServerRefused if it says no."""
        service = f"{SERVER_NAMESPACE}/{name}"
        request = self.service_class(service)._request_class(**fields)
        response = self.call(service, request)
        if not response.success:
            raise ServerRefused(response.message)
        return response

    # ---- topics --------------------------------------------------------------------------------

    def latest_message(self, topic: str, wait_s: float = 5.0) -> genpy.Message | None:
        """The newest message on ``topic`` (waiting up to ``wait_s`` for a latched one to arrive
        on first use); None if none came. RosUnavailable if nothing publishes the topic."""
        with self._lock:
            cached = self._topics.get(topic)
        if cached is None:
            message_class, _, _ = rostopic.get_topic_class(topic)
            if message_class is None:
                raise RosUnavailable(f"no node publishes topic {topic}")
            with self._lock:
                cached = self._topics.setdefault(topic, LatchedTopic(topic, message_class))
        return cached.latest(wait_s)
