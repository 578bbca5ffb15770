"""A file area: the few file operations the bag store needs, over one root.

Keys are validated relative paths (``bags/robot1/2026-12-12/ab12.bag``). Implementations: a
local directory (:mod:`davinci.store.local`) and HDFS (:mod:`davinci.store.hdfs`). Writes are
atomic: data goes to a hidden temporary name in the target folder, then is renamed into place.
"""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO, Protocol


class FileArea(Protocol):
    location: str
    """Where the area is, for messages: a directory or an ``hdfs://`` URI."""

    def write_atomic(self, key: str, source: Path | bytes) -> None:
        """Publish ``source`` (a local file or bytes) at ``key`` whole, or not at all."""
        ...

    def create_exclusive(self, key: str, data: bytes) -> bool:
        """Publish ``data`` at ``key`` unless the key exists; False if it did (atomic: of
        several writers racing for one key exactly one gets True)."""
        ...

    def remove(self, key: str) -> None: ...

    def remove_entry(self, folder: str, name: str) -> None:
        """Delete the file ``name`` (hidden names allowed) directly in ``folder``."""
        ...

    def ages(self, key: str) -> dict[str, float]:
        """Files directly under ``key``, hidden ones too, and seconds since each was written."""
        ...

    def read_bytes(self, key: str) -> bytes: ...

    def open_read(self, key: str) -> BinaryIO: ...

    def download(self, key: str, local_path: Path) -> None: ...

    def exists(self, key: str) -> bool: ...

    def list_dir(self, key: str) -> list[str]:
        """Names directly under ``key`` (files and folders, hidden ones left out); [] if none."""
        ...

    def is_dir(self, key: str) -> bool: ...
