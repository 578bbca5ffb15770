"""``davinci hadoop format|start|stop|status``: a real pseudo-distributed Hadoop on loopback."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from davinci.hadoop.cluster import (
    DEFAULT_PORT_BASE,
    ClusterConfig,
    default_state_dir,
    ports_from_base,
)
from davinci.hadoop.errors import HadoopError
from davinci.hadoop.lifecycle import format_cluster, start_cluster, stop_cluster
from davinci.hadoop.status import cluster_status, format_status


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "hadoop",
        help="format, start, stop or inspect the local Hadoop cluster (HDFS + YARN)",
        description=(
            "Run a real Apache Hadoop cluster on 127.0.0.1: NameNode, DataNode, ResourceManager "
            "and NodeManager as separate JVMs, with configuration, data, logs and pid files in "
            "a state directory."
        ),
    )
    parser.add_argument(
        "--state-dir",
        type=Path,
        default=None,
        help=f"cluster state directory (default: $DAVINCI_HADOOP_STATE or {default_state_dir()})",
    )
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    fmt = actions.add_parser("format", help="write the configuration and an empty HDFS")
    fmt.add_argument(
        "--port-base",
        type=int,  # also converts a default taken from the environment, with argparse's error
        default=os.environ.get("DAVINCI_HADOOP_PORT_BASE", DEFAULT_PORT_BASE),
        help="first of the cluster's consecutive loopback ports (default: "
        f"$DAVINCI_HADOOP_PORT_BASE or {DEFAULT_PORT_BASE})",
    )
    fmt.add_argument("--force", action="store_true", help="erase an existing HDFS")
    start = actions.add_parser("start", help="start the daemons and wait until ready")
    start.add_argument("--history", action="store_true", help="also run the JobHistoryServer")
    start.add_argument("--timeout", type=float, default=180.0, help="seconds to wait for ready")
    actions.add_parser("stop", help="stop the daemons this state directory started")
    actions.add_parser("status", help="live nodes, capacity and running applications")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    state_dir = args.state_dir or default_state_dir()
    try:
        if args.action == "format":
            cluster = ClusterConfig(state_dir, ports=ports_from_base(args.port_base))
            format_cluster(cluster, force=args.force)
            print(f"formatted HDFS in {cluster.state_dir}; NameNode at {cluster.namenode_uri}")
            return 0
        cluster = ClusterConfig.load(state_dir)
        if args.action == "start":
            status = start_cluster(cluster, with_history=args.history, timeout=args.timeout)
            print(format_status(status))
            print(f"export HADOOP_CONF_DIR={cluster.conf_dir}  # for hadoop fs / pydoop")
            return 0
        if args.action == "stop":
            stopped = stop_cluster(cluster)
            print(f"stopped: {', '.join(stopped)}" if stopped else "nothing was running")
            return 0
        status = cluster_status(cluster)
        print(format_status(status))
        return 0 if status.ready else 1
    except HadoopError as error:
        print(f"davinci hadoop {args.action}: {error}", file=sys.stderr)
        return 1
