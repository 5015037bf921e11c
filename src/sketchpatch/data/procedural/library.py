"""Stroke library: a grid of jittered cells, one shape per cell (the plain domain of the
built-in styles and of unpaired styles).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from sketchpatch.data.procedural.glyphs import DEFAULT_GLYPH_TEXT, glyph_sheet
from sketchpatch.data.procedural.render import Polyline, render_lines

# Shape generators draw inside the unit disk; ``gap`` is the smallest allowed distance between
# the centre lines of parallel parts of one shape, in unit-disk radii.


def line(a: tuple[float, float], b: tuple[float, float], n: int = 2) -> Polyline:
    return np.linspace(a, b, n)


def arc(
    cy: float, cx: float, ry: float, rx: float, t0: float, t1: float, step: float = 0.025
) -> Polyline:
    """Elliptical arc from angle ``t0`` to ``t1`` with chords about ``step`` long."""
    n = max(8, int(math.ceil(abs(t1 - t0) * max(ry, rx) / step)))
    t = np.linspace(t0, t1, n)
    return np.stack([cy + ry * np.sin(t), cx + rx * np.cos(t)], axis=1)


def _shape_lines(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """1 to 3 parallel lines."""
    spacing = max(gap, rng.uniform(0.45, 0.7))
    k = min(int(rng.integers(1, 4)), 1 + int(1.6 // spacing))
    offs = (np.arange(k) - (k - 1) / 2) * spacing
    return [line((o, -math.sqrt(1 - o * o)), (o, math.sqrt(1 - o * o))) for o in offs]


def _shape_cross(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """Two crossing lines (an X junction) at 35..90 degrees."""
    ang = rng.uniform(math.radians(35), math.radians(90))
    d = (math.sin(ang), math.cos(ang))
    return [line((0, -1), (0, 1)), line((-d[0], -d[1]), (d[0], d[1]))]


def _shape_tee(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A T junction, sometimes with a slanted stem."""
    x = rng.uniform(-0.2, 0.2)
    slant = rng.uniform(-0.2, 0.2)
    return [line((-0.6, -0.8), (-0.6, 0.8)), line((-0.6, x), (0.9, x + slant))]


