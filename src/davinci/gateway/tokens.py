"""Bearer tokens of robots and other entities, kept hashed in a YAML file.

The file (``tokens_file:=PATH``; ``davinci token create`` writes entries)::

    tokens:
      - name: robot1              # who holds it; recorded as the uploader of its bags
        sha256: 5f1c...           # SHA-256 of the token, hex; the token itself is never stored
        robots: [robot1]          # the robots it may act for; ["*"] = every robot
        scopes: [read, write]     # read: GET requests; write: uploads and map builds
                                  # maps:NAME (or maps:*): may publish versions of map NAME

A map's owners are the robots its versions were built from: a token with ``write`` may build a
map that is new or owned only by its robots; any other map needs ``maps:NAME`` (or a token for
every robot).

Tokens are 256 random bits, so a plain SHA-256 is enough to keep them useless if the file leaks
(slow password hashes exist for guessable secrets) and keeps checking a request cheap.
"""

from __future__ import annotations

import hashlib
import logging
import secrets
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from ruamel.yaml import YAML, YAMLError

from davinci.io.errors import DataError
from davinci.names import validate_name

READ, WRITE = "read", "write"
SCOPES = (READ, WRITE)
MAP_SCOPE = "maps:"
"""Prefix of a map write scope: ``maps:NAME``, or ``maps:*`` for every map."""
ALL_ROBOTS = "*"
TOKEN_PREFIX = "dvt_"
LOG = logging.getLogger("davinci.gateway.tokens")


@dataclass(frozen=True)
class Principal:
    """The holder of a valid token and what it may do."""

    name: str
    robots: frozenset[str]
    scopes: frozenset[str]

    @property
    def all_robots(self) -> bool:
        return ALL_ROBOTS in self.robots

    def may_act_for(self, robot: str) -> bool:
        return self.all_robots or robot in self.robots

    def may_write_map(self, name: str, owners: set[str]) -> bool:
        """May this holder publish a version of map ``name``, whose versions were built from the
        robots ``owners`` (empty: a new map)?"""
        if WRITE not in self.scopes:
            return False
        if self.all_robots or {MAP_SCOPE + name, MAP_SCOPE + ALL_ROBOTS} & self.scopes:
            return True
        return owners <= self.robots


def hash_token(token: str) -> str:
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def new_token() -> str:
    """A fresh random token (shown once to its holder, stored only as its hash)."""
    return TOKEN_PREFIX + secrets.token_urlsafe(32)


class TokenRegistry:
    """Principals by token hash."""

    def __init__(self, principals_by_hash: dict[str, Principal]) -> None:
        self._by_hash = dict(principals_by_hash)

    def authenticate(self, token: str) -> Principal | None:
        """The principal holding ``token``, or None if it is not a known token."""
        return self._by_hash.get(hash_token(token))

    def __len__(self) -> int:
        return len(self._by_hash)


def token_entry(name: str, token: str, robots: list[str], scopes: list[str]) -> dict:
    """The YAML entry of ``token`` (hashed), checked as :func:`load_tokens` checks entries."""
    entry = {"name": name, "sha256": hash_token(token), "robots": robots, "scopes": scopes}
    _principal("<new entry>", 0, entry)
    return entry


def add_token(
    path: str | Path, name: str, robots: list[str] | None = None, scopes: list[str] | None = None
) -> str:
    """Create a token for ``name`` (default: every robot, read and write), append its hashed
    entry to the tokens file at ``path`` (created, mode 0600) and return the token itself."""
    path = Path(path)
    token = new_token()
    entry = token_entry(name, token, robots or [ALL_ROBOTS], scopes or list(SCOPES))
    yaml = YAML(typ="safe")
    document: dict = {"tokens": []}
    if path.exists():
        load_tokens(path)  # never append to a file that is already broken
        document = yaml.load(path.read_text()) or document
    document["tokens"].append(entry)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    with partial.open("w") as out:
        yaml.dump(document, out)
    partial.chmod(0o600)
    partial.replace(path)
    return token


