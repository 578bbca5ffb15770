"""What every BagStore must do, whatever its file area; subclasses provide the `store` fixture.

test/store runs it on a local directory, test/hadoop on the real HDFS.
"""

from __future__ import annotations

import hashlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.io.errors import DataError
from davinci.store import BagStore, InvalidNameError
from davinci.store.bag_store import BagOfAnotherRobot
from davinci.store.record import day_of

INTEL_LOG = Path(__file__).resolve().parents[2].parent / "shared/datasets/intel/intel-raw.clf"


def make_bags(folder: Path) -> tuple[Path, Path]:
    """Two small real bags (Intel scans 0-39 and 40-79) written with the project's bag writer."""
    stream = open_scan_stream(INTEL_LOG)
    first, second = folder / "first.bag", folder / "second.bag"
    write_bag(first, stream[:40], robot="robot1")
    write_bag(second, stream[40:80], robot="robot1")
    return first, second


class BagStoreContract:
    @pytest.fixture(scope="class")
    @classmethod
    def bags(cls, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
        return make_bags(tmp_path_factory.mktemp("bags"))

    def test_put_records_digest_size_topics_and_span(
        self, store: BagStore, bags: tuple[Path, Path]
    ) -> None:
        bag = bags[0]
        record = store.put("robot1", bag, uploader="test:put")
        digest = hashlib.sha256(bag.read_bytes()).hexdigest()
        assert record.sha256 == digest
        assert record.bag_id == digest[:16]
        assert record.size == bag.stat().st_size
        assert record.topics["/robot1/scan"] == 40
        assert record.topics["/robot1/odom"] == 40
        assert record.topics["/tf_static"] == 1
        stamps = open_scan_stream(INTEL_LOG)[:40].stamps()
        assert record.start == pytest.approx(stamps[0], abs=1e-3)
        assert record.end == pytest.approx(stamps[-1], abs=1e-3)
        assert record.uploader == "test:put"
        assert record.path == f"bags/robot1/{day_of(stamps[0])}/{record.bag_id}.bag"
        assert store.get(record.bag_id) == record

    def test_stored_bag_comes_back_byte_for_byte(
        self, store: BagStore, bags: tuple[Path, Path], tmp_path: Path
    ) -> None:
        record = store.put("robot1", bags[1])
        fetched = store.fetch(record.bag_id, tmp_path / "back.bag")
        assert fetched.read_bytes() == bags[1].read_bytes()
        with store.open(record.bag_id) as stream:
            assert stream.read() == bags[1].read_bytes()
        assert len(open_scan_stream(fetched)) == 40

    def test_identical_content_is_stored_once(
        self, store: BagStore, bags: tuple[Path, Path], tmp_path: Path
    ) -> None:
        first = store.put("robot1", bags[0], uploader="a")
        copy = tmp_path / "same-content-other-name.bag"
        copy.write_bytes(bags[0].read_bytes())
        again = store.put("robot1", copy, uploader="b")
        assert again == first
        assert [r.bag_id for r in store.list()].count(first.bag_id) == 1

    def test_list_filters_by_robot_and_time(
        self, store: BagStore, bags: tuple[Path, Path], tmp_path: Path
    ) -> None:
        first = store.put("robot1", bags[0])
        second = store.put("robot1", bags[1])
        other = tmp_path / "robot2.bag"
        write_bag(other, open_scan_stream(INTEL_LOG)[80:100], robot="robot2")
        third = store.put("robot2", other)
        assert [r.bag_id for r in store.list(robot="robot1")] == [first.bag_id, second.bag_id]
        assert [r.bag_id for r in store.list(robot="robot2")] == [third.bag_id]
        assert [r.bag_id for r in store.list(start=second.start + 0.01)] == [
            second.bag_id,
            third.bag_id,
        ]
        assert [r.bag_id for r in store.list(end=first.end - 0.01)] == [first.bag_id]
        assert store.list(robot="robot3") == []
        assert store.list(end=first.start - 1000) == []
        # Stamps past any calendar date are open ends, not errors.
        assert len(store.list(start=-1e300, end=1e300)) == 3

    @pytest.mark.parametrize(
        "robot", ["../etc", "robot1/../../x", "a/b", "", ".hidden", "robot 1", "1robot", "x" * 65]
    )
    def test_unsafe_robot_names_are_refused(
        self, store: BagStore, bags: tuple[Path, Path], robot: str
    ) -> None:
        before = store.list()
        with pytest.raises(InvalidNameError, match="invalid robot name"):
            store.put(robot, bags[0])
        with pytest.raises(InvalidNameError):
            store.list(robot=robot)
        assert store.list() == before

    def test_a_file_that_is_not_a_bag_is_refused_and_nothing_stored(
        self, store: BagStore, tmp_path: Path
    ) -> None:
        junk = tmp_path / "junk.bag"
        junk.write_bytes(b"#ROSBAG V2.0\n" + b"\x00" * 64)
        before = store.list()
        with pytest.raises(DataError, match=r"junk\.bag"):
            store.put("robot1", junk)
        with pytest.raises(DataError, match="no such bag file"):
            store.put("robot1", tmp_path / "missing.bag")
        assert store.list() == before

    def test_unknown_ids(self, store: BagStore) -> None:
        assert store.get("0123456789abcdef") is None
        assert store.get("../../etc/passwd") is None
        with pytest.raises(KeyError, match="no bag"):
            store.metadata("0123456789abcdef")

    def test_map_version_files_round_trip(self, store: BagStore, tmp_path: Path) -> None:
        version = tmp_path / "version"
        (version / "tiles").mkdir(parents=True)
        (version / "map.yaml").write_text("image: map.pgm\n")
        (version / "map.pgm").write_bytes(b"P5\n2 2\n255\n\x00\x10\x20\x30")
        (version / "tiles" / "0.png").write_bytes(b"\x89PNG")
        store.put_tree("maps/intel/1", version)
        store.put_blob("maps/intel/2/map.yaml", b"image: other.pgm\n")
        assert sorted(store.list_keys("maps")) == ["maps/intel/1", "maps/intel/2"]
        back = tmp_path / "back"
        store.get_tree("maps/intel/1", back)
        assert (back / "map.pgm").read_bytes() == (version / "map.pgm").read_bytes()
        assert (back / "tiles" / "0.png").read_bytes() == b"\x89PNG"
        assert store.get_blob("maps/intel/2/map.yaml") == b"image: other.pgm\n"
        with pytest.raises(KeyError):
            store.get_blob("maps/intel/9/map.yaml")

    @pytest.mark.parametrize("key", ["maps/../bags/x", "/etc/passwd", "maps//x", "maps/.x/y"])
    def test_unsafe_blob_keys_are_refused(self, store: BagStore, key: str) -> None:
        with pytest.raises(InvalidNameError):
            store.put_blob(key, b"x")

    def test_bags_folder_is_not_writable_as_blobs(self, store: BagStore) -> None:
        with pytest.raises(ValueError, match="bags/"):
            store.put_blob("bags/robot1/x.bag", b"x")

    def test_a_failed_write_leaves_neither_file_nor_temporary(
        self, store: BagStore, tmp_path: Path
    ) -> None:
        with pytest.raises(OSError):
            store.put_blob("maps/broken/1/map.pgm", tmp_path / "does-not-exist.pgm")
        assert not store.area.exists("maps/broken/1/map.pgm")
        assert store.area.list_dir("maps/broken/1") == []

    def test_concurrent_adds_of_one_bag_make_one_record(
        self, store: BagStore, bags: tuple[Path, Path]
    ) -> None:
        with ThreadPoolExecutor(8) as pool:
            answers = list(pool.map(lambda _: store.add("robot1", bags[0]), range(8)))
        assert sorted(created for _, created in answers) == [False] * 7 + [True]
        assert all(record == answers[0][0] for record, _ in answers)
        assert [record.bag_id for record in store.list(robot="robot1")] == [answers[0][0].bag_id]

    def test_the_same_content_for_another_robot_is_refused(
        self, store: BagStore, bags: tuple[Path, Path]
    ) -> None:
        record = store.put("robot1", bags[1])
        with pytest.raises(BagOfAnotherRobot, match="already stored for another robot"):
            store.add("robot2", bags[1])
        assert store.list(robot="robot2") == []
        assert store.get(record.bag_id) == record
