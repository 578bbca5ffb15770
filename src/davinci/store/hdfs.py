"""The HDFS file area, through pydoop.hdfs (libhdfs: the HDFS Java client in this process).

pydoop finds the Hadoop jars with ``hadoop classpath --glob`` and the cluster with
``HADOOP_CONF_DIR`` when it is first imported, so both must be set by then: `davinci hadoop
start` prints the export, and :meth:`ClusterConfig.client_env` builds it.
"""

from __future__ import annotations

import os
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, BinaryIO, TypeVar
from urllib.parse import urlparse

from davinci.store.names import validate_entry_name, validate_key
from davinci.store.writer import writer_tag

CHUNK = 4 << 20

Result = TypeVar("Result")


class HdfsUnavailableError(ConnectionError):
    """The NameNode does not answer: the cluster is stopped, unreachable or misconfigured.

    Defined with the HDFS area, not in davinci.hadoop, so that the store needs nothing of the
    Hadoop integration (which builds on the store to stage its jobs' files).
    """


_libhdfs_worker: ThreadPoolExecutor | None = None
_libhdfs_worker_started = threading.Lock()
_on_worker = threading.local()


def _mark_libhdfs_thread() -> None:
    _on_worker.active = True


def _forget_libhdfs_worker() -> None:
    """A forked child has the parent's executor object but not its thread: start a new one."""
    global _libhdfs_worker, _libhdfs_worker_started
    _libhdfs_worker = None
    _libhdfs_worker_started = threading.Lock()


os.register_at_fork(after_in_child=_forget_libhdfs_worker)


def on_libhdfs_thread(call: Callable[[], Result]) -> Result:
    """Run ``call`` on the one thread of this process that calls into libhdfs.

    pydoop's libhdfs (the copy in its sdist) crashes the JVM when threads share the file system:
    eight threads adding one bag at once (the store's concurrent-add contract) died in
    ``hdfsOpenFile`` -> ``jni_CallObjectMethodV`` -> ``Klass::method_at_vtable`` (SIGSEGV) in
    round 9 and in round 13 of two runs; with every call on this thread, 80 rounds ran clean. One
    long-lived thread also attaches to the JVM once, instead of each request thread attaching and
    detaching. An HDFS call is a NameNode
    round trip (milliseconds); the hop to this thread costs microseconds.
    """
    global _libhdfs_worker
    if getattr(_on_worker, "active", False):
        return call()
    with _libhdfs_worker_started:
        if _libhdfs_worker is None:
            _libhdfs_worker = ThreadPoolExecutor(
                1, thread_name_prefix="libhdfs", initializer=_mark_libhdfs_thread
            )
    return _libhdfs_worker.submit(call).result()


class _OnLibhdfsThread:
    """A pydoop file system or file whose every method call runs on the libhdfs thread.

    Each call is one hop, so a long upload or download interleaves with other requests' calls
    chunk by chunk instead of holding the thread for the whole transfer.
    """

    def __init__(self, target: Any) -> None:
        self._target = target

    def __getattr__(self, name: str) -> Callable[..., Any]:
        method = getattr(self._target, name)

        def call(*args: Any, **kwargs: Any) -> Any:
            result = on_libhdfs_thread(lambda: method(*args, **kwargs))
            # The files that open_file returns call into libhdfs too.
            return _OnLibhdfsThread(result) if name == "open_file" else result

        return call

    def __enter__(self) -> _OnLibhdfsThread:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _connect(host: str, port: int) -> Any:
    import pydoop.hdfs as pydoop_hdfs

    return pydoop_hdfs.hdfs(host, port)


