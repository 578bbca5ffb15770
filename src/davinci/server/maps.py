"""Served maps: each map name has numbered versions (map, trajectory, report), kept in the store.

A version is a directory ``<name>/<version>/`` holding what ``davinci map`` writes (``map.yaml``,
``map.pgm``, ``map.png``, ``trajectory.txt``, ``report.json``) plus ``version.json`` describing it.
The registry keeps a local copy of every version and mirrors each new one to the store, from which a
restarted server reloads them.
"""

from __future__ import annotations

import json
import shutil
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Protocol

from davinci.maps import OccupancyMap, read_map_server
from davinci.names import validate_name


@dataclass(frozen=True)
class MapVersion:
    name: str
    version: int
    created: float
    job_id: str
    robots: tuple[str, ...]
    resolution: float
    width: int
    height: int
    origin: tuple[float, float, float]
    base: str = ""
    """Lineage: ``NAME@VERSION`` of the version this one refines ("" if built anew)."""
    bag_ids: tuple[str, ...] = ()
    """Lineage: the bags this version added."""

    @property
    def label(self) -> str:
        """``NAME@VERSION``, as a base_map request names it."""
        return f"{self.name}@{self.version}"

    @classmethod
    def from_json(cls, text: str) -> MapVersion:
        record = json.loads(text)
        for name in ("robots", "origin", "bag_ids"):
            if name in record:
                record[name] = tuple(record[name])
        return cls(**record)


class MapMirror(Protocol):
    """Where map versions are persisted beyond this machine (the bag store's file area)."""

    def put_tree(self, key: str, local_dir: Path) -> None: ...
    def get_tree(self, key: str, local_dir: Path) -> None: ...
    def list_keys(self, prefix: str) -> list[str]: ...


MAPS_PREFIX = "maps"


def parse_map_ref(text: str) -> tuple[str, int]:
    """``NAME`` or ``NAME@VERSION`` as (name, version), version 0 meaning the latest; ValueError
    if the version is not a positive whole number (the name is checked where it is looked up)."""
    name, separator, number = text.partition("@")
    if not separator:
        return name, 0
    if not (number.isdigit() and int(number) > 0):
        raise ValueError(f"invalid map version in {text!r}: use NAME@N with N = 1, 2, ...")
    return name, int(number)


class MapRegistry:
    """Map versions on local disk under ``root``, mirrored to ``mirror`` when one is given."""

    def __init__(self, root: Path, mirror: MapMirror | None = None) -> None:
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self._mirror = mirror
        self._lock = threading.Lock()
        self._maps: dict[tuple[str, int], OccupancyMap] = {}
        if mirror is not None:
            self._pull_missing(mirror)

    def publish(
        self,
        name: str,
        source: Path,
        job_id: str,
        robots: list[str],
        *,
        base: MapVersion | None = None,
        bag_ids: list[str] = (),
    ) -> MapVersion:
        """Store the map files in ``source`` as the next version of ``name`` and return it,
        with its lineage: the ``base`` version it refines and the bags it added."""
        validate_name("map", name)
        occ_map = read_map_server(Path(source) / "map.yaml")
        with self._lock:
            number = max((v.version for v in self.versions(name)), default=0) + 1
            version = MapVersion(
                name,
                number,
                time.time(),
                job_id,
                tuple(robots),
                occ_map.resolution,
                occ_map.width,
                occ_map.height,
                occ_map.origin,
                base.label if base is not None else "",
                tuple(bag_ids),
            )
            target = self.root / name / str(number)
            partial = target.with_name(f".{number}.partial")
            shutil.rmtree(partial, ignore_errors=True)
            shutil.copytree(source, partial)
            (partial / "version.json").write_text(json.dumps(asdict(version), indent=1))
            partial.rename(target)  # a version appears whole or not at all
            self._maps[(name, number)] = occ_map
        if self._mirror is not None:
            self._mirror.put_tree(f"{MAPS_PREFIX}/{name}/{number}", target)
        return version

    def names(self) -> list[str]:
        return sorted(path.name for path in self.root.iterdir() if path.is_dir())

    def versions(self, name: str | None = None) -> list[MapVersion]:
        """Every version of ``name`` (of every map when None), oldest first."""
        found = []
        for map_name in [name] if name else self.names():
            for path in (self.root / map_name).glob("*/version.json"):
                found.append(MapVersion.from_json(path.read_text()))
        return sorted(found, key=lambda version: (version.created, version.name, version.version))

    def get(self, name: str, version: int = 0) -> MapVersion:
        """Version ``version`` of map ``name`` (0: the latest); KeyError naming what is missing."""
        versions = self.versions(name) if (self.root / name).is_dir() else []
        if not versions:
            raise KeyError(f"no map named {name!r} (maps: {', '.join(self.names()) or 'none'})")
        if version == 0:
            return versions[-1]
        for candidate in versions:
            if candidate.version == version:
                return candidate
        raise KeyError(f"map {name!r} has no version {version} (latest is {versions[-1].version})")

    def latest(self) -> MapVersion | None:
        """The most recently built version of any map."""
        versions = self.versions()
        return versions[-1] if versions else None

    def directory(self, version: MapVersion) -> Path:
        return self.root / version.name / str(version.version)

    def load(self, version: MapVersion) -> OccupancyMap:
        key = (version.name, version.version)
        with self._lock:
            if key not in self._maps:
                self._maps[key] = read_map_server(self.directory(version) / "map.yaml")
            return self._maps[key]

    def _pull_missing(self, mirror: MapMirror) -> None:
        for key in mirror.list_keys(MAPS_PREFIX):
            _, name, number = key.split("/")[-3:]
            target = self.root / name / number
            if not (target / "version.json").exists():
                partial = target.with_name(f".{number}.partial")
                shutil.rmtree(partial, ignore_errors=True)
                mirror.get_tree(key, partial)
                partial.rename(target)
