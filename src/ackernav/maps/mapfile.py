"""Nav2 map files (map_server / map_saver / slam_toolbox): a YAML (image, resolution,
origin, negate, occupied_thresh, free_thresh, mode) and a PGM or PNG image whose top row is
the largest y.

Reading follows nav2_map_server's ``loadMapFromFile``: shade = mean of R, G, B (and alpha in
trinary mode for images with alpha), occ = shade if negate else 1 - shade; trinary: occ >
occupied_thresh -> 100, occ < free_thresh -> 0, else -1; scale: not fully opaque -> -1, then
as trinary but in between rint(100 (occ - free) / (occupied - free)); raw: round(255 shade)
if in 0..100 else -1 (negate not applied). The origin's yaw is read and ignored (as Nav2's
costmaps do). PGM is read and written here; PNG and other formats need Pillow.

Writing follows ``map_saver``: trinary 0 / 205 / 254 with thresholds rint(100 t), scale
gray (100 - c) / 100 with transparent unknown (PNG), raw gray = c, unknown 255. In trinary
mode the YAML's free_thresh is min(free_thresh, 0.196) (ROS 1's value) so that the unknown
grey 205 reads back as unknown (with Nav2's 0.25 it would read as free; slam_toolbox #587).
Round trips are exact for trinary, raw, and scale with free_thresh 0 and occupied_thresh 1
(PNG, to keep unknown's transparency).
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError, DependencyMissingError
from ackernav.io import atomic_path
from ackernav.limits import SizeLimitError, check_grid_cells
from ackernav.maps.grid import GridGeometry, OccupancyGrid

__all__ = ["MapFileError", "load_map", "read_image", "save_map"]

_MODES = ("trinary", "scale", "raw")
_TRINARY_FREE_MAX = 0.196


class MapFileError(ConfigError):
    """A map YAML or its image is missing, unreadable or inconsistent (names the file)."""


# Images ---------------------------------------------------------------------------------
def _check_image_size(path: Path, width: int, height: int) -> None:
    """Refuse an image over the grid-cell limit before its pixels are read."""
    try:
        check_grid_cells(width, height, f"{path}: map image", "crop or downsample the map")
    except SizeLimitError as exc:
        raise MapFileError(str(exc)) from None


def _read_pgm(path: Path) -> NDArray[np.float64]:
    """Gray levels in [0, 1] of a binary (P5) or ASCII (P2) PGM."""
    raw = path.read_bytes()
    tokens: list[bytes] = []
    pos = 0
    while len(tokens) < 4:
        while pos < len(raw) and raw[pos:pos + 1].isspace():
            pos += 1
        if pos < len(raw) and raw[pos:pos + 1] == b"#":
            while pos < len(raw) and raw[pos:pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(raw) and not raw[pos:pos + 1].isspace() and raw[pos:pos + 1] != b"#":
            pos += 1
        if start == pos:
            raise MapFileError(f"{path}: truncated PGM header")
        tokens.append(raw[start:pos])
    magic = tokens[0]
    if magic not in (b"P5", b"P2"):
        raise MapFileError(f"{path}: not a PGM image (magic {magic!r})")
    try:
        width, height, maxval = (int(t) for t in tokens[1:4])
    except ValueError:
        raise MapFileError(f"{path}: bad PGM header {tokens!r}") from None
    if width <= 0 or height <= 0 or not 0 < maxval < 65536:
        raise MapFileError(f"{path}: bad PGM size or maxval ({width} x {height}, {maxval})")
    _check_image_size(path, width, height)
    if magic == b"P5":
        pos += 1  # the single whitespace after maxval
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        need = width * height * dtype.itemsize
        body = raw[pos:]
        if len(body) < need:
            raise MapFileError(f"{path}: image data too short for its header's "
                               f"{width} x {height} pixels ({len(body)} of {need} bytes)")
        values = np.frombuffer(body[:need], dtype=dtype).astype(np.float64)
    else:
        try:
            values = np.array(raw[pos:].split()[:width * height], dtype=np.float64)
        except ValueError:
            raise MapFileError(f"{path}: an ASCII PGM (P2) holds whole numbers only") from None
        if values.size < width * height:
            raise MapFileError(f"{path}: image data too short for its header's "
                               f"{width} x {height} pixels ({values.size} values)")
    if values.size and not (values.min() >= 0.0 and values.max() <= maxval):
        raise MapFileError(f"{path}: pixel values outside 0..{maxval} (the header's maxval)")
    return (values / maxval).reshape(height, width)


def read_image(path: str | Path) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(colour channels (H, W, C) in [0, 1], alpha (H, W) in [0, 1] or None) of an image."""
    p = Path(path)
    if not p.is_file():
        raise MapFileError(f"{p}: image file not found")
    with open(p, "rb") as fh:
        magic = fh.read(2)
    if magic in (b"P5", b"P2"):
        return _read_pgm(p)[..., None], None
    try:
        from PIL import Image
    except ImportError:
        raise DependencyMissingError("pillow", "viz", f"reading the map image {p}") from None
    try:
        with warnings.catch_warnings():
            # our own size check (the grid-cell limit) follows; Pillow's warning would repeat it
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            opened = Image.open(p)
        with opened:
            _check_image_size(p, *opened.size)
            opened.load()
            img: Any = opened
            mode = img.mode
            if mode == "P":
                img = img.convert("RGBA" if "transparency" in img.info else "RGB")
            elif mode == "1":
                img = img.convert("L")
            elif mode == "PA":
                img = img.convert("RGBA")
            mode = img.mode
            arr = np.asarray(img)
    except (OSError, ValueError, Image.DecompressionBombError) as exc:
        raise MapFileError(f"{p}: cannot read the image ({exc})") from None
    if mode in ("I;16", "I;16B", "I;16L", "I"):
        return (arr.astype(np.float64) / 65535.0)[..., None], None
    a = arr.astype(np.float64) / 255.0
    if a.ndim == 2:
        return a[..., None], None
    if mode in ("LA", "RGBA"):
        return a[..., :-1], a[..., -1]
    return a[..., :3], None