class HdfsArea:
    """Keys under ``root`` (default ``/davinci``) of the HDFS at ``uri``.

    ``uri`` is ``hdfs://HOST:PORT`` (empty: the ``fs.defaultFS`` of ``HADOOP_CONF_DIR``).
    """

    def __init__(self, uri: str = "", root: str = "/davinci") -> None:
        parsed = urlparse(uri)
        if uri and (parsed.scheme != "hdfs" or not parsed.hostname):
            raise ValueError(f"HDFS URI must look like hdfs://HOST:PORT, got {uri!r}")
        host, port = (parsed.hostname, parsed.port or 8020) if uri else ("default", 0)
        self.root = "/" + root.strip("/")
        self.location = f"{uri.rstrip('/') if uri else 'hdfs://(fs.defaultFS)'}{self.root}"
        try:
            self._fs = _OnLibhdfsThread(on_libhdfs_thread(lambda: _connect(host, port)))
        except (OSError, RuntimeError) as error:
            raise HdfsUnavailableError(
                f"cannot connect to HDFS at {self.location}: {error}"
            ) from None
        self.check_available()

    def check_available(self) -> None:
        """Fail now, with the reason, if the NameNode does not answer."""
        try:
            self._fs.get_path_info("/")
        except OSError as error:
            first_line = str(error).strip().splitlines()[0] if str(error).strip() else "no answer"
            raise HdfsUnavailableError(
                f"HDFS at {self.location} is not available ({first_line}); "
                "is the cluster running? (`davinci hadoop status`)"
            ) from None

    def path(self, key: str) -> str:
        return f"{self.root.rstrip('/')}/{validate_key(key)}"

    def write_atomic(self, key: str, source: Path | bytes) -> None:
        target = self.path(key)
        folder, name = target.rsplit("/", 1)
        self._fs.create_directory(folder)
        temporary = f"{folder}/.{name}.{writer_tag()}.{uuid.uuid4().hex}.tmp"
        try:
            with self._fs.open_file(temporary, "wb") as out:
                if isinstance(source, bytes):
                    out.write(source)
                else:
                    with Path(source).open("rb") as stream:
                        while chunk := stream.read(CHUNK):
                            out.write(chunk)
            if self._fs.exists(target):
                # HDFS rename never replaces; the old copy goes just before the new one lands.
                self._fs.delete(target, False)
            self._fs.rename(temporary, target)
        except BaseException:
            if self._fs.exists(temporary):
                self._fs.delete(temporary, False)
            raise

    def create_exclusive(self, key: str, data: bytes) -> bool:
        """Write ``data`` at ``key`` unless something is there already; False if it was (an HDFS
        rename never replaces its target, so of two racing writers one wins)."""
        target = self.path(key)
        folder, name = target.rsplit("/", 1)
        self._fs.create_directory(folder)
        temporary = f"{folder}/.{name}.{writer_tag()}.{uuid.uuid4().hex}.tmp"
        with self._fs.open_file(temporary, "wb") as out:
            out.write(data)
        try:
            self._fs.rename(temporary, target)
            return True
        except OSError:
            if self._fs.exists(target):
                return False
            raise
        finally:
            if self._fs.exists(temporary):
                self._fs.delete(temporary, False)

    def remove(self, key: str) -> None:
        path = self.path(key)
        if self._fs.exists(path):
            self._fs.delete(path, False)

    def remove_entry(self, folder: str, name: str) -> None:
        """Delete file ``name`` (hidden ones too: temporary files) directly in ``folder``."""
        path = f"{self.path(folder)}/{validate_entry_name(name)}"
        if self._fs.exists(path):
            self._fs.delete(path, False)

    def ages(self, key: str) -> dict[str, float]:
        """Every file directly under ``key``, hidden ones included, with seconds since written."""
        path = self.path(key)
        if not self._fs.exists(path):
            return {}
        now = time.time()
        return {
            entry["name"].rstrip("/").rsplit("/", 1)[-1]: now - entry["last_mod"]
            for entry in self._fs.list_directory(path)
        }

    def read_bytes(self, key: str) -> bytes:
        with self._fs.open_file(self.path(key), "rb") as stream:
            return stream.read()

    def open_read(self, key: str) -> BinaryIO:
        return self._fs.open_file(self.path(key), "rb")

    def download(self, key: str, local_path: Path) -> None:
        with self._fs.open_file(self.path(key), "rb") as stream, Path(local_path).open("wb") as out:
            while chunk := stream.read(CHUNK):
                out.write(chunk)

    def exists(self, key: str) -> bool:
        return self._exists(self.path(key))

    def _exists(self, path: str) -> bool:
        """pydoop's exists() is False for a NameNode that does not answer too: a missing path is
        told from an outage (HdfsUnavailableError), which must not look like an empty store."""
        if self._fs.exists(path):
            return True
        self.check_available()
        return False

    def list_dir(self, key: str) -> list[str]:
        path = self.path(key)
        if not self._exists(path):
            return []
        names = (
            entry["name"].rstrip("/").rsplit("/", 1)[-1] for entry in self._fs.list_directory(path)
        )
        return sorted(name for name in names if not name.startswith("."))

    def rename(self, key: str, new_key: str) -> None:
        """Move a file or folder (HDFS renames are atomic); ``new_key`` must not exist."""
        target = self.path(new_key)
        self._fs.create_directory(target.rsplit("/", 1)[0])
        self._fs.rename(self.path(key), target)

    def remove_tree(self, key: str) -> None:
        path = self.path(key)
        if self._fs.exists(path):
            self._fs.delete(path, True)

    def is_dir(self, key: str) -> bool:
        path = self.path(key)
        return self._fs.exists(path) and self._fs.get_path_info(path)["kind"] == "directory"
