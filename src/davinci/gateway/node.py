"""The ``http_gateway`` ROS node: the gateway's settings from ROS parameters, then Tornado."""

from __future__ import annotations

import asyncio
import signal
from pathlib import Path

import rospy

from davinci.gateway.app import start_server
from davinci.gateway.config import GatewayConfig
from davinci.gateway.context import GatewayContext
from davinci.gateway.ros_bridge import RosBridge
from davinci.gateway.tokens import WatchedTokenFile
from davinci.gateway.uploads import sweep_spool
from davinci.ros.params import open_store_from_params
from davinci.server.limits import Limits


def optional_path(value: str) -> Path | None:
    return Path(value) if value else None


def config_from_params() -> GatewayConfig:
    """The gateway's configuration from its private ROS parameters (see launch/server.launch)."""
    config = GatewayConfig(
        state_dir=Path(rospy.get_param("~state_dir", str(Path.home() / ".davinci"))),
        port=int(rospy.get_param("~http_port", 8080)),
        bind=rospy.get_param("~http_bind", "127.0.0.1"),
        tokens_file=optional_path(rospy.get_param("~tokens_file", "")),
        tls_cert=optional_path(rospy.get_param("~tls_cert", "")),
        tls_key=optional_path(rospy.get_param("~tls_key", "")),
        max_upload_bytes=int(float(rospy.get_param("~max_upload_mb", 512)) * 2**20),
        rate=float(rospy.get_param("~rate_per_s", 50.0)),
        burst=int(rospy.get_param("~rate_burst", 200)),
        ros_timeout_s=float(rospy.get_param("~ros_timeout_s", 30.0)),
        upload_idle_timeout_s=float(rospy.get_param("~upload_idle_timeout_s", 30.0)),
        default_map=rospy.get_param("~default_map", "building"),
        limits=Limits.from_params(rospy.get_param),
        lossless_floats=bool(rospy.get_param("~lossless_floats", False)),
    )
    services = rospy.get_param("~services", None)
    if services is not None:
        config.services = dict(services)
    topics = rospy.get_param("~topics", None)
    if topics is not None:
        config.topics = tuple(topics)
    return config


def run() -> None:
    rospy.init_node("http_gateway", disable_signals=True)
    config = config_from_params()
    if config.tokens_file is None:
        rospy.logfatal("http_gateway needs ~tokens_file (davinci token create writes one)")
        raise SystemExit(2)
    context = GatewayContext(
        config=config,
        tokens=WatchedTokenFile(config.tokens_file),
        store=open_store_from_params(config.state_dir),
        bridge=RosBridge(config.ros_timeout_s),
    )
    # What a killed gateway (or collector) left: spool files of dead processes, store debris.
    for leftover in sweep_spool(context.spool_root) + context.store.remove_debris():
        rospy.logwarn(f"http_gateway: removed {leftover}, left by a process that was killed")

    async def serve() -> None:
        server = start_server(context)
        scheme = "https" if config.tls else "http"
        rospy.loginfo(
            f"http_gateway: {scheme}://{config.bind}:{config.port}/ "
            f"({len(context.tokens)} token(s) from {config.tokens_file})"
        )
        stopped = asyncio.Event()
        loop = asyncio.get_running_loop()
        for signum in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(signum, stopped.set)
        await stopped.wait()
        server.stop()

    try:
        asyncio.run(serve())
    finally:
        rospy.signal_shutdown("http_gateway stopped")
        context.executor.shutdown(wait=False, cancel_futures=True)
