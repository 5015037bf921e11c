"""Contact sheets: ink images laid out in labelled rows, black on white, saved as PNG."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from sketchpatch.imaging.ink import to_paper


def _thumbnail(ink: np.ndarray, cell: int) -> Image.Image:
    """Ink ``(C, H, W)`` -> black-on-white RGB picture fitting a ``cell x cell`` box."""
    paper = to_paper(np.clip(ink, 0.0, 1.0).astype(np.float32))
    picture = Image.fromarray(paper).convert("RGB")
    scale = min(cell / picture.width, cell / picture.height)
    size = (max(1, round(picture.width * scale)), max(1, round(picture.height * scale)))
    resample = Image.Resampling.LANCZOS if scale < 1 else Image.Resampling.NEAREST
    return picture.resize(size, resample)


def contact_sheet(
    rows: Sequence[Sequence[np.ndarray | None]],
    labels: Sequence[str],
    path: str | Path,
    columns: Sequence[str] | None = None,
    cell: int = 256,
    font_size: int = 14,
) -> np.ndarray:
    """Lay images out in labelled rows, black on white, and save the sheet as PNG (one grey
    channel when every pixel is grey, as ink sheets are).

    Args:
        rows: per row, ink images ``(C, H, W)`` in [0, 1] (ink = 1), or None for an empty
            cell; each is scaled to fit a ``cell x cell`` box.
        labels: one label per row, written above it.
        path: the PNG file to write.
        columns: optional column headers.
        cell: box size in px.
        font_size: size of Pillow's default font.

    Returns:
        The sheet as an ``(H, W, 3)`` uint8 RGB array (paper white).
    """
    if len(labels) != len(rows):
        raise ValueError(f"{len(rows)} rows but {len(labels)} labels")
    font = ImageFont.load_default(size=font_size)
    gap, text_h = 8, font_size + 6
    ncol = max([len(r) for r in rows] + [len(columns or [])] + [1])
    header_h = text_h if columns else 0
    width = gap + ncol * (cell + gap)
    height = gap + header_h + len(rows) * (text_h + cell + gap)
    sheet = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(sheet)
    for c, name in enumerate(columns or []):
        draw.text((gap + c * (cell + gap), gap), name, fill="black", font=font)
    for r, (row, label) in enumerate(zip(rows, labels, strict=True)):
        top = gap + header_h + r * (text_h + cell + gap)
        draw.text((gap, top), label, fill="black", font=font)
        for c, image in enumerate(row):
            x0, y0 = gap + c * (cell + gap), top + text_h
            draw.rectangle((x0 - 1, y0 - 1, x0 + cell, y0 + cell), outline=(190, 190, 190))
            if image is None:
                continue
            thumb = _thumbnail(image, cell)
            sheet.paste(thumb, (x0 + (cell - thumb.width) // 2, y0 + (cell - thumb.height) // 2))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pixels = np.asarray(sheet)
    grey = (pixels[..., :1] == pixels).all()  # black-on-white ink: one channel holds it all
    (sheet.convert("L") if grey else sheet).save(path, format="PNG", optimize=True)
    return pixels
