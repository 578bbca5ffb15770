"""The gateway's settings (launch args of server.launch become these)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from davinci.gateway.tokens import READ, WRITE
from davinci.server.limits import Limits

# ROS services reachable through POST /api/v1/services/{service}, with the scope each needs.
DEFAULT_SERVICES: dict[str, str] = {
    "/davinci/build_map": WRITE,
    "/davinci/job_status": READ,
    "/davinci/get_map_section": READ,
    "/davinci/list_maps": READ,
    "/davinci/list_bags": READ,
    "/davinci/list_jobs": READ,
    "/davinci/get_map_trajectory": READ,
    "/davinci/static_map": READ,
    "/davinci/localize": READ,
    "/davinci/make_plan": READ,
    "/davinci/make_plans": READ,
}
# Latched topics readable through GET /api/v1/topics/{topic}.
DEFAULT_TOPICS: tuple[str, ...] = ("/davinci/map", "/davinci/map_metadata", "/davinci/map_updated")


@dataclass
class GatewayConfig:
    state_dir: Path
    """The server's state directory: uploads are spooled below it (``gateway-uploads/``)."""
    port: int = 8080
    bind: str = "127.0.0.1"
    tokens_file: Path | None = None
    tls_cert: Path | None = None
    tls_key: Path | None = None
    max_upload_bytes: int = 512 * 2**20
    max_request_bytes: int = 4 * 2**20
    """Every other request body (service calls)."""
    rate: float = 50.0
    """Requests per second per token holder, sustained."""
    burst: int = 200
    services: dict[str, str] = field(default_factory=lambda: dict(DEFAULT_SERVICES))
    topics: tuple[str, ...] = DEFAULT_TOPICS
    ros_timeout_s: float = 30.0
    """Longest wait for one ROS call: past it the request is a 504, the worker free again."""
    upload_idle_timeout_s: float = 30.0
    """An upload that sends nothing for this long is dropped (and its spool file deleted)."""
    default_map: str = "building"
    """The server's default map: the one a build without a map name writes (for its scope)."""
    limits: Limits = field(default_factory=Limits)
    lossless_floats: bool = False
    """Write non-finite floats as "NaN"/"Infinity"/"-Infinity", not rosbridge's null."""

    @property
    def tls(self) -> bool:
        return self.tls_cert is not None

    def __post_init__(self) -> None:
        if (self.tls_cert is None) != (self.tls_key is None):
            raise ValueError("TLS needs both tls_cert and tls_key")
        for scope in self.services.values():
            if scope not in (READ, WRITE):
                raise ValueError(f"service scope must be {READ} or {WRITE}, got {scope!r}")
