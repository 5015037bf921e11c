"""Monoline glyphs from the FreeType font Pillow ships: centre lines traced and redrawn as
strokes of the requested width.
"""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from sketchpatch.data.procedural.centerline import centreline
from sketchpatch.data.procedural.positions import resample
from sketchpatch.data.procedural.render import Polyline, render_lines

DEFAULT_GLYPH_TEXT = "Sketch 2020"


_FONT_STEM_RATIO = 0.085  # stem width / font size of Pillow's bundled font (measured)
_TRACE_FONT_SIZE = 112  # glyphs are traced at least at this size (stems of ~9.5 px)


def _row_width(text: str, font_size: int, tracking: float) -> float:
    """Advance width in px of one line of text set with ``tracking`` px between letters."""
    font = ImageFont.load_default(font_size)
    return sum(font.getlength(ch) for ch in text) + tracking * max(len(text) - 1, 0)


def _glyph_centrelines(
    rows: list[str], font_size: int, tracking: float
) -> tuple[list[Polyline], float, float]:
    """Centre lines of text rows, traced from the font and scaled to ``font_size``.

    Letters are set one by one with ``tracking`` extra px between them (at ``font_size``), rows
    are centred, 1.3 font sizes apart.

    Returns:
        ``(polylines, block width, block height)``; the polylines' ink box starts at (0, 0).
    """
    big = max(font_size, _TRACE_FONT_SIZE)
    k = big / font_size
    font = ImageFont.load_default(big)
    widths = [_row_width(r, big, tracking * k) for r in rows]
    pitch = 1.3 * big
    pad = big // 2
    canvas = Image.new("L", (int(max(widths)) + 2 * pad, int(pitch * len(rows)) + 2 * pad), 0)
    draw = ImageDraw.Draw(canvas)
    for i, row in enumerate(rows):
        x = pad + (max(widths) - widths[i]) / 2
        for ch in row:
            draw.text((x, pad + i * pitch), ch, font=font, fill=255)
            x += font.getlength(ch) + tracking * k
    bold = np.asarray(canvas, np.float32) / 255.0
    cl = centreline(bold, _FONT_STEM_RATIO * big)
    lines = resample(cl, 1.5)
    pts = np.concatenate(lines)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return [(p - lo) / k for p in lines], (hi[1] - lo[1]) / k, (hi[0] - lo[0]) / k


def glyph_sheet(
    text: str = DEFAULT_GLYPH_TEXT,
    width: int = 512,
    stroke_width: float = 6,
    height: int | None = None,
) -> np.ndarray:
    """Plain glyph exemplar: lines of monoline text with strokes ``stroke_width`` wide.

    The text is set in Pillow's bundled font (``ImageFont.load_default``) with ``2 *
    stroke_width`` px of extra space between letters, as large as the image allows (at most
    ``20 * stroke_width`` px); its centre lines are traced (skeleton, spurs pruned, smoothed)
    and redrawn as round-capped strokes of ``stroke_width``, so glyphs share the stroke
    vocabulary of :func:`stroke_library`.

    Args:
        text: the text; ``\\n`` separates lines.
        width: image width in px.
        stroke_width: stroke width in px.
        height: image height; by default just enough for the lines.

    Returns:
        ``(1, height, width)`` float32 ink in [0, 1], ink = 1, text centred.

    Raises:
        ValueError: for text with nothing to draw.
    """
    rows = [r for r in text.split("\n") if r.strip()]
    if not rows:
        raise ValueError("glyph_sheet needs some text")
    margin = 2.0 * stroke_width
    tracking = 2.0 * stroke_width
    ref = 100
    longest = max(rows, key=lambda r: _row_width(r, ref, 0.0))
    room = width - 2 * margin - stroke_width - tracking * (len(longest) - 1)
    size = min(ref * room / max(_row_width(longest, ref, 0.0), 1.0), 20 * stroke_width)
    if height is not None:  # rows are 1.3 font sizes apart; glyphs about 0.95 tall
        size = min(size, (height - 2 * margin - stroke_width) / (1.3 * len(rows) - 0.35))
    lines, block_w, block_h = _glyph_centrelines(rows, max(int(size), 12), tracking)
    out_h = int(math.ceil(block_h + 2 * margin + stroke_width)) if height is None else height
    shift = np.array([(out_h - block_h) / 2, (width - block_w) / 2])
    return render_lines((int(out_h), width), [p + shift for p in lines], stroke_width)[None]
