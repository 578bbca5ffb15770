"""map_server's on-disk format: a YAML description next to a greyscale image (map.yaml + map.pgm).

Writing follows ROS map_saver (trinary PGM: 0 occupied, 254 free, 205 unknown, image row 0 at the
top); reading follows map_server's image loader (modes trinary, scale and raw, ``negate``,
thresholds, the image path relative to the YAML file), so maps go both ways between DAvinCi and
any ROS navigation stack.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError
from ruamel.yaml import YAML, YAMLError

from davinci.io.errors import DataError
from davinci.maps.occupancy_map import UNKNOWN, OccupancyMap

OCCUPIED_PIXEL, FREE_PIXEL, UNKNOWN_PIXEL = 0, 254, 205
# map_saver's default --free and --occ: cells at most 25 % are free, at least 65 % occupied.
SAVER_FREE_PERCENT, SAVER_OCCUPIED_PERCENT = 25, 65
MODES = ("trinary", "scale", "raw")
# map_server's YAML thresholds as map_saver writes them.
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196


def write_map_server(
    directory: str | Path,
    occ_map: OccupancyMap,
    name: str = "map",
    *,
    occupied_thresh: float = OCCUPIED_THRESH,
    free_thresh: float = FREE_THRESH,
    negate: int = 0,
) -> tuple[Path, Path]:
    """Write ``NAME.yaml`` and ``NAME.pgm`` into ``directory`` as map_saver does; return both paths.

    Cells of at most 25 % become free, of at least 65 % occupied, the rest unknown (map_saver's
    defaults). ``occupied_thresh``, ``free_thresh`` and ``negate`` go into the YAML for map_server
    to load the image with; with ``negate=1`` the pixels are inverted so the map loads the same.
    The image is written before the YAML, each through a rename, so a reader that finds the YAML
    always finds the whole image.
    """
    if not name or Path(name).name != name or name in (".", ".."):
        raise ValueError(f"map name must be a plain file name, got {name!r}")
    if negate not in (0, 1):
        raise ValueError(f"negate must be 0 or 1, got {negate!r}")
    _check_thresholds_decode_trinary(occupied_thresh, free_thresh)
    directory = Path(directory)
    yaml_path, image_path = directory / f"{name}.yaml", directory / f"{name}.pgm"

    pixels = _saver_pixels(occ_map)
    if negate:
        pixels = 255 - pixels
    header = (
        f"P5\n# CREATOR: davinci {occ_map.resolution:.3f} m/pix\n"
        f"{occ_map.width} {occ_map.height}\n255\n"
    ).encode("ascii")
    # Row 0 of an image is its top row; row 0 of the grid is its bottom row.
    _write_atomically(image_path, header + np.flipud(pixels).tobytes())

    x, y, yaw = occ_map.origin
    description = (
        f"image: {image_path.name}\n"
        f"resolution: {_yaml_number(occ_map.resolution)}\n"
        f"origin: [{_yaml_number(x)}, {_yaml_number(y)}, {_yaml_number(yaw)}]\n"
        f"negate: {negate}\n"
        f"occupied_thresh: {occupied_thresh!r}\n"
        f"free_thresh: {free_thresh!r}\n\n"
    )
    _write_atomically(yaml_path, description.encode("ascii"))
    return yaml_path, image_path


def _saver_pixels(occ_map: OccupancyMap) -> np.ndarray:
    """(H, W) map_saver pixels of the grid, row for row: free, occupied or unknown grey."""
    pixels = np.full(occ_map.data.shape, UNKNOWN_PIXEL, dtype=np.uint8)
    known = occ_map.data != UNKNOWN
    pixels[known & (occ_map.data <= SAVER_FREE_PERCENT)] = FREE_PIXEL
    pixels[occ_map.data >= SAVER_OCCUPIED_PERCENT] = OCCUPIED_PIXEL
    return pixels


def as_served(occ_map: OccupancyMap) -> OccupancyMap:
    """``occ_map`` as map_server loads it back from :func:`write_map_server`'s files (free 0,
    occupied 100, unknown -1): the map the server serves and robots plan on. Pictures of a run
    are drawn from it, so that ``davinci map``'s map.png and the served PNG show the same map."""
    data = _occupancy_from_pixels(
        _saver_pixels(occ_map)[:, :, None], "trinary", False, OCCUPIED_THRESH, FREE_THRESH
    )
    return OccupancyMap(data.astype(np.int8), occ_map.resolution, occ_map.origin)