def load_tokens(path: str | Path) -> TokenRegistry:
    """The registry of a tokens file; DataError naming the entry and field that is wrong."""
    path = Path(path)
    try:
        document = YAML(typ="safe").load(path.read_text())
    except OSError as error:
        raise DataError(path, f"cannot read tokens file: {error.strerror}") from None
    except YAMLError as error:
        raise DataError(path, f"not valid YAML: {error}") from None
    entries = (document or {}).get("tokens") if isinstance(document, dict | None) else None
    if not isinstance(entries, list):
        raise DataError(path, "expected a top-level 'tokens:' list", field="tokens")
    principals: dict[str, Principal] = {}
    for number, entry in enumerate(entries):
        principal = _principal(path, number, entry)
        digest = entry["sha256"].lower()
        if digest in principals:
            raise DataError(path, "the same token hash appears twice", field=f"tokens[{number}]")
        principals[digest] = principal
    return TokenRegistry(principals)


def _principal(path: str | Path, number: int, entry: object) -> Principal:
    where = f"tokens[{number}]"
    if not isinstance(entry, dict):
        raise DataError(path, "each token entry must be a mapping", field=where)
    unknown = sorted(set(entry) - {"name", "sha256", "robots", "scopes"})
    if unknown:
        raise DataError(path, f"unknown key(s) {', '.join(unknown)}", field=where)
    name = entry.get("name")
    if not isinstance(name, str) or not name:
        raise DataError(path, "needs a non-empty name", field=f"{where}.name")
    digest = entry.get("sha256")
    if not isinstance(digest, str) or len(digest) != 64 or not _is_hex(digest):
        raise DataError(
            path, "needs the 64 hex digits of the token's SHA-256", field=f"{where}.sha256"
        )
    robots = entry.get("robots")
    if not isinstance(robots, list) or not robots:
        raise DataError(path, "needs a list of robot names or ['*']", field=f"{where}.robots")
    for robot in robots:
        if robot != ALL_ROBOTS:
            try:
                validate_name("robot", robot)
            except ValueError as error:
                raise DataError(path, str(error), field=f"{where}.robots") from None
    scopes = entry.get("scopes")
    if not isinstance(scopes, list) or not scopes or not all(map(_is_scope, scopes)):
        raise DataError(
            path,
            f"scopes must be a non-empty list of {SCOPES} or {MAP_SCOPE}NAME",
            field=f"{where}.scopes",
        )
    return Principal(name, frozenset(robots), frozenset(scopes))


def _is_scope(scope: object) -> bool:
    if not isinstance(scope, str):
        return False
    if not scope.startswith(MAP_SCOPE):
        return scope in SCOPES
    name = scope.removeprefix(MAP_SCOPE)
    try:
        return name == ALL_ROBOTS or bool(validate_name("map", name))
    except ValueError:
        return False


def _is_hex(text: str) -> bool:
    try:
        int(text, 16)
    except ValueError:
        return False
    return True


class WatchedTokenFile:
    """The registry of a tokens file, reloaded when the file changes (checked at most once per
    ``check_every_s``), so tokens added or revoked take effect without a restart. A changed
    file that does not load keeps the last good registry, and the error is logged."""

    def __init__(self, path: str | Path, check_every_s: float = 1.0) -> None:
        self.path = Path(path)
        self.check_every_s = check_every_s
        self._registry = load_tokens(self.path)
        self._seen = self._stamp()
        self._checked = time.monotonic()
        self._lock = threading.Lock()

    def _stamp(self) -> tuple[int, int] | None:
        try:
            stat = self.path.stat()
        except OSError:
            return None
        return stat.st_mtime_ns, stat.st_size

    def current(self) -> TokenRegistry:
        with self._lock:
            now = time.monotonic()
            if now - self._checked >= self.check_every_s:
                self._checked = now
                stamp = self._stamp()
                if stamp != self._seen:
                    self._seen = stamp
                    try:
                        self._registry = load_tokens(self.path)
                        LOG.info("reloaded %d token(s) from %s", len(self._registry), self.path)
                    except DataError as error:
                        LOG.error("kept the previous tokens: %s", error)
            return self._registry

    def authenticate(self, token: str) -> Principal | None:
        return self.current().authenticate(token)

    def __len__(self) -> int:
        return len(self.current())
