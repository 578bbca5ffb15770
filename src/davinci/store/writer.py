"""Who is writing: a tag (``<host>-<pid>``) in the names of temporary files and in id claims,
so that what a killed writer left behind is known as debris at once, not only once it is old.

A tag of this host whose process is gone marks debris; a tag of another host (or none) leaves
the decision to the entry's age (davinci.store.bag_store.BagStore.remove_debris).
"""

from __future__ import annotations

import os
import re
import socket

HOST = re.sub(r"[^A-Za-z0-9_]", "_", socket.gethostname()) or "host"
TAG = re.compile(r"(?:^|\.)([A-Za-z0-9_]+)-(\d+)(?:\.|$)")


def writer_tag() -> str:
    """This process's tag."""
    return f"{HOST}-{os.getpid()}"


def writer_gone(text: str) -> bool:
    """Does ``text`` (a temporary file's name, or a claim) carry the tag of a process of this
    host that no longer runs?"""
    for host, pid in TAG.findall(text):
        if host == HOST:
            return not process_running(int(pid))
    return False


def process_running(pid: int) -> bool:
    """Is ``pid`` a process of this host that has not finished (a zombie has)?"""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie has finished: it writes nothing more
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True
