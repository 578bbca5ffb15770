"""Occupancy-grid maps: the OccupancyMap type, map_server files, cropping and PNG rendering."""

from davinci.maps.map_server import as_served, read_map_server, write_map_server
from davinci.maps.occupancy_map import UNKNOWN, OccupancyMap
from davinci.maps.render import render_png

__all__ = [
    "UNKNOWN",
    "OccupancyMap",
    "as_served",
    "read_map_server",
    "render_png",
    "write_map_server",
]
