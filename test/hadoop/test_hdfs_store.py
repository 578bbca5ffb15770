"""The bag store on the real HDFS, through pydoop.hdfs: the same contract as on a directory."""

from __future__ import annotations

import socket
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from davinci.hadoop.cluster import HADOOP_HOME, ClusterConfig
from davinci.store import BagStore, open_store
from davinci.store.hdfs import HdfsUnavailableError

# The contract lives beside the local-directory tests; it is one suite for both areas.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "store"))
from store_contract import BagStoreContract, make_bags

_roots = iter(range(1_000_000))


class TestHdfsBagStore(BagStoreContract):
    @pytest.fixture
    def store(self, hadoop_cluster: ClusterConfig) -> BagStore:
        # A fresh root per test, as the local tests get a fresh directory.
        return open_store("hdfs", uri=hadoop_cluster.namenode_uri, root=f"/t{next(_roots)}/davinci")

    def test_bags_are_real_hdfs_files(
        self, store: BagStore, bags: tuple[Path, Path], hadoop_cluster: ClusterConfig
    ) -> None:
        record = store.put("robot1", bags[0], uploader="hdfs-test")
        hdfs_path = f"{store.area.path(record.path)}"
        shown = subprocess.run(
            [str(HADOOP_HOME / "bin" / "hadoop"), "fs", "-cat", hdfs_path],
            env=hadoop_cluster.client_env(),
            capture_output=True,
            check=True,
        ).stdout
        assert shown == bags[0].read_bytes()


def test_dead_namenode_fails_fast_with_a_clear_message(hadoop_cluster: ClusterConfig) -> None:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        dead = sock.getsockname()[1]
    with pytest.raises(HdfsUnavailableError, match=f"127.0.0.1:{dead}.*not available"):
        open_store("hdfs", uri=f"hdfs://127.0.0.1:{dead}")


def test_threads_sharing_the_hdfs_client_do_not_crash_the_process(
    hadoop_cluster: ClusterConfig, tmp_path: Path
) -> None:
    """Before every libhdfs call went to one thread, eight threads adding one bag crashed the JVM
    (SIGSEGV in hdfsOpenFile) within 9-15 such rounds; the contract test runs one round."""
    bag = make_bags(tmp_path)[0]
    for round_number in range(20):
        store = open_store(
            "hdfs", uri=hadoop_cluster.namenode_uri, root=f"/threads{round_number}/davinci"
        )
        with ThreadPoolExecutor(8) as pool:
            answers = list(pool.map(store.add, ["robot1"] * 8, [bag] * 8))
            listed = list(pool.map(store.list, ["robot1"] * 8))
        assert sorted(created for _, created in answers) == [False] * 7 + [True]
        assert all([record.bag_id for record in each] == [answers[0][0].bag_id] for each in listed)
