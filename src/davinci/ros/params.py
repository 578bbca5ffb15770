"""ROS parameters shared by the server's nodes: robot list, number lists, which store to open."""

from __future__ import annotations

from pathlib import Path

import rospy

from davinci.store import open_store


def robot_list(value: str | list) -> list[str]:
    """``robot1,robot2`` (a launch arg) or a YAML list, as a list of names."""
    if isinstance(value, str):
        return [name.strip() for name in value.split(",") if name.strip()]
    return [str(name) for name in value]


def float_list(value: str | list | float, count: int, name: str) -> tuple[float, ...]:
    """``count`` numbers from a launch arg (``"0.01 0.0025 ..."``, commas allowed) or YAML list."""
    items = value.replace(",", " ").split() if isinstance(value, str) else value
    if isinstance(items, (int, float)):
        items = [items]
    try:
        numbers = tuple(float(item) for item in items)
    except (TypeError, ValueError):
        raise ValueError(f"~{name}: expected {count} numbers, got {value!r}") from None
    if len(numbers) != count:
        raise ValueError(f"~{name}: expected {count} numbers, got {len(numbers)} in {value!r}")
    return numbers


def named_floats(value: str | dict, name: str) -> dict[str, float]:
    """``robot1:0.17,robot2:0.2`` (a launch arg) or a YAML mapping, as names -> numbers."""
    if isinstance(value, dict):
        pairs = [(str(key), item) for key, item in value.items()]
    else:
        pairs = []
        for entry in value.replace(",", " ").split():
            key, colon, item = entry.partition(":")
            if not (colon and key):
                raise ValueError(f"~{name}: expected NAME:NUMBER entries, got {entry!r}")
            pairs.append((key, item))
    try:
        return {key: float(item) for key, item in pairs}
    except (TypeError, ValueError):
        raise ValueError(f"~{name}: expected NAME:NUMBER entries, got {value!r}") from None


def open_store_from_params(state_dir: Path):
    """The store named by ``~store`` (local | hdfs), at ``~store_root`` or ``~hdfs_uri``."""
    kind = rospy.get_param("~store", "local")
    if kind == "local":
        return open_store(
            "local", root=Path(rospy.get_param("~store_root", str(state_dir / "store")))
        )
    return open_store(kind, uri=rospy.get_param("~hdfs_uri", ""))
