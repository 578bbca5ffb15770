"""Registration: where a scan (or a map) fits a map, without a pose hint if need be."""

from davinci.registration.correlative import (
    SCAN_TOLERANCE,
    SCAN_TUNING,
    GlobalMatcher,
    Match,
    Refusal,
    scan_points,
)

__all__ = ["SCAN_TOLERANCE", "SCAN_TUNING", "GlobalMatcher", "Match", "Refusal", "scan_points"]
