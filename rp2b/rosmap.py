"""ROS map_server maps (YAML + PGM): :func:`read_ros_map` and :func:`write_ros_map` (see their
docstrings for the conventions). The PGM images themselves are read and written by Pillow (P5 and P2
in, P5 out, as map_saver writes them).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .grid import OccupancyGrid

__all__ = ["RosMapError", "read_ros_map", "write_ros_map", "read_pgm", "write_pgm"]


class RosMapError(ValueError):
    """Invalid ROS map input; the message names the file and the field."""


ROS_MODES = ("trinary", "scale", "raw")


def _pgm_error(path, e: Exception, stage: str) -> RosMapError:
    """A clear message for Pillow's error while reading a PGM ``stage`` ("header" or "data")."""
    text = str(e)
    if stage == "header":
        if "EOF" in text:
            return RosMapError(f"{path}: truncated PGM header (expected magic, width, height, maxval)")
        if "invalid literal" in text or "Non-decimal" in text:
            return RosMapError(f"{path}: PGM header width/height/maxval must be integers ({text})")
        return RosMapError(f"{path}: malformed PGM header ({text})")
    if "truncated" in text or "not enough image data" in text:
        return RosMapError(f"{path}: PGM pixel data truncated ({text})")
    if "too large" in text:
        return RosMapError(f"{path}: a pixel value exceeds the header's maxval ({text})")
    if "invalid literal" in text:
        return RosMapError(f"{path}: P2 pixel values must be integers ({text})")
    return RosMapError(f"{path}: malformed PGM pixel data ({text})")


def read_pgm(path) -> np.ndarray:
    """Read a PGM image (P5 binary or P2 ASCII, 8 or 16 bit; ``#`` comments in the header) with Pillow.

    Returns an (h, w) int64 array of values scaled to 0..255 (Pillow scales
    a maxval other than 255 to 255, or to 65535 above 255; the latter is
    rounded here to 0..255), row 0 the top row.
    """
    from PIL import Image, UnidentifiedImageError
    path = Path(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise RosMapError(f"{path}: cannot read the image ({e.strerror or e})") from None
    with f:
        magic = f.read(2)
        if magic not in (b"P5", b"P2"):
            raise RosMapError(f"{path}: not a PGM image (magic {magic!r}; expected b'P5' or b'P2')")
        f.seek(0)
        try:
            im = Image.open(f, formats=["PPM"])
        except (ValueError, SyntaxError, UnidentifiedImageError, OSError) as e:
            raise _pgm_error(path, e, "header") from None
        try:
            im.load()
        except (ValueError, SyntaxError, OSError) as e:
            raise _pgm_error(path, e, "data") from None
        if im.mode not in ("L", "I", "I;16", "I;16B"):
            raise RosMapError(f"{path}: not a grey-scale PGM image (Pillow mode {im.mode})")
        img = np.asarray(im).astype(np.int64)
        if im.mode != "L":
            img = np.rint(img * (255.0 / 65535.0)).astype(np.int64)
    return img


def write_pgm(path, img) -> None:
    """Write an (h, w) uint8 image as binary PGM (P5, maxval 255, map_saver's format) with Pillow, row 0 on top."""
    from PIL import Image
    img = np.asarray(img)
    if img.ndim != 2 or img.size == 0 or img.min() < 0 or img.max() > 255:
        raise ValueError(f"a PGM image must be a non-empty 2-D array of values 0..255, got shape {img.shape}")
    Image.fromarray(np.ascontiguousarray(img, dtype=np.uint8), mode="L").save(path, format="PPM")


def _field(meta: dict, key: str, path, kind, required=True, default=None):
    if key not in meta:
        if required:
            raise RosMapError(f"{path}, field {key!r}: missing")
        return default
    v = meta[key]
    if kind == "number":
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise RosMapError(f"{path}, field {key!r}: expected a finite number, got {v!r}")
        return float(v)
    if kind == "flag":
        if isinstance(v, bool) or v in (0, 1):
            return int(v)
        raise RosMapError(f"{path}, field {key!r}: expected 0 or 1, got {v!r}")
    if kind == "string":
        if not isinstance(v, str) or not v:
            raise RosMapError(f"{path}, field {key!r}: expected a non-empty string, got {v!r}")
        return v
    raise AssertionError(kind)


def read_ros_map(yaml_path, unknown_value: int = 100) -> OccupancyGrid:
    """Read a ROS map_server map (YAML + PGM) as an :class:`OccupancyGrid`.

    YAML fields: ``image`` (a PGM file, P5 or P2, relative to the YAML file
    unless absolute), ``resolution`` (> 0), ``origin`` [x, y, yaw] (the lower
    left corner of the lower left pixel; yaw must be 0, rotated maps are not
    supported), ``negate`` (0/1), ``occupied_thresh`` and ``free_thresh`` (in
    [0, 1], free < occupied), optional ``mode`` (``trinary`` default,
    ``scale``, ``raw``). As map_server does: a pixel p (scaled to 0..255) has
    occupancy probability occ = (255 - p)/255 (p/255 with negate); occ >
    occupied_thresh -> 100, occ < free_thresh -> 0, otherwise unknown
    (trinary) or 1 + 98 (occ - free)/(occ_th - free), truncated (scale); raw
    mode takes the (negated) pixel value itself, values above 100 unknown.
    Unknown cells get ``unknown_value`` (default 100, i.e. not traversable).
    Image row 0 is the top of the map (largest y): grid row iy = h - 1 - row.
    The grid origin is the centre of cell (0, 0): YAML origin + resolution/2.
    """
    import yaml

    yaml_path = Path(yaml_path)
    if not 0 <= unknown_value <= 100:
        raise ValueError(f"unknown_value must lie in [0, 100], got {unknown_value}")
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except OSError as e:
        raise RosMapError(f"{yaml_path}: cannot read the map file ({e.strerror or e})") from None
    except yaml.YAMLError as e:
        raise RosMapError(f"{yaml_path}: not valid YAML ({e})") from None
    if not isinstance(meta, dict):
        raise RosMapError(f"{yaml_path}: expected a mapping of map fields, got {type(meta).__name__}")
    image = _field(meta, "image", yaml_path, "string")
    res = _field(meta, "resolution", yaml_path, "number")
    if res <= 0:
        raise RosMapError(f"{yaml_path}, field 'resolution': expected a positive number, got {res!r}")
    origin = meta.get("origin")
    if origin is None:
        raise RosMapError(f"{yaml_path}, field 'origin': missing")
    if (not isinstance(origin, (list, tuple)) or len(origin) != 3
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in origin)):
        raise RosMapError(f"{yaml_path}, field 'origin': expected [x, y, yaw] of finite numbers, got {origin!r}")
    if origin[2] != 0:
        raise RosMapError(f"{yaml_path}, field 'origin': yaw {origin[2]!r} is not supported (only 0)")
    negate = _field(meta, "negate", yaml_path, "flag")
    occ_th = _field(meta, "occupied_thresh", yaml_path, "number")
    free_th = _field(meta, "free_thresh", yaml_path, "number")
    for key, v in (("occupied_thresh", occ_th), ("free_thresh", free_th)):
        if not 0 <= v <= 1:
            raise RosMapError(f"{yaml_path}, field {key!r}: expected a number in [0, 1], got {v!r}")
    if free_th >= occ_th:
        raise RosMapError(f"{yaml_path}, field 'free_thresh': {free_th!r} must be below occupied_thresh {occ_th!r}")
    mode = _field(meta, "mode", yaml_path, "string", required=False, default="trinary")
    if mode not in ROS_MODES:
        raise RosMapError(f"{yaml_path}, field 'mode': expected one of {ROS_MODES}, got {mode!r}")
    img_path = Path(image) if os.path.isabs(image) else yaml_path.parent / image
    if not img_path.is_file():
        raise RosMapError(f"{yaml_path}, field 'image': file {str(img_path)!r} not found")
    if img_path.suffix.lower() not in (".pgm", ".pnm", ""):
        raise RosMapError(f"{yaml_path}, field 'image': only PGM images are supported, got {image!r}")
    px = read_pgm(img_path)
    if negate:
        px = 255 - px
    unknown = np.zeros(px.shape, dtype=bool)
    if mode == "raw":
        val = px.copy()
        unknown = val > 100
    else:
        occ = (255 - px) / 255.0
        val = np.zeros(px.shape, dtype=np.int64)
        val[occ > occ_th] = 100
        mid = ~(occ > occ_th) & ~(occ < free_th)
        if mode == "trinary":
            unknown = mid
        else:
            val[mid] = (1 + 98 * (occ[mid] - free_th) / (occ_th - free_th)).astype(np.int64)
    val[unknown] = unknown_value
    data = np.ascontiguousarray(val[::-1].astype(np.uint8))
    return OccupancyGrid((float(origin[0]) + res / 2, float(origin[1]) + res / 2), float(res), data)


