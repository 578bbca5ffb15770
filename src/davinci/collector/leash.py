"""``python -m davinci.collector.leash -- COMMAND...``: run a recorder on a leash.

The leash leads a process group of its own (the collector starts it with a new session), runs
COMMAND in it, and takes the group down when the collector that started it is gone, however
it went (even SIGKILL): first SIGINT, so ``rosbag record`` closes its bag, then SIGKILL for
whatever is left. A SIGINT or SIGTERM to the leash is passed on the same way. Without it a
recorder whose collector died keeps recording (and retrying a dead master) as an orphan.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time

PR_SET_CHILD_SUBREAPER = 36
POLL_S = 0.2
GRACE_S = 15.0
"""Seconds the command gets to close its bag before the group is killed."""


def become_subreaper() -> None:
    """Adopt the command's own children if it dies first, so that none escapes the leash."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)


def group_members() -> list[int]:
    """Processes of the leash's group other than the leash (from /proc)."""
    group, members = os.getpgrp(), []
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != os.getpid():
            try:
                stat = open(f"/proc/{entry}/stat").read()  # noqa: SIM115 - read at once
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()  # after "pid (command)"
            if int(fields[2]) == group and fields[0] != "Z":
                members.append(int(entry))
    return members


def stop_group(child: subprocess.Popen) -> int:
    """SIGINT to the command, SIGKILL to what is left of the group after the grace period."""
    if child.poll() is None:
        child.send_signal(signal.SIGINT)
        with contextlib.suppress(subprocess.TimeoutExpired):
            child.wait(timeout=GRACE_S)
    for pid in group_members():  # e.g. the recorder of a wrapper that died: close its bag
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGINT)
    deadline = time.monotonic() + GRACE_S
    while group_members() and time.monotonic() < deadline:
        reap()
        time.sleep(POLL_S)
    for pid in group_members():
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    reap()
    return child.wait()


def reap() -> None:
    """Collect exited children, adopted orphans included."""
    try:
        while os.waitpid(-1, os.WNOHANG)[0] > 0:
            pass
    except ChildProcessError:
        pass


def main(argv: list[str]) -> int:
    command = argv[1:] if argv and argv[0] == "--" else argv
    if not command:
        print("usage: python -m davinci.collector.leash -- COMMAND...", file=sys.stderr)
        return 2
    parent = os.getppid()
    become_subreaper()
    stopping: list[int] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, frame: stopping.append(number))
    child = subprocess.Popen(command)
    while child.poll() is None:
        if stopping or os.getppid() != parent:
            return stop_group(child)
        time.sleep(POLL_S)
    stop_group(child)  # the command is gone: so must be anything it started
    return child.returncode


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
