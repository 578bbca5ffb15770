"""A second NodeManager on this machine: the smallest cluster whose tasks run on two nodes.

It joins the cluster's ResourceManager with its own ports (NodeManager RPC, localizer, web,
shuffle) and its own directories (``<state>/nodes/<name>/``: configuration, container work
directories, logs, pid), and starts from an environment without this project's venv: its tasks
find ``python3`` on the system PATH and import everything from the environment each job ships
(:mod:`davinci.hadoop.pyenv`), as on a machine of their own. docs/hadoop.md says how to add a
real machine.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time

from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.daemons import (
    DAEMONS,
    log_file,
    log_tail,
    running_pid,
    start_daemon,
    stop_daemon,
)
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.render import render_config
from davinci.hadoop.status import get_json

NODE_PORTS = ("NM_PORT", "NM_LOCALIZER_PORT", "NM_HTTP_PORT", "SHUFFLE_PORT")
NODEMANAGER = next(daemon for daemon in DAEMONS if daemon.name == "nodemanager")
RM_NODES = "/ws/v1/cluster/nodes"


def running_node_ports(cluster: ClusterConfig) -> set[int]:
    """RPC ports of the NodeManagers the ResourceManager sees running (on loopback they differ
    by port only; the RM names each ``host:port`` with the host as it resolved it)."""
    nodes = ((get_json(cluster.http_url("RM_HTTP_PORT", RM_NODES)) or {}).get("nodes")) or {}
    return {
        int(n["id"].rsplit(":", 1)[1])
        for n in nodes.get("node") or []
        if n.get("state") == "RUNNING"
    }


def environment_without_venv(environ: dict[str, str] | None = None) -> dict[str, str]:
    """``environ`` less this interpreter's venv: not on PATH, no VIRTUAL_ENV or PYTHONPATH."""
    env = dict(os.environ if environ is None else environ)
    prefix = sys.prefix
    env["PATH"] = ":".join(
        entry for entry in env.get("PATH", "").split(":") if entry and not entry.startswith(prefix)
    )
    for name in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME"):
        env.pop(name, None)
    return env


def start_local_node(
    cluster: ClusterConfig, name: str, ports: dict[str, int], timeout: float = 120.0
) -> ClusterConfig:
    """Start NodeManager ``name`` with ``ports`` (NODE_PORTS) and wait until it is running."""
    missing = sorted(set(NODE_PORTS) - set(ports))
    if missing:
        raise HadoopError(f"node {name}: ports missing: {', '.join(missing)}")
    node = dataclasses.replace(
        cluster,
        state_dir=cluster.state_dir / "nodes" / name,
        ports={**cluster.ports, **{port: ports[port] for port in NODE_PORTS}},
    )
    render_config(node)
    start_daemon(node, NODEMANAGER, environment_without_venv())
    deadline = time.monotonic() + timeout
    while node.ports["NM_PORT"] not in running_node_ports(cluster):
        if running_pid(node, NODEMANAGER) is None:
            raise HadoopError(
                f"node {name}'s NodeManager exited; {log_file(node, NODEMANAGER)} ends:\n"
                f"{log_tail(node, NODEMANAGER)}"
            )
        if time.monotonic() > deadline:
            stop_daemon(node, NODEMANAGER)  # a node that never joined is not left running
            raise HadoopError(f"node {name} did not register within {timeout:.0f} s")
        time.sleep(0.5)
    return node
