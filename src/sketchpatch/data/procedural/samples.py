"""Bundled demo / test sketches drawn from polylines (no files)."""

from __future__ import annotations

import math

import numpy as np

from sketchpatch.data.procedural.glyphs import glyph_sheet
from sketchpatch.data.procedural.library import arc, line
from sketchpatch.data.procedural.render import Polyline, render_lines


def _ellipse(cy: float, cx: float, ry: float, rx: float) -> Polyline:
    return arc(cy, cx, ry, rx, 0.0, 2 * math.pi, step=1.5)


def _flower(s: float) -> tuple[tuple[int, int], list[Polyline]]:
    """Six lens-shaped petals around a disc, a wavy stem and two leaves."""
    cy, cx, rc = 0.36 * s, 0.5 * s, 0.07 * s
    lines = [_ellipse(cy, cx, rc, rc)]
    t = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 90)
    along = rc + 0.2 * s * np.cos(t)
    across = 0.063 * s * np.sin(2 * t)
    for k in range(6):
        a = k * math.pi / 3 + math.pi / 6
        ys = cy + along * math.sin(a) + across * math.cos(a)
        xs = cx + along * math.cos(a) - across * math.sin(a)
        lines.append(np.stack([ys, xs], axis=1))
    t = np.linspace(0, 1, 80)
    y0 = cy + rc + 0.2 * s
    stem = np.stack([y0 + t * (0.93 * s - y0), cx + 0.04 * s * np.sin(t * math.pi * 1.5)], 1)
    lines.append(stem)
    for side, at in ((-1, 0.35), (1, 0.6)):
        base = stem[int(at * 79)]
        tip = base + np.array([-0.08 * s, side * 0.18 * s])
        t = np.linspace(0, 1, 40)[:, None]
        mid = base + (tip - base) * t
        normal = np.array([-(tip - base)[1], (tip - base)[0]]) / np.hypot(*(tip - base))
        bulge = 0.045 * s * np.sin(math.pi * t)
        lines += [mid + bulge * normal, mid - bulge * normal]
    return (int(s), int(s)), lines


def _house(s: float) -> tuple[tuple[int, int], list[Polyline]]:
    """Walls, roof, chimney, a door with a knob, two cross windows, the sun and the ground."""
    h, w = s, 1.2 * s
    ground, top, left, right = 0.9 * h, 0.46 * h, 0.2 * w, 0.8 * w
    apex = (0.14 * h, 0.5 * w)

    def roof_y(x: float) -> float:
        return apex[0] + (top - apex[0]) * abs(x - apex[1]) / (apex[1] - 0.12 * w)

    door = [(ground, 0.44 * w), (0.64 * h, 0.44 * w), (0.64 * h, 0.56 * w), (ground, 0.56 * w)]
    chimney = [(roof_y(0.67 * w), 0.67 * w), (0.2 * h, 0.67 * w), (0.2 * h, 0.74 * w),
               (roof_y(0.74 * w), 0.74 * w)]  # fmt: skip
    lines = [
        line((ground, 0.04 * w), (ground, 0.96 * w)),
        np.array([(ground, left), (top, left), (top, right), (ground, right)]),
        np.array([(top, 0.12 * w), apex, (top, 0.88 * w)]),
        np.array(door),
        np.array([(0.77 * h, 0.535 * w)]),  # door knob
        np.array(chimney),
        _ellipse(0.16 * h, 0.14 * w, 0.07 * h, 0.07 * h),  # the sun
    ]
    for x0 in (0.26 * w, 0.63 * w):
        x1, y0, y1 = x0 + 0.11 * w, 0.55 * h, 0.73 * h
        lines += [
            np.array([(y0, x0), (y0, x1), (y1, x1), (y1, x0), (y0, x0)]),
            line((y0, (x0 + x1) / 2), (y1, (x0 + x1) / 2)),
            line(((y0 + y1) / 2, x0), ((y0 + y1) / 2, x1)),
        ]
    return (int(h), int(w)), lines


