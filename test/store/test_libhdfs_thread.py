"""Every libhdfs call of a process runs on one thread (davinci.store.hdfs.on_libhdfs_thread)."""

from __future__ import annotations

import os
import signal
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from davinci.store.hdfs import on_libhdfs_thread


def test_calls_from_many_threads_all_run_on_one_thread() -> None:
    with ThreadPoolExecutor(8) as pool:
        idents = set(pool.map(lambda _: on_libhdfs_thread(threading.get_ident), range(64)))
    assert len(idents) == 1
    assert idents != {threading.get_ident()}


def test_a_call_made_on_the_thread_runs_there_at_once_instead_of_waiting_for_itself() -> None:
    outer_and_inner = on_libhdfs_thread(
        lambda: (threading.get_ident(), on_libhdfs_thread(threading.get_ident))
    )
    assert outer_and_inner[0] == outer_and_inner[1]


def test_an_error_reaches_the_caller_as_raised() -> None:
    def refuse() -> None:
        raise OSError("NameNode says no")

    with pytest.raises(OSError, match="NameNode says no"):
        on_libhdfs_thread(refuse)
    assert on_libhdfs_thread(lambda: 7) == 7


def test_a_forked_child_gets_its_own_thread_instead_of_waiting_on_the_parents() -> None:
    parent = on_libhdfs_thread(threading.get_ident)
    reader, writer = os.pipe()
    child = os.fork()
    if child == 0:  # pragma: no cover - runs in the child
        os.close(reader)
        signal.alarm(10)  # waiting on the parent's thread would hang: die instead
        ran = on_libhdfs_thread(threading.get_ident)
        os.write(writer, b"ok" if ran != threading.get_ident() else b"main")
        os._exit(0)
    os.close(writer)
    _, status = os.waitpid(child, 0)
    with os.fdopen(reader, "rb") as answer:
        assert answer.read() == b"ok"
    assert os.waitstatus_to_exitcode(status) == 0
    assert on_libhdfs_thread(threading.get_ident) == parent
