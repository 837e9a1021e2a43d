"""Shrink a run picture to a thumbnail (Pillow, ``ackernav[viz]``)."""

from __future__ import annotations

import io
from pathlib import Path

__all__ = ["THUMB_WIDTH_PX", "thumbnail_png"]

#: Thumbnail width; the height keeps the picture's aspect.
THUMB_WIDTH_PX = 340


def thumbnail_png(path: Path) -> bytes:
    """``path`` (a PNG) at most ``THUMB_WIDTH_PX`` wide, as PNG bytes."""
    from PIL import Image

    with Image.open(path) as im:
        im.thumbnail((THUMB_WIDTH_PX, THUMB_WIDTH_PX * 4))
        buf = io.BytesIO()
        im.convert("RGB").save(buf, format="PNG", optimize=True)
    return buf.getvalue()