def write_ros_map(grid: OccupancyGrid, yaml_path, image: str | None = None, mode: str = "trinary",
                  occupied_thresh: float = 0.65, free_thresh: float = 0.196) -> Path:
    """Write ``grid`` as a ROS map_server map: ``yaml_path`` and a P5 PGM beside it.

    ``trinary`` (map_saver's format): value >= 65 -> 0 (black, occupied),
    value <= 25 -> 254 (white, free), others 205 (unknown), with negate 0 and
    the given thresholds; exact for 0/100 grids such as :func:`rasterize`
    output. ``raw``: the pixel is the value itself (any 0..100 grid round
    trips). Returns the image path.
    """
    if mode not in ("trinary", "raw"):
        raise ValueError(f"mode must be 'trinary' or 'raw' for writing, got {mode!r}")
    if not 0 <= free_thresh < occupied_thresh <= 1:
        raise ValueError(f"need 0 <= free_thresh < occupied_thresh <= 1, got {free_thresh}, {occupied_thresh}")
    yaml_path = Path(yaml_path)
    d = np.asarray(grid.data)
    if d.ndim != 2 or d.size == 0 or d.min() < 0 or d.max() > 100:
        raise ValueError("grid data must be a non-empty 2-D array of values in [0, 100]")
    image = image or yaml_path.with_suffix(".pgm").name
    img_path = yaml_path.parent / image
    if mode == "raw":
        img = d.astype(np.uint8)
    else:
        img = np.full(d.shape, 205, dtype=np.uint8)
        img[d >= 65] = 0
        img[d <= 25] = 254
    write_pgm(img_path, img[::-1])
    res = float(grid.resolution)
    ox = float(grid.origin[0]) - res / 2
    oy = float(grid.origin[1]) - res / 2
    lines = [f"image: {image}", f"resolution: {res!r}", f"origin: [{ox!r}, {oy!r}, 0.0]", "negate: 0",
             f"occupied_thresh: {float(occupied_thresh)!r}", f"free_thresh: {float(free_thresh)!r}"]
    if mode != "trinary":
        lines.append(f"mode: {mode}")
    yaml_path.write_text("\n".join(lines) + "\n")
    return img_path
