"""The package structure the guide asks for, read from the sources with ast (nothing imported).

- No import cycle between davinci's subpackages: package A depends on B when any module of A
  imports anything of B (at any place in the file, type-checking blocks included).
- The Roomba and Rovio emulators import nothing from davinci.proxies: they are written from the
  published protocol documents, so a constant wrong in a proxy cannot also be wrong in the
  emulator that tests it.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator

from testpaths import ROOT

PACKAGE_ROOT = ROOT / "src" / "davinci"
SUBPACKAGES = sorted(
    path.name for path in PACKAGE_ROOT.iterdir() if path.is_dir() and any(path.glob("*.py"))
)


def imported_modules(source: str, module: str) -> Iterator[str]:
    """Absolute names of what the source of ``module`` (``davinci.x.y``) imports; relative
    imports are resolved."""
    parts = module.split(".")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                package = parts[: len(parts) - node.level]
                base = ".".join([*package, base] if base else package)
            yield base
            # `from davinci import slam` names a subpackage, not an attribute.
            yield from (f"{base}.{alias.name}" for alias in node.names)


def subpackage_of(module: str) -> str | None:
    names = module.split(".")
    if names[0] == "davinci" and len(names) > 1 and names[1] in SUBPACKAGES:
        return names[1]
    return None


def dependencies() -> dict[str, dict[str, set[str]]]:
    """package -> {package it imports: the files that import it}."""
    graph: dict[str, dict[str, set[str]]] = {name: {} for name in SUBPACKAGES}
    for name in SUBPACKAGES:
        for path in sorted((PACKAGE_ROOT / name).rglob("*.py")):
            module = ".".join(path.relative_to(PACKAGE_ROOT.parent).with_suffix("").parts)
            for imported in imported_modules(path.read_text(), module):
                target = subpackage_of(imported)
                if target is not None and target != name:
                    graph[name].setdefault(target, set()).add(str(path.relative_to(PACKAGE_ROOT)))
    return graph


def cycles(graph: dict[str, dict[str, set[str]]]) -> list[list[str]]:
    """Every elementary cycle, found by depth-first search from each package, each once."""
    found: list[list[str]] = []

    def walk(start: str, path: list[str]) -> None:
        for target in sorted(graph[path[-1]]):
            if target == start:
                found.append(path[:])
            elif target not in path and target > start:  # each cycle from its smallest name
                walk(start, [*path, target])

    for start in sorted(graph):
        walk(start, [start])
    return found


def edges_of(cycle: list[str]) -> list[tuple[str, str]]:
    return list(zip(cycle, [*cycle[1:], cycle[0]], strict=True))


def describe(cycle: list[str], graph: dict[str, dict[str, set[str]]]) -> str:
    return "; ".join(f"{a} -> {b} ({', '.join(sorted(graph[a][b]))})" for a, b in edges_of(cycle))


def test_the_cycle_finder_sees_direct_and_longer_cycles() -> None:
    graph = {"a": {"b": {"a/x.py"}}, "b": {"c": {"b/y.py"}}, "c": {"a": {"c/z.py"}}, "d": {}}
    assert cycles(graph) == [["a", "b", "c"]]
    graph["d"] = {"a": {"d/w.py"}}
    graph["a"]["d"] = {"a/v.py"}
    assert sorted(map(tuple, cycles(graph))) == [("a", "b", "c"), ("a", "d")]


def test_imports_are_read_relative_or_absolute() -> None:
    source = "from ..store import hdfs\nfrom . import names\nimport davinci.io.bag\nimport rospy\n"
    modules = set(imported_modules(source, "davinci.hadoop.driver"))
    assert {"davinci.store.hdfs", "davinci.hadoop.names", "davinci.io.bag", "rospy"} <= modules
    assert subpackage_of("davinci.store.hdfs") == "store"
    assert subpackage_of("davinci.names") is None
    assert subpackage_of("rospy") is None


def test_no_import_cycle_between_subpackages() -> None:
    graph = dependencies()
    found = cycles(graph)
    assert not found, "import cycles: " + " | ".join(describe(cycle, graph) for cycle in found)


def test_emulators_share_nothing_with_the_proxies() -> None:
    shared = dependencies()["emulators"].get("proxies", set())
    assert not shared, f"emulators import davinci.proxies in {sorted(shared)}"
