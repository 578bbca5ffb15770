"""The embedded default file area: a directory on this machine."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import BinaryIO

from davinci.store.names import validate_entry_name, validate_key
from davinci.store.writer import writer_tag


class LocalArea:
    def __init__(self, root: str | Path) -> None:
        self.root = Path(root).resolve()
        self.root.mkdir(parents=True, exist_ok=True)
        self.location = str(self.root)

    def _path(self, key: str) -> Path:
        return self.root / validate_key(key)

    def write_atomic(self, key: str, source: Path | bytes) -> None:
        target = self._path(key)
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = _temporary_beside(target)
        try:
            with os.fdopen(fd, "wb") as out:
                if isinstance(source, bytes):
                    out.write(source)
                else:
                    with Path(source).open("rb") as stream:
                        shutil.copyfileobj(stream, out, 1 << 20)
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, target)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise

    def create_exclusive(self, key: str, data: bytes) -> bool:
        """Write ``data`` at ``key`` unless something is there already; False if it was."""
        target = self._path(key)
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = _temporary_beside(target)
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(data)
                out.flush()
                os.fsync(out.fileno())
            os.link(temporary, target)  # atomic, and never replaces
            return True
        except FileExistsError:
            return False
        finally:
            Path(temporary).unlink(missing_ok=True)

    def remove(self, key: str) -> None:
        self._path(key).unlink(missing_ok=True)

    def remove_entry(self, folder: str, name: str) -> None:
        """Delete file ``name`` (hidden ones too: temporary files) directly in ``folder``."""
        (self._path(folder) / validate_entry_name(name)).unlink(missing_ok=True)

    def ages(self, key: str) -> dict[str, float]:
        """Every file directly under ``key``, hidden ones included, with seconds since written."""
        path = self._path(key)
        if not path.is_dir():
            return {}
        now = time.time()
        return {entry.name: now - entry.stat().st_mtime for entry in path.iterdir()}

    def read_bytes(self, key: str) -> bytes:
        return self._path(key).read_bytes()

    def open_read(self, key: str) -> BinaryIO:
        return self._path(key).open("rb")

    def download(self, key: str, local_path: Path) -> None:
        shutil.copyfile(self._path(key), local_path)

    def exists(self, key: str) -> bool:
        return self._path(key).exists()

    def list_dir(self, key: str) -> list[str]:
        path = self._path(key)
        if not path.is_dir():
            return []
        return sorted(entry.name for entry in path.iterdir() if not entry.name.startswith("."))

    def is_dir(self, key: str) -> bool:
        return self._path(key).is_dir()


def _temporary_beside(target: Path) -> tuple[int, str]:
    """A hidden temporary file in ``target``'s folder, named with its writer (for the sweep)."""
    return tempfile.mkstemp(prefix=f".{target.name}.{writer_tag()}.", dir=target.parent)