def read_map_server(yaml_path: str | Path) -> OccupancyMap:
    """Load a map_server map (YAML + image) into an OccupancyMap, exactly as map_server does.

    Per pixel: average the channels (excluding alpha in scale and raw modes), invert if
    ``negate``, ``occ = (255 - average) / 255``; then ``occ > occupied_thresh`` is 100,
    ``occ < free_thresh`` is 0, and the rest is -1 in trinary mode (or where alpha is 0) and
    ``99 * (occ - free_thresh) / (occupied_thresh - free_thresh)`` in scale mode. Raw mode takes
    the average itself as the value (255 for unknown). Errors name the file and the field.
    """
    yaml_path = Path(yaml_path)
    description = _load_description(yaml_path)
    resolution = _positive_number(yaml_path, description, "resolution")
    negate = _field(yaml_path, description, "negate")
    if isinstance(negate, bool) or not isinstance(negate, int):
        raise DataError(yaml_path, f"must be an integer (0 or 1), got {negate!r}", field="negate")
    occupied_thresh = _number(yaml_path, description, "occupied_thresh")
    free_thresh = _number(yaml_path, description, "free_thresh")
    if free_thresh > occupied_thresh:
        raise DataError(
            yaml_path,
            f"{free_thresh} exceeds occupied_thresh {occupied_thresh}",
            field="free_thresh",
        )
    mode = description.get("mode", "trinary")
    if mode not in MODES:
        raise DataError(yaml_path, f"must be one of {', '.join(MODES)}, got {mode!r}", field="mode")
    origin = _field(yaml_path, description, "origin")
    if not (
        isinstance(origin, list)
        and len(origin) == 3
        and all(_is_finite_number(value) for value in origin)
    ):
        raise DataError(yaml_path, f"must be [x, y, yaw] numbers, got {origin!r}", field="origin")
    image = _field(yaml_path, description, "image")
    if not isinstance(image, str) or not image:
        raise DataError(yaml_path, f"must be a non-empty file name, got {image!r}", field="image")

    channels = _load_channels(yaml_path.parent / image)
    data = _occupancy_from_pixels(channels, mode, bool(negate), occupied_thresh, free_thresh)
    if mode == "raw" and np.any((data < UNKNOWN) | (data > 100)):
        bad = int(data[(data < UNKNOWN) | (data > 100)][0])
        raise DataError(
            yaml_path.parent / image, f"raw mode value {bad} outside -1..100", field="pixels"
        )
    # Image row 0 is the top of the map; grid row 0 is the bottom.
    return OccupancyMap(np.flipud(data).astype(np.int8), resolution, tuple(map(float, origin)))


def _occupancy_from_pixels(
    channels: np.ndarray, mode: str, negate: bool, occupied_thresh: float, free_thresh: float
) -> np.ndarray:
    """(H, W) int occupancy values of an (H, W, C) uint8 image, map_server's per-pixel rule."""
    has_alpha = channels.shape[2] in (2, 4)
    # map_server averages alpha in with the colours in trinary mode, to keep its old behaviour.
    colour = channels if mode == "trinary" or not has_alpha else channels[:, :, :-1]
    average = colour.astype(np.float64).mean(axis=2)
    if negate:
        average = 255.0 - average
    if mode == "raw":
        # map_server stores the truncated average in an int8: 255 wraps to -1 (unknown).
        return np.trunc(average).astype(np.int64).astype(np.uint8).astype(np.int8)
    occ = (255.0 - average) / 255.0
    transparent = channels[:, :, -1] == 0 if has_alpha else np.zeros(occ.shape, dtype=bool)
    if mode == "scale":
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = (occ - free_thresh) / (occupied_thresh - free_thresh)
        between = np.where(transparent, UNKNOWN, np.trunc(99.0 * np.nan_to_num(ratio)))
    else:
        between = np.full(occ.shape, UNKNOWN)
    return np.where(occ > occupied_thresh, 100, np.where(occ < free_thresh, 0, between)).astype(
        np.int64
    )