def _spiral(s: float) -> tuple[tuple[int, int], list[Polyline]]:
    """An Archimedean spiral of 3.5 turns."""
    t = np.linspace(0, 3.5 * 2 * math.pi, 900)
    r = 0.03 * s + (0.44 * s) * t / t[-1]
    return (int(s), int(s)), [np.stack([0.5 * s + r * np.sin(t), 0.5 * s + r * np.cos(t)], 1)]


def _wave(s: float) -> tuple[tuple[int, int], list[Polyline]]:
    """Three separate sine curves of different amplitude and frequency (a wide image)."""
    h, w = 0.8 * s, 1.5 * s
    x = np.linspace(0.05 * w, 0.95 * w, 400)
    lines = []
    for k, (amp, periods) in enumerate(((0.08, 2.0), (0.1, 3.0), (0.06, 4.5))):
        y = (0.22 + 0.28 * k) * h + amp * h * np.sin(2 * math.pi * periods * (x - x[0]) / w)
        lines.append(np.stack([y, x], axis=1))
    return (int(h), int(w)), lines


def _cat(s: float) -> tuple[tuple[int, int], list[Polyline]]:
    """A cat face: head, pointed ears, eyes, nose, mouth and whiskers crossing the head."""
    cy, cx, ry, rx = 0.56 * s, 0.5 * s, 0.3 * s, 0.34 * s
    brow = cy - 0.98 * ry
    # the head is open at the top, between the ears
    head = arc(cy, cx, ry, rx, math.radians(-60), math.radians(240), step=1.5)
    nose = [(0.6 * s, 0.47 * s), (0.6 * s, 0.53 * s), (0.64 * s, 0.5 * s), (0.6 * s, 0.47 * s)]
    lines = [
        head,
        np.array([head[0], (0.14 * s, 0.74 * s), (brow, 0.6 * s)]),
        np.array([head[-1], (0.14 * s, 0.26 * s), (brow, 0.4 * s)]),
        line((brow, 0.4 * s), (brow, 0.6 * s)),
        _ellipse(0.5 * s, 0.38 * s, 0.045 * s, 0.035 * s),
        _ellipse(0.5 * s, 0.62 * s, 0.045 * s, 0.035 * s),
        np.array(nose),
        arc(0.66 * s, 0.455 * s, 0.045 * s, 0.045 * s, 0.0, math.pi, step=1.5),
        arc(0.66 * s, 0.545 * s, 0.045 * s, 0.045 * s, 0.0, math.pi, step=1.5),
    ]
    for side in (-1, 1):
        for k in range(3):
            y0 = 0.62 * s + k * 0.04 * s
            tip = (y0 + (k - 1) * 0.05 * s, cx + side * 0.44 * s)
            lines.append(line((y0, cx + side * 0.12 * s), tip))
    return (int(s), int(s)), lines


def sample_sketches(size: int = 384, stroke_width: float = 6) -> dict[str, np.ndarray]:
    """Bundled plain demo / test sketches drawn in code.

    ``flower`` (petals, stem, leaves), ``house`` (corners, door, windows with crosses,
    chimney, sun: several components), ``spiral``, ``wave`` (three sine curves), ``cat``
    (head, ears, eyes, nose, mouth, whiskers crossing the head) and ``word`` (text in Pillow's
    bundled font). With the default ``size`` every side is between 300 and 600 px and some are
    not square.

    Args:
        size: nominal size in px; every sketch scales with it.
        stroke_width: stroke width in px.

    Returns:
        Name -> ``(1, H, W)`` float32 ink in [0, 1], ink = 1.
    """
    s = float(size)
    out = {}
    makers = {"flower": _flower, "house": _house, "spiral": _spiral, "wave": _wave, "cat": _cat}
    for name, make in makers.items():
        shape, lines = make(s)
        out[name] = render_lines(shape, lines, stroke_width)[None]
    out["word"] = glyph_sheet(
        "sketch\nPATCH", width=int(1.2 * s), stroke_width=stroke_width, height=int(0.8 * s)
    )
    return out