def _write_pgm(path: Path, gray: NDArray[np.uint8]) -> None:
    h, w = gray.shape
    header = f"P5\n# CREATOR: ackernav map_saver\n{w} {h}\n255\n".encode("ascii")
    path.write_bytes(header + np.ascontiguousarray(gray).tobytes())


def _write_image(path: Path, fmt: str, gray: NDArray[np.uint8],
                 alpha: NDArray[np.uint8] | None) -> None:
    if fmt == "pgm":
        _write_pgm(path, gray)
        return
    try:
        from PIL import Image
    except ImportError:
        raise DependencyMissingError("pillow", "viz", f"writing {fmt} map images") from None
    if alpha is None:
        img = Image.fromarray(gray, mode="L")
    else:
        img = Image.fromarray(np.stack([gray, gray, gray, alpha], axis=-1), mode="RGBA")
    img.save(path, format=fmt.upper())


# YAML -----------------------------------------------------------------------------------
def _number(doc: dict[str, Any], key: str, path: Path) -> float:
    if key not in doc:
        raise MapFileError(f"{path}: missing key {key!r}")
    v = doc[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise MapFileError(f"{path}: {key} must be a number, got {v!r}")
    if not math.isfinite(v):
        raise MapFileError(f"{path}: {key} must be a finite number, got {v!r}")
    return float(v)


def _check_thresholds(occupied: float, free: float, where: str) -> None:
    for name, v in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0.0 <= v <= 1.0:
            raise MapFileError(f"{where}: {name} {v} is outside [0, 1]")
    if free >= occupied:
        raise MapFileError(f"{where}: free_thresh {free} must be below occupied_thresh "
                           f"{occupied}")


def _read_yaml(path: Path) -> dict[str, Any]:
    from ackernav.config import parse_yaml, read_text_file

    try:
        doc = parse_yaml(read_text_file(path, "map YAML"), str(path))
    except ConfigError as exc:
        raise MapFileError(str(exc)) from None
    if not isinstance(doc, dict):
        raise MapFileError(f"{path}: a map YAML must be a mapping")
    return doc


def load_map(yaml_path: str | Path, frame_id: str = "map") -> OccupancyGrid:
    """Read a Nav2 / slam_toolbox map (YAML + image) exactly as nav2_map_server does."""
    path = Path(yaml_path)
    doc = _read_yaml(path)
    image = doc.get("image")
    if not isinstance(image, str) or not image:
        raise MapFileError(f"{path}: 'image' must name the image file")
    image_path = Path(image) if os.path.isabs(image) else path.parent / image
    if not image_path.is_file():
        raise MapFileError(f"{path}: image {image!r}: no such file ({image_path})")
    resolution = _number(doc, "resolution", path)
    if not resolution > 0:
        raise MapFileError(f"{path}: resolution must be > 0, got {resolution}")
    origin = doc.get("origin")
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin):
        raise MapFileError(f"{path}: origin must be [x, y, yaw], got {origin!r}")
    if not all(math.isfinite(v) for v in origin):
        raise MapFileError(f"{path}: origin must be three finite numbers [x, y, yaw], got "
                           f"{list(origin)}")
    occupied = _number(doc, "occupied_thresh", path)
    free = _number(doc, "free_thresh", path)
    _check_thresholds(occupied, free, str(path))
    mode = doc.get("mode", "trinary")
    if mode not in _MODES:
        raise MapFileError(f"{path}: mode {mode!r} is not one of {', '.join(_MODES)}")
    if "negate" not in doc:
        raise MapFileError(f"{path}: missing key 'negate'")
    negate = doc["negate"]
    if negate not in (0, 1):  # also True / False
        raise MapFileError(f"{path}: negate must be 0 or 1, got {negate!r}")
    channels, alpha = read_image(image_path)
    h, w = channels.shape[:2]
    for key, size in (("width", w), ("height", h)):
        if key in doc and doc[key] != size:
            raise MapFileError(f"{path}: {key} {doc[key]!r} does not match the image "
                               f"{image_path.name} ({w} x {h} pixels)")
    data = _decode(channels, alpha, mode, bool(negate), occupied, free)
    geometry = GridGeometry(w, h, resolution, float(origin[0]), float(origin[1]), frame_id)
    return OccupancyGrid(geometry, np.ascontiguousarray(data[::-1]))