def _shape_hash(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A '#' (four X junctions) or a '+'."""
    o = max(gap / 2, 0.35)
    if rng.random() < 0.4 or o > 0.6:
        return [line((0, -1), (0, 1)), line((-1, 0), (1, 0))]
    h = math.sqrt(1 - o * o)
    return [line((o, -h), (o, h)), line((-o, -h), (-o, h)),
            line((-h, o), (h, o)), line((-h, -o), (h, -o))]  # fmt: skip


def _shape_corner(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """An open polyline with 1 to 3 corners of 50..130 degrees."""
    n = int(rng.integers(2, 5))
    pts = [np.zeros(2)]
    heading = rng.uniform(0, 2 * math.pi)
    for _ in range(n):
        length = rng.uniform(0.9, 1.4)
        pts.append(pts[-1] + length * np.array([math.sin(heading), math.cos(heading)]))
        heading += rng.choice([-1, 1]) * rng.uniform(math.radians(50), math.radians(130))
    p = np.array(pts)
    p -= (p.max(0) + p.min(0)) / 2
    return [p / np.hypot(p[:, 0], p[:, 1]).max()]


def _shape_zigzag(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A zigzag polyline with 2 to 5 teeth, legs at least ``gap`` apart."""
    teeth = max(2, min(int(rng.integers(2, 6)), int(1.8 / max(gap, 1e-6))))
    x = np.linspace(-0.9, 0.9, teeth + 1)
    amp = rng.uniform(0.25, 0.4)
    y = amp * np.where(np.arange(teeth + 1) % 2 == 0, -1.0, 1.0)
    return [np.stack([y, x], axis=1)]


def _shape_arc(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A circular or elliptical arc spanning 100..300 degrees."""
    t0 = rng.uniform(0, 2 * math.pi)
    t1 = t0 + math.radians(rng.uniform(100, 300))
    return [arc(0, 0, rng.uniform(0.6, 1.0), 1.0, t0, t1)]


def _shape_circle(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A circle or ellipse, with a concentric inner one when there is room."""
    squash = rng.uniform(0.65, 1.0)
    out = [arc(0, 0, squash, 1.0, 0, 2 * math.pi)]
    if squash - gap > 0.3 and rng.random() < 0.5:
        out.append(arc(0, 0, squash - gap, 1.0 - gap, 0, 2 * math.pi))
    return out


def _shape_spiral(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """An Archimedean spiral of 1 to 2.5 turns, turns ``gap`` apart at least."""
    r0 = 0.15
    turns = max(1.0, min(rng.uniform(1.2, 2.5), (1 - r0) / max(gap, 1e-6)))
    t = np.linspace(0, turns * 2 * math.pi, int(turns * 90))
    r = r0 + (1 - r0) * t / t[-1]
    return [np.stack([r * np.sin(t), r * np.cos(t)], axis=1)]


def _shape_wave(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """One or two parallel sine waves of 1 to 2 periods."""
    periods = rng.uniform(1.0, 2.0)
    amp = rng.uniform(0.15, 0.3)
    phase = rng.uniform(0, 2 * math.pi)
    x = np.linspace(-0.85, 0.85, 120)
    y = amp * np.sin(math.pi * periods * x / 0.85 + phase)
    offs = [0.0]
    if rng.random() < 0.5 and gap / 2 + amp <= 0.5:
        offs = [-gap / 2 - 0.02, gap / 2 + 0.02]
    return [np.stack([y + o, x], axis=1) for o in offs]


def _shape_polygon(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A closed triangle, square, pentagon or five-pointed star."""
    kind = int(rng.integers(0, 4))
    if kind == 3:
        t = np.arange(11) * math.pi / 5 - math.pi / 2
        r = np.where(np.arange(11) % 2 == 0, 1.0, 0.5)
    else:
        n = (3, 4, 5)[kind]
        t = np.arange(n + 1) * 2 * math.pi / n - math.pi / 2
        r = np.ones(n + 1)
    return [np.stack([r * np.sin(t), r * np.cos(t)], axis=1)]


_SHAPES: tuple[Callable[[np.random.Generator, float], list[Polyline]], ...] = (
    _shape_lines,
    _shape_cross,
    _shape_tee,
    _shape_hash,
    _shape_corner,
    _shape_zigzag,
    _shape_arc,
    _shape_circle,
    _shape_spiral,
    _shape_wave,
    _shape_polygon,
)

# Centre lines of distinct strokes stay this many stroke widths apart, so that the widest
# style (``hatched``, 3 w) still leaves paper between them.
_MIN_CENTRE_GAP = 4.0


def _library_lines(
    height: int, width: int, stroke_width: float, rng: np.random.Generator, n_shapes: int | None
) -> list[Polyline]:
    """Polylines of a stroke library filling an ``height x width`` canvas.

    The canvas is a grid of cells about ``15 * stroke_width`` px; some 2 x 2 blocks of cells are
    merged so that shapes come in two scales. Shape kinds are dealt from shuffled decks, so
    every kind appears about equally often.
    """
    w = stroke_width
    cell = max(15.0 * w, 40.0)
    rows = max(1, int(round(height / cell)))
    cols = max(1, int(round(width / cell)))
    ch, cw = height / rows, width / cols
    free = np.ones((rows, cols), bool)
    blocks = []  # (row, col, span)
    if rows > 1 and cols > 1:  # a few big blocks first (some tries fail on overlap)
        for _ in range(max(1, rows * cols // 8)):
            r, c = int(rng.integers(rows - 1)), int(rng.integers(cols - 1))
            if free[r : r + 2, c : c + 2].all():
                free[r : r + 2, c : c + 2] = False
                blocks.append((r, c, 2))
    blocks += [(int(r), int(c), 1) for r, c in zip(*np.nonzero(free), strict=True)]
    blocks.sort()
    if n_shapes is not None and n_shapes < len(blocks):
        keep = np.sort(rng.choice(len(blocks), size=n_shapes, replace=False))
        blocks = [blocks[i] for i in keep]
    deck: list[int] = []
    lines: list[Polyline] = []
    for r, c, span in blocks:
        # shapes of neighbouring blocks keep their centre lines _MIN_CENTRE_GAP widths apart
        room = span * min(ch, cw) / 2 - _MIN_CENTRE_GAP * w / 2
        radius = max(room * rng.uniform(0.8, 1.0), w)
        slack = room - radius
        cy = (r + span / 2) * ch + rng.uniform(-slack, slack)
        cx = (c + span / 2) * cw + rng.uniform(-slack, slack)
        if not deck:
            deck = [int(k) for k in rng.permutation(len(_SHAPES))]
        make = _SHAPES[deck.pop()]
        ang = rng.uniform(0, 2 * math.pi)
        rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        for p in make(rng, _MIN_CENTRE_GAP * w / radius):
            lines.append(np.asarray(p, float) @ rot.T * radius + (cy, cx))
    return lines


def stroke_library(
    size: int = 512, stroke_width: float = 6, seed: int = 0, n_shapes: int | None = None
) -> np.ndarray:
    """Plain stroke-library exemplar: a varied mix of antialiased strokes of one width.

    The canvas is split into a grid of cells about ``15 * stroke_width`` px wide, some merged
    into 2 x 2 blocks; each block gets one jittered, randomly rotated shape: parallel lines,
    X / T / '#' / '+' junctions, polylines with corners, zigzags, arcs, circles and ellipses
    (some concentric), spirals, sine waves, polygons and stars. Centre lines of distinct
    strokes (within a shape or across blocks) stay at least 4 stroke widths apart, so shapes
    never merge into blobs.

    Args:
        size: width and height in px.
        stroke_width: stroke width in px.
        seed: random seed; the same seed gives the same image.
        n_shapes: number of shapes (at most one per block); all blocks by default.

    Returns:
        ``(1, size, size)`` float32 ink in [0, 1], ink = 1.
    """
    rng = np.random.default_rng(seed)
    lines = _library_lines(size, size, stroke_width, rng, n_shapes)
    return render_lines((size, size), lines, stroke_width)[None]


def plain_exemplar(size: int = 512, stroke_width: float = 6, seed: int = 0) -> np.ndarray:
    """Plain exemplar: a stroke library above a row of monoline glyphs (Pillow's font).

    Args:
        size: width and height in px.
        stroke_width: stroke (and glyph) width in px.
        seed: random seed of the stroke library.

    Returns:
        ``(1, size, size)`` float32 ink in [0, 1], ink = 1.
    """
    glyphs = glyph_sheet(DEFAULT_GLYPH_TEXT, width=size, stroke_width=stroke_width)[0]
    if glyphs.shape[0] > size // 3:  # a small canvas: strokes only
        return stroke_library(size, stroke_width, seed)
    rng = np.random.default_rng(seed)
    top = size - glyphs.shape[0]
    lines = _library_lines(top, size, stroke_width, rng, None)
    out = np.zeros((size, size), np.float32)
    out[:top] = render_lines((top, size), lines, stroke_width)
    out[top:] = glyphs
    return out[None]
