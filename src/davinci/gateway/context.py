"""What every handler shares: settings, tokens, the store, the ROS bridge and a worker pool."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from davinci.gateway.config import GatewayConfig
from davinci.gateway.map_formats import BodyCache
from davinci.gateway.rate_limit import RateLimiter
from davinci.gateway.ros_bridge import RosBridge
from davinci.gateway.tokens import TokenRegistry, WatchedTokenFile
from davinci.store import BagStore


@dataclass
class GatewayContext:
    config: GatewayConfig
    tokens: TokenRegistry | WatchedTokenFile
    store: BagStore
    bridge: RosBridge
    executor: ThreadPoolExecutor = field(
        default_factory=lambda: ThreadPoolExecutor(8, thread_name_prefix="gateway")
    )
    cache: BodyCache = field(default_factory=lambda: BodyCache(256 * 2**20))
    limiter: RateLimiter = field(init=False)

    def __post_init__(self) -> None:
        self.limiter = RateLimiter(self.config.rate, self.config.burst)

    @property
    def spool_root(self) -> Path:
        return Path(self.config.state_dir) / "gateway-uploads"

    @property
    def spool_dir(self) -> Path:
        """This process's own spool folder: a gateway sweeps only those of dead processes."""
        return self.spool_root / str(os.getpid())