def _decode(channels: NDArray[np.float64], alpha: NDArray[np.float64] | None, mode: str,
            negate: bool, occupied: float, free: float) -> NDArray[np.int8]:
    """Occupancy values of image rows (top row first), by map_server's rules."""
    if mode == "trinary" and alpha is not None:
        channels = np.concatenate([channels, alpha[..., None]], axis=-1)
    nc = channels.shape[-1]
    if nc == 1:
        shade = channels[..., 0]
    else:
        shade = channels.sum(axis=-1) / nc
    occ = shade if negate else 1.0 - shade
    out = np.full(shade.shape, -1, np.int8)
    if mode == "raw":
        pct = np.round(shade * 255.0)
        ok = (pct >= 0) & (pct <= 100)
        out[ok] = pct[ok].astype(np.int8)
        return out
    out[occ < free] = 0
    out[occ > occupied] = 100
    if mode == "scale":
        mid = (occ >= free) & (occ <= occupied)
        out[mid] = np.rint((occ[mid] - free) / (occupied - free) * 100.0).astype(np.int8)
        if alpha is not None:
            out[alpha < 1.0] = -1
    return out


def save_map(grid: OccupancyGrid, yaml_path: str | Path, *, mode: str = "trinary",
             image_format: str = "pgm", occupied_thresh: float = 0.65,
             free_thresh: float = 0.25) -> Path:
    """Write ``grid`` as map_saver does (image beside the YAML, both atomically, the YAML
    renamed into place last); returns the image path."""
    path = Path(yaml_path)
    if mode not in _MODES:
        raise MapFileError(f"{path}: mode {mode!r} is not one of {', '.join(_MODES)}")
    fmt = image_format.lower()
    if fmt not in ("pgm", "png", "bmp"):
        raise MapFileError(f"{path}: image_format {image_format!r} is not pgm, png or bmp")
    _check_thresholds(occupied_thresh, free_thresh, str(path))
    yaml_free = free_thresh
    if mode == "trinary":
        yaml_free = min(free_thresh, _TRINARY_FREE_MAX)
        if occupied_thresh < 50.0 / 255.0 or yaml_free <= 1.0 / 255.0:
            raise MapFileError(f"{path}: trinary maps need free_thresh > 0.004 and "
                               f"occupied_thresh >= 0.197 to read back as written")
    c = grid.data[::-1].astype(np.int16)  # top row = max y
    unknown = (c < 0) | (c > 100)
    alpha: NDArray[np.uint8] | None = None
    if mode == "trinary":
        f_int, o_int = round(free_thresh * 100.0), round(occupied_thresh * 100.0)
        gray = np.full(c.shape, 205, np.uint8)
        gray[~unknown & (c <= f_int)] = 254
        gray[~unknown & (c >= o_int) & (c > f_int)] = 0
    elif mode == "scale":
        gray = np.rint((100 - np.clip(c, 0, 100)) * 2.55).astype(np.uint8)
        gray[unknown] = 128
        if fmt != "pgm":
            alpha = np.where(unknown, 0, 255).astype(np.uint8)
    else:
        gray = np.where(unknown, 255, np.clip(c, 0, 100)).astype(np.uint8)
    g = grid.geometry
    image_path = path.with_suffix(f".{fmt}")
    meta = (f"image: {image_path.name}\nmode: {mode}\nresolution: {g.resolution_m!r}\n"
            f"origin: [{g.origin_x_m!r}, {g.origin_y_m!r}, 0.0]\nnegate: 0\n"
            f"occupied_thresh: {occupied_thresh!r}\nfree_thresh: {yaml_free!r}\n")
    # Both files are written to temporaries first; then the old YAML goes, the image is
    # renamed into place, and the YAML that names it comes last. A kill at any point leaves
    # the old pair, no YAML, or the new pair: never a YAML beside a missing, older or newer
    # image.
    # (The contexts exit in reverse order: the image is renamed first, the YAML last.)
    with atomic_path(path) as tmp_yaml, atomic_path(image_path) as tmp_image:
        _write_image(tmp_image, fmt, gray, alpha)
        tmp_yaml.write_text(meta, encoding="utf-8")
        path.unlink(missing_ok=True)
    return image_path