def _load_channels(image_path: Path) -> np.ndarray:
    """(H, W, C) uint8 pixels of a map image, C = 1 grey, 2 grey + alpha, 3 RGB or 4 RGBA."""
    try:
        with Image.open(image_path) as image:
            image.load()
            if image.mode == "1":
                image = image.convert("L")
            elif image.mode == "P":
                image = image.convert("RGBA" if "transparency" in image.info else "RGB")
            if image.mode not in ("L", "LA", "RGB", "RGBA"):
                raise DataError(image_path, f"unsupported image mode {image.mode} (need 8-bit)")
            pixels = np.asarray(image, dtype=np.uint8)
    except FileNotFoundError:
        raise DataError(image_path, "map image not found", field="image") from None
    except (UnidentifiedImageError, OSError) as error:
        raise DataError(image_path, f"cannot read map image ({error})", field="image") from None
    return pixels.reshape(*pixels.shape[:2], -1)


def _load_description(yaml_path: Path) -> dict:
    try:
        text = yaml_path.read_text()
    except FileNotFoundError:
        raise DataError(yaml_path, "map description not found") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(yaml_path, f"cannot read map description ({error})") from None
    try:
        description = YAML(typ="safe", pure=True).load(text)
    except YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        line = None if mark is None else mark.line + 1
        problem = getattr(error, "problem", None) or str(error)
        raise DataError(yaml_path, f"not valid YAML: {problem}", line=line) from None
    if not isinstance(description, dict):
        raise DataError(yaml_path, "must be a YAML mapping of map_server fields")
    return description


def _field(yaml_path: Path, description: dict, name: str) -> object:
    if name not in description:
        raise DataError(yaml_path, "missing (map_server requires it)", field=name)
    return description[name]


def _is_finite_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _number(yaml_path: Path, description: dict, name: str) -> float:
    value = _field(yaml_path, description, name)
    if not _is_finite_number(value):
        raise DataError(yaml_path, f"must be a number, got {value!r}", field=name)
    return float(value)


def _positive_number(yaml_path: Path, description: dict, name: str) -> float:
    value = _number(yaml_path, description, name)
    if value <= 0:
        raise DataError(yaml_path, f"must be positive, got {value}", field=name)
    return value


def _check_thresholds_decode_trinary(occupied_thresh: float, free_thresh: float) -> None:
    """ValueError unless map_server would read the trinary pixels back as the same classes."""
    free_occ, unknown_occ = (255 - FREE_PIXEL) / 255, (255 - UNKNOWN_PIXEL) / 255
    if not (free_occ < free_thresh <= unknown_occ <= occupied_thresh < 1.0):
        raise ValueError(
            f"thresholds free {free_thresh}, occupied {occupied_thresh} would misread the map: "
            f"need {free_occ:.4f} < free_thresh <= {unknown_occ:.4f} <= occupied_thresh < 1"
        )


def _yaml_number(value: float) -> str:
    """map_saver's ``%f`` where that is exact, else the shortest form that reads back exactly."""
    fixed = f"{value:f}"
    return fixed if float(fixed) == value else repr(float(value))


def _write_atomically(path: Path, content: bytes) -> None:
    # A unique partial file per write, so concurrent writers never interleave their bytes.
    handle, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(content)
        os.chmod(partial, 0o644)
        os.replace(partial, path)
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise
