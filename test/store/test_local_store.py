"""The bag store on a local directory (the embedded default)."""

from __future__ import annotations

import multiprocessing
import subprocess
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest
from store_contract import BagStoreContract, make_bags

from davinci.store import BagStore, open_store
from davinci.store.writer import HOST, writer_tag


class TestLocalBagStore(BagStoreContract):
    @pytest.fixture
    def store(self, tmp_path: Path) -> BagStore:
        return open_store("local", root=tmp_path / "store")

    def test_layout_on_disk(self, store: BagStore, bags: tuple[Path, Path]) -> None:
        record = store.put("robot1", bags[0])
        root = Path(store.location)
        assert (root / record.path).read_bytes() == bags[0].read_bytes()
        assert (root / record.path).with_suffix(".json").is_file()
        hidden = list(root.rglob(".*"))
        assert hidden == []  # no temporary files left behind


def test_unknown_store_kind_is_named() -> None:
    with pytest.raises(ValueError, match="unknown store kind 'ftp'"):
        open_store("ftp")


def add_in_process(root: str, bag: str) -> bool:
    return open_store("local", root=root).add("robot1", bag)[1]


def test_processes_racing_for_one_bag_store_it_once(tmp_path: Path) -> None:
    first, _ = make_bags(tmp_path)
    root = str(tmp_path / "store")
    with ProcessPoolExecutor(4, mp_context=multiprocessing.get_context("spawn")) as pool:
        created = list(pool.map(add_in_process, [root] * 8, [str(first)] * 8))
    assert sorted(created) == [False] * 7 + [True]
    assert len(open_store("local", root=root).list()) == 1


def test_debris_of_killed_writers_is_swept_and_records_kept(tmp_path: Path) -> None:
    first, second = make_bags(tmp_path)
    store = open_store("local", root=tmp_path / "store")
    kept = store.put("robot1", first)
    root = Path(store.location)
    folder = (root / kept.path).parent
    # What a writer killed mid-way leaves: a half-copied temporary file, a bag whose record was
    # never written, and the id claim of that bag.
    (folder / ".4f2a.bag.x81kd").write_bytes(b"half a bag")
    orphan = folder / "00000000000000aa.bag"
    orphan.write_bytes(second.read_bytes())
    claim = root / "bags/_by_id/00000000000000aa"
    claim.write_text(f"robot1/{folder.name}")
    assert store.remove_debris(older_than_s=3600) == []  # too fresh: a writer may be at work
    removed = store.remove_debris(older_than_s=0)
    assert len(removed) == 3
    assert sorted(path.name for path in folder.iterdir()) == sorted(
        [f"{kept.bag_id}.bag", f"{kept.bag_id}.json"]
    )
    assert not claim.exists()
    assert store.get(kept.bag_id) == kept
    assert store.add("robot1", second)[1] is True  # nothing stale blocks a real upload


def test_debris_of_a_dead_writer_goes_at_once_and_a_live_ones_stays(tmp_path: Path) -> None:
    first, _ = make_bags(tmp_path)
    store = open_store("local", root=tmp_path / "store")
    folder = (Path(store.location) / store.put("robot1", first).path).parent
    gone = folder / f".ab.bag.{HOST}-{dead_pid()}.x1"
    mine = folder / f".cd.bag.{writer_tag()}.x2"
    for path in (gone, mine):
        path.write_bytes(b"partial")
    assert store.remove_debris(older_than_s=3600) == [
        f"{folder.relative_to(store.location)}/{gone.name}"
    ]
    assert mine.exists()


def dead_pid() -> int:
    process = subprocess.Popen(["true"])
    process.wait()
    return process.pid
