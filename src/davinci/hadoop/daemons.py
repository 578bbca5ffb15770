"""Start and stop the cluster's daemons as separate JVMs, each with a log and a pid file.

A pid file is trusted only while its process is still the one this cluster started (its
command line names the daemon and this cluster's configuration directory), so a stale
pid reused by another program is never signalled.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from davinci.hadoop.cluster import HADOOP_HOME, ClusterConfig
from davinci.hadoop.errors import HadoopError


@dataclass(frozen=True)
class Daemon:
    name: str  # the launcher's command, e.g. "namenode"
    java_class: str
    optional: bool = False


DAEMONS = (
    Daemon("namenode", "org.apache.hadoop.hdfs.server.namenode.NameNode"),
    Daemon("datanode", "org.apache.hadoop.hdfs.server.datanode.DataNode"),
    Daemon("resourcemanager", "org.apache.hadoop.yarn.server.resourcemanager.ResourceManager"),
    Daemon("nodemanager", "org.apache.hadoop.yarn.server.nodemanager.NodeManager"),
    Daemon("historyserver", "org.apache.hadoop.mapreduce.v2.hs.JobHistoryServer", optional=True),
)
STOP_GRACE_SECONDS = 20.0


def pid_file(cluster: ClusterConfig, daemon: Daemon) -> Path:
    return cluster.pid_dir / f"{daemon.name}.pid"


def log_file(cluster: ClusterConfig, daemon: Daemon) -> Path:
    return cluster.log_dir / f"{daemon.name}.log"


def _command_line(pid: int) -> str | None:
    """The process's command line; None if there is no such process."""
    for _ in range(50):
        try:
            raw = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            return None
        if raw:
            return raw.replace(b"\0", b" ").decode(errors="replace")
        # Empty while the launcher exec's the JVM (or for a zombie): look again shortly.
        time.sleep(0.02)
    return ""


def running_pid(cluster: ClusterConfig, daemon: Daemon) -> int | None:
    """The pid of this cluster's ``daemon`` if it is alive, else None (stale files removed)."""
    path = pid_file(cluster, daemon)
    try:
        pid = int(path.read_text().strip())
    except (OSError, ValueError):
        return None
    command = _command_line(pid)
    if command is not None and _alive(pid):
        # Until the launcher has exec'd the JVM, the process is `hadoop --config DIR NAME`.
        ours = daemon.java_class in command or command.rstrip().endswith(f" {daemon.name}")
        if ours and str(cluster.conf_dir) in command:
            return pid
    path.unlink(missing_ok=True)
    return None


def start_daemon(
    cluster: ClusterConfig, daemon: Daemon, base_env: dict[str, str] | None = None
) -> int:
    """Launch ``daemon`` detached (its own session) unless it already runs; returns its pid.

    ``base_env`` (default: this process's) is the environment it starts from.
    """
    pid = running_pid(cluster, daemon)
    if pid is not None:
        return pid
    cluster.pid_dir.mkdir(parents=True, exist_ok=True)
    cluster.log_dir.mkdir(parents=True, exist_ok=True)
    env = cluster.client_env(base_env)
    heap = cluster.daemon_heap_mb.get(daemon.name, 256)
    env["HADOOP_OPTS"] = f"-Xmx{heap}m -XX:+UseSerialGC"
    env["HADOOP_ROOT_LOGGER"] = "INFO,console"
    env["HADOOP_LOG_DIR"] = str(cluster.log_dir)
    with log_file(cluster, daemon).open("ab") as log:
        process = subprocess.Popen(
            [str(HADOOP_HOME / "bin" / "hadoop"), "--config", str(cluster.conf_dir), daemon.name],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    pid_file(cluster, daemon).write_text(f"{process.pid}\n")
    return process.pid


def stop_daemon(cluster: ClusterConfig, daemon: Daemon) -> bool:
    """SIGTERM the daemon's process group, SIGKILL after a grace period; True if it ran."""
    pid = running_pid(cluster, daemon)
    if pid is None:
        return False
    _signal_group(pid, signal.SIGTERM)
    deadline = time.monotonic() + STOP_GRACE_SECONDS
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    if _alive(pid):
        _signal_group(pid, signal.SIGKILL)
        while _alive(pid):
            time.sleep(0.05)
    pid_file(cluster, daemon).unlink(missing_ok=True)
    return True


def _signal_group(pid: int, signum: int) -> None:
    # The daemon leads its own session (start_new_session), so its group holds it and nothing
    # else of ours; containers the NodeManager launched have their own sessions.
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, signum)


def _alive(pid: int) -> bool:
    try:
        # Reap it if it is our child; a zombie counts as gone.
        if os.waitpid(pid, os.WNOHANG)[0] == pid:
            return False
    except ChildProcessError:
        pass
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def log_tail(cluster: ClusterConfig, daemon: Daemon, lines: int = 15) -> str:
    try:
        text = log_file(cluster, daemon).read_text(errors="replace")
    except OSError:
        return "(no log)"
    return "\n".join(text.splitlines()[-lines:])


def require_not_running(cluster: ClusterConfig, action: str) -> None:
    running = [d.name for d in DAEMONS if running_pid(cluster, d) is not None]
    if running:
        raise HadoopError(
            f"cannot {action}: {', '.join(running)} still running in {cluster.state_dir}; "
            "run `davinci hadoop stop` first"
        )
