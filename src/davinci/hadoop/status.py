"""What a running cluster reports about itself, over its own HTTP interfaces.

HDFS from the NameNode's JMX servlet, YARN from the ResourceManager's REST API: both answer in
milliseconds, with no JVM to start.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import Any

from davinci.hadoop.cluster import ClusterConfig

NAMENODE_INFO = "/jmx?qry=Hadoop:service=NameNode,name=NameNodeInfo"
FS_STATE = "/jmx?qry=Hadoop:service=NameNode,name=FSNamesystemState"
RM_METRICS = "/ws/v1/cluster/metrics"
RM_APPS = "/ws/v1/cluster/apps?states=NEW,NEW_SAVING,SUBMITTED,ACCEPTED,RUNNING"


@dataclass
class ClusterStatus:
    hdfs_up: bool = False
    safe_mode: str = ""  # the NameNode's safe-mode message; empty once it has left safe mode
    live_datanodes: int = 0
    capacity_bytes: int = 0
    remaining_bytes: int = 0
    used_bytes: int = 0
    yarn_up: bool = False
    active_nodemanagers: int = 0
    total_memory_mb: int = 0
    total_vcores: int = 0
    running_applications: list[dict[str, Any]] = field(default_factory=list)

    @property
    def ready(self) -> bool:
        """HDFS out of safe mode with a live DataNode, and a NodeManager registered."""
        return (
            self.hdfs_up
            and not self.safe_mode
            and self.live_datanodes > 0
            and self.yarn_up
            and self.active_nodemanagers > 0
        )


def get_json(url: str, timeout: float = 2.0) -> dict[str, Any] | None:
    """The JSON a daemon's HTTP interface answers at ``url``; None if it does not answer."""
    try:
        with urllib.request.urlopen(url, timeout=timeout) as response:
            return json.load(response)
    except (urllib.error.URLError, OSError, ValueError):
        return None


def _jmx_bean(cluster: ClusterConfig, query: str, timeout: float) -> dict[str, Any] | None:
    data = get_json(cluster.http_url("NAMENODE_HTTP_PORT", query), timeout)
    beans = (data or {}).get("beans") or []
    return beans[0] if beans else None


def cluster_status(cluster: ClusterConfig, timeout: float = 2.0) -> ClusterStatus:
    status = ClusterStatus()
    info = _jmx_bean(cluster, NAMENODE_INFO, timeout)
    state = _jmx_bean(cluster, FS_STATE, timeout)
    if info is not None and state is not None:
        status.hdfs_up = True
        status.safe_mode = info.get("Safemode", "")
        status.live_datanodes = int(state.get("NumLiveDataNodes", 0))
        status.capacity_bytes = int(state.get("CapacityTotal", 0))
        status.remaining_bytes = int(state.get("CapacityRemaining", 0))
        status.used_bytes = int(state.get("CapacityUsed", 0))
    metrics = get_json(cluster.http_url("RM_HTTP_PORT", RM_METRICS), timeout)
    if metrics is not None and "clusterMetrics" in metrics:
        cluster_metrics = metrics["clusterMetrics"]
        status.yarn_up = True
        status.active_nodemanagers = int(cluster_metrics.get("activeNodes", 0))
        status.total_memory_mb = int(cluster_metrics.get("totalMB", 0))
        status.total_vcores = int(cluster_metrics.get("totalVirtualCores", 0))
        apps = get_json(cluster.http_url("RM_HTTP_PORT", RM_APPS), timeout) or {}
        status.running_applications = list(((apps.get("apps") or {}).get("app")) or [])
    return status


def format_status(status: ClusterStatus) -> str:
    gib = 1024**3
    lines = []
    if status.hdfs_up:
        mode = f"safe mode ({status.safe_mode.strip()})" if status.safe_mode else "read-write"
        lines.append(
            f"HDFS  up, {mode}; live DataNodes: {status.live_datanodes}; capacity "
            f"{status.capacity_bytes / gib:.1f} GiB, used {status.used_bytes / gib:.3f} GiB, "
            f"remaining {status.remaining_bytes / gib:.1f} GiB"
        )
    else:
        lines.append("HDFS  down (NameNode does not answer)")
    if status.yarn_up:
        lines.append(
            f"YARN  up; NodeManagers: {status.active_nodemanagers}; "
            f"{status.total_memory_mb} MB, {status.total_vcores} vcores"
        )
        lines.append(f"applications running: {len(status.running_applications)}")
        for app in status.running_applications:
            lines.append(
                f"  {app.get('id')}  {app.get('state')}  {app.get('name')}  "
                f"{float(app.get('progress', 0)):.0f}%"
            )
    else:
        lines.append("YARN  down (ResourceManager does not answer)")
    return "\n".join(lines)
