"""Built-in paired styles computed from plain line drawings (no files, no downloads).

A *plain* drawing is a ``(1, H, W)`` ``float32`` ink image in [0, 1] (ink = 1, paper = 0) of
antialiased strokes of one width. :func:`apply_style` turns any such drawing into a decorated
version by a deterministic geometric construction on its centre line, so that

* :func:`paired_exemplar` yields an aligned (styled, plain) exemplar pair, and
* the ground truth of any test sketch is ``apply_style(sketch, style)``.

Everything is rendered analytically: shapes are unions of capsules (segments with a radius)
whose exact distance to each pixel centre is mapped to ink by a one-pixel ramp, which gives
crisp, antialiased edges without supersampling. Glyphs come from the FreeType font Pillow
ships: their centre lines are traced and redrawn as strokes of the requested width.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from scipy import ndimage as ndi
from skimage.morphology import skeletonize

from sketchpatch.strokes import estimate_stroke_width

STYLE_NAMES = ("hatched", "beads", "double", "barbed")

DEFAULT_GLYPH_TEXT = "Sketch 2020"

Polyline = np.ndarray  # (N, 2) float array of (y, x) pixel-centre coordinates


# --------------------------------------------------------------------------------------------
# Analytic rasterisation of capsules
# --------------------------------------------------------------------------------------------


def _split_segments(
    p0: np.ndarray, p1: np.ndarray, max_len: float
) -> tuple[np.ndarray, np.ndarray]:
    """Cut segments ``p0[i] -> p1[i]`` (``(N, 2)``) into pieces no longer than ``max_len``."""
    length = np.hypot(*(p1 - p0).T)
    pieces = np.maximum(np.ceil(length / max_len), 1).astype(np.int64)
    idx = np.repeat(np.arange(len(p0)), pieces)
    k = np.arange(int(pieces.sum())) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    n = pieces[idx][:, None]
    delta = (p1 - p0)[idx]
    return p0[idx] + delta * (k[:, None] / n), p0[idx] + delta * ((k[:, None] + 1) / n)


def _distance_field(
    shape: tuple[int, int], p0: np.ndarray, p1: np.ndarray, reach: float
) -> np.ndarray:
    """Exact distance from every pixel centre to the nearest of the segments ``p0 -> p1``.

    Args:
        shape: ``(H, W)`` of the output.
        p0, p1: ``(N, 2)`` segment end points as ``(y, x)``; equal ends give discs.
        reach: distances are only computed up to this value.

    Returns:
        ``(H, W)`` float32 distances in px; ``inf`` farther than ``reach`` from every segment.
    """
    field = np.full(shape, np.inf, dtype=np.float32)
    if len(p0) == 0:
        return field
    max_len = max(2.0, reach)
    a, b = _split_segments(np.asarray(p0, float), np.asarray(p1, float), max_len)
    lo = np.floor(np.minimum(a, b) - reach).astype(np.int64)
    k = int(math.ceil(max_len + 2 * reach)) + 2
    off = np.arange(k)
    height, width = shape
    chunk = max(1, 1_500_000 // (k * k))
    for s in range(0, len(a), chunk):
        aa, bb, ll = a[s : s + chunk], b[s : s + chunk], lo[s : s + chunk]
        ys = ll[:, 0, None, None] + off[None, :, None]
        xs = ll[:, 1, None, None] + off[None, None, :]
        dy = (bb[:, 0] - aa[:, 0])[:, None, None]
        dx = (bb[:, 1] - aa[:, 1])[:, None, None]
        py = ys - aa[:, 0, None, None]
        px = xs - aa[:, 1, None, None]
        dd = np.maximum(dy * dy + dx * dx, 1e-12)
        t = np.clip((py * dy + px * dx) / dd, 0.0, 1.0)
        dist = np.hypot(py - t * dy, px - t * dx)
        ys, xs = np.broadcast_arrays(ys, xs)
        ok = (ys >= 0) & (ys < height) & (xs >= 0) & (xs < width) & (dist < reach)
        np.minimum.at(field, (ys[ok], xs[ok]), dist[ok].astype(np.float32))
    return field


def _ramp(dist: np.ndarray, radius: float) -> np.ndarray:
    """Antialiased coverage of a shape ``radius`` px around a distance field (1 px ramp)."""
    return np.clip(radius + 0.5 - dist, 0.0, 1.0).astype(np.float32)


def _band(dist: np.ndarray, level: float, half_width: float) -> np.ndarray:
    """Antialiased thin line along the ``level`` set of a distance field."""
    return _ramp(np.abs(dist - level), half_width)


def _polyline_segments(lines: list[Polyline]) -> tuple[np.ndarray, np.ndarray]:
    """Concatenate polylines into segment arrays; a one-point polyline is a dot."""
    p0, p1 = [], []
    for pts in lines:
        pts = np.asarray(pts, float).reshape(-1, 2)
        if len(pts) == 1:
            p0.append(pts)
            p1.append(pts)
        elif len(pts) > 1:
            p0.append(pts[:-1])
            p1.append(pts[1:])
    if not p0:
        return np.zeros((0, 2)), np.zeros((0, 2))
    return np.concatenate(p0), np.concatenate(p1)


def _render_lines(shape: tuple[int, int], lines: list[Polyline], width: float) -> np.ndarray:
    """``(H, W)`` ink of round-capped, round-jointed polylines of stroke ``width``."""
    p0, p1 = _polyline_segments(lines)
    return _ramp(_distance_field(shape, p0, p1, width / 2 + 1.0), width / 2)


# --------------------------------------------------------------------------------------------
# Monoline glyphs from Pillow's bundled font
# --------------------------------------------------------------------------------------------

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
    cl = _centreline(bold, _FONT_STEM_RATIO * big)
    lines = _resample(cl, 1.5)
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
    return _render_lines((int(out_h), width), [p + shift for p in lines], stroke_width)[None]


# --------------------------------------------------------------------------------------------
# Stroke library: a grid of jittered cells, one shape per cell
# --------------------------------------------------------------------------------------------
# Shape generators draw inside the unit disk; ``gap`` is the smallest allowed distance between
# the centre lines of parallel parts of one shape, in unit-disk radii.


def _line(a: tuple[float, float], b: tuple[float, float], n: int = 2) -> Polyline:
    return np.linspace(a, b, n)


def _arc(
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
    return [_line((o, -math.sqrt(1 - o * o)), (o, math.sqrt(1 - o * o))) for o in offs]


def _shape_cross(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """Two crossing lines (an X junction) at 35..90 degrees."""
    ang = rng.uniform(math.radians(35), math.radians(90))
    d = (math.sin(ang), math.cos(ang))
    return [_line((0, -1), (0, 1)), _line((-d[0], -d[1]), (d[0], d[1]))]


def _shape_tee(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A T junction, sometimes with a slanted stem."""
    x = rng.uniform(-0.2, 0.2)
    slant = rng.uniform(-0.2, 0.2)
    return [_line((-0.6, -0.8), (-0.6, 0.8)), _line((-0.6, x), (0.9, x + slant))]


def _shape_hash(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A '#' (four X junctions) or a '+'."""
    o = max(gap / 2, 0.35)
    if rng.random() < 0.4 or o > 0.6:
        return [_line((0, -1), (0, 1)), _line((-1, 0), (1, 0))]
    h = math.sqrt(1 - o * o)
    return [_line((o, -h), (o, h)), _line((-o, -h), (-o, h)),
            _line((-h, o), (h, o)), _line((-h, -o), (h, -o))]  # fmt: skip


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
    return [_arc(0, 0, rng.uniform(0.6, 1.0), 1.0, t0, t1)]


def _shape_circle(rng: np.random.Generator, gap: float) -> list[Polyline]:
    """A circle or ellipse, with a concentric inner one when there is room."""
    squash = rng.uniform(0.65, 1.0)
    out = [_arc(0, 0, squash, 1.0, 0, 2 * math.pi)]
    if squash - gap > 0.3 and rng.random() < 0.5:
        out.append(_arc(0, 0, squash - gap, 1.0 - gap, 0, 2 * math.pi))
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
    return _render_lines((size, size), lines, stroke_width)[None]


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
    out[:top] = _render_lines((top, size), lines, stroke_width)
    out[top:] = glyphs
    return out[None]


# --------------------------------------------------------------------------------------------
# Centre line of a raster drawing
# --------------------------------------------------------------------------------------------

_OFFSETS = ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1))


@dataclass(frozen=True)
class _Centreline:
    """Smoothed centre-line graph: ordered paths between junctions / free ends."""

    paths: list[np.ndarray]  # (N, 2) float (y, x), ordered along the stroke
    closed: list[bool]  # path is a loop (first point not repeated)
    free_start: list[bool]  # path starts at a free stroke end (not a junction)
    free_end: list[bool]
    junctions: np.ndarray  # (J, 2) centroids of junctions that paths attach to


def _walk(start: tuple[int, int], pixels: set, seen: set) -> list[tuple[int, int]]:
    """Follow unvisited 8-connected pixels from ``start``, preferring 4-neighbours."""
    path = [start]
    seen.add(start)
    y, x = start
    while True:
        for dy, dx in _OFFSETS:
            q = (y + dy, x + dx)
            if q in pixels and q not in seen:
                seen.add(q)
                path.append(q)
                y, x = q
                break
        else:
            return path


def _trace(skel: np.ndarray) -> tuple[list, np.ndarray, np.ndarray]:
    """Split a skeleton into pixel paths.

    Returns:
        ``(paths, junction_labels, junction_centroids)``; each path is
        ``(pixels, closed, start_junction, end_junction)`` with junction ids 0-based or -1.
    """
    kernel = np.ones((3, 3), np.int32)
    nb = ndi.convolve(skel.astype(np.int32), kernel, mode="constant") - 1
    junction = skel & (nb >= 3)
    jlab, nj = ndi.label(junction, structure=np.ones((3, 3)))
    cents = (
        np.array(ndi.center_of_mass(junction, jlab, range(1, nj + 1)), float).reshape(-1, 2)
        if nj
        else np.zeros((0, 2))
    )
    rest = skel & ~junction
    nb_rest = ndi.convolve(rest.astype(np.int32), kernel, mode="constant") - 1
    ys, xs = np.nonzero(rest)
    pixels = set(zip(ys.tolist(), xs.tolist(), strict=True))
    ends = sorted(p for p in pixels if nb_rest[p] <= 1)
    seen: set = set()
    walks = []
    for p in ends:
        if p not in seen:
            walks.append((_walk(p, pixels, seen), False))
    for p in sorted(pixels - seen):  # loops (and leftovers)
        if p not in seen:
            w = _walk(p, pixels, seen)
            loop = len(w) > 2 and max(abs(w[-1][0] - w[0][0]), abs(w[-1][1] - w[0][1])) <= 1
            walks.append((w, loop))

    h, wd = skel.shape

    def touching(p: tuple[int, int]) -> int:
        win = jlab[max(p[0] - 1, 0) : min(p[0] + 2, h), max(p[1] - 1, 0) : min(p[1] + 2, wd)]
        ids = win[win > 0]
        return int(ids.min()) - 1 if ids.size else -1

    paths = []
    for w, loop in walks:
        if loop:
            paths.append((w, True, -1, -1))
        else:
            paths.append((w, False, touching(w[0]), touching(w[-1])))
    # Junction pixels with no path around them (e.g. a tiny blob) become dots.
    attached = {a for _, _, a, _ in paths} | {b for _, _, _, b in paths}
    for j in range(nj):
        if j not in attached:
            c = cents[j]
            paths.append(([(int(round(c[0])), int(round(c[1])))], False, -1, -1))
    return paths, jlab, cents


def _smooth(
    pts: np.ndarray, closed: bool, sigma: float, free_start: bool, free_end: bool
) -> np.ndarray:
    """Gaussian-like smoothing along a path (repeated [1 2 1] / 4).

    Ends on a junction stay fixed. Skeletons hook sideways over the last pixels of a stroke
    end, so a free end loses its last ``~sigma`` px before smoothing and gets them back after,
    as a straight extension along the smoothed end direction.
    """
    n_iter = int(round(2 * sigma * sigma))
    if len(pts) < 3 or n_iter == 0:
        return pts
    p = pts.copy()
    trim = max(2, int(round(sigma)))
    cut0 = trim if free_start and len(p) > 3 * trim else 0
    cut1 = trim if free_end and len(p) > 3 * trim + cut0 else 0
    lost0, lost1 = p[:cut0], p[len(p) - cut1 :]
    p = p[cut0 : len(p) - cut1]
    for _ in range(n_iter):
        if closed:
            p = (np.roll(p, 1, 0) + 2 * p + np.roll(p, -1, 0)) / 4
        else:
            p[1:-1] = (p[:-2] + 2 * p[1:-1] + p[2:]) / 4

    def extend(end: np.ndarray, inner: np.ndarray, lost: np.ndarray) -> np.ndarray:
        d = end - inner
        d = d / max(float(np.hypot(*d)), 1e-9)
        steps = np.cumsum(np.hypot(*np.diff(np.vstack([end, lost]), axis=0).T))
        return end + steps[:, None] * d

    k = min(trim, len(p) - 1)
    if cut0:
        p = np.vstack([extend(p[0], p[k], lost0[::-1])[::-1], p])
    if cut1:
        p = np.vstack([p, extend(p[-1], p[-1 - k], lost1)])
    return p


def _centreline(plain: np.ndarray, stroke_width: float) -> _Centreline:
    """Centre-line graph of a ``(H, W)`` ink drawing: skeleton, spurs pruned, smoothed."""
    skel = skeletonize(plain > 0.5)
    spur = 0.75 * stroke_width + 1.0
    paths, _, cents = _trace(skel)
    pruned = False
    for pix, closed, a, b in paths:
        if not closed and len(pix) < spur and (a < 0) != (b < 0):
            ys, xs = zip(*pix, strict=True)
            skel[list(ys), list(xs)] = False
            pruned = True
    if pruned:
        paths, _, cents = _trace(skel)
    paths_out, closed_out, free_s, free_e = [], [], [], []
    used: set[int] = set()
    sigma = max(1.2, 0.35 * stroke_width)
    for pix, closed, a, b in paths:
        pts = np.asarray(pix, float)
        if not closed:
            if a >= 0:
                pts = np.vstack([cents[a], pts])
                used.add(a)
            if b >= 0:
                pts = np.vstack([pts, cents[b]])
                used.add(b)
        paths_out.append(_smooth(pts, closed, sigma, not closed and a < 0, not closed and b < 0))
        closed_out.append(closed)
        free_s.append(not closed and a < 0)
        free_e.append(not closed and b < 0)
    junctions = cents[sorted(used)] if used else np.zeros((0, 2))
    return _Centreline(paths_out, closed_out, free_s, free_e, junctions)


# --------------------------------------------------------------------------------------------
# Positions along the centre line
# --------------------------------------------------------------------------------------------


def _arclength(pts: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Points (closed loops get their first point appended) and cumulative arc length."""
    if closed and len(pts) > 1:
        pts = np.vstack([pts, pts[:1]])
    steps = np.hypot(*np.diff(pts, axis=0).T) if len(pts) > 1 else np.zeros(0)
    return pts, np.concatenate([[0.0], np.cumsum(steps)])


def _point_at(pts: np.ndarray, cum: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Positions ``(M, 2)`` at arc lengths ``s`` (clipped to the path)."""
    s = np.clip(s, 0.0, cum[-1])
    return np.stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])], axis=1)


def _tangent_at(
    pts: np.ndarray, cum: np.ndarray, s: np.ndarray, h: float, closed: bool
) -> np.ndarray:
    """Unit tangents ``(M, 2)`` at arc lengths ``s`` from a central difference of span ``h``."""
    length = cum[-1]
    if closed:
        ahead, behind = (s + h) % length, (s - h) % length
    else:
        ahead, behind = s + h, s - h
    d = _point_at(pts, cum, ahead) - _point_at(pts, cum, behind)
    norm = np.hypot(d[:, 0], d[:, 1])[:, None]
    return np.where(norm > 1e-9, d / np.maximum(norm, 1e-9), np.array([0.0, 1.0]))


def _resample(cl: _Centreline, step: float) -> list[Polyline]:
    """Centre-line paths resampled every ``step`` px (loops closed); dots kept as points."""
    out = []
    for pts, closed in zip(cl.paths, cl.closed, strict=True):
        ext, cum = _arclength(pts, closed)
        if cum[-1] < 1e-6:
            out.append(ext[:1])
            continue
        n = max(1, int(math.ceil(cum[-1] / step)))
        out.append(_point_at(ext, cum, np.linspace(0, cum[-1], n + 1)))
    return out


def _spread(
    cl: _Centreline, spacing: float, phase: float, at_nodes: bool, min_dist: float
) -> tuple[np.ndarray, np.ndarray]:
    """Regularly spaced marks along the centre line, with the local tangent.

    With ``at_nodes`` there is a mark on every junction and free stroke end, and marks split
    each path evenly between them; otherwise marks sit in the middle of equal intervals of
    each path (none at junctions). Intervals are never shorter than ``spacing`` (except on a
    path shorter than that) and as close to it as an even split allows. Loops are split
    evenly, starting at ``phase`` of a step. Marks closer than ``min_dist`` to an earlier one
    (junctions first, then longer paths first) are dropped, so crowded junctions do not pile
    up.

    Returns:
        ``(positions (M, 2), tangents (M, 2))`` as ``(y, x)``.
    """
    cand_p, cand_t = [], []
    if at_nodes:
        for c in cl.junctions:
            cand_p.append(c[None])
            cand_t.append(np.array([[0.0, 1.0]]))
    lengths = []
    for pts, closed in zip(cl.paths, cl.closed, strict=True):
        lengths.append(_arclength(pts, closed)[1][-1])
    for i in sorted(range(len(cl.paths)), key=lambda j: (-lengths[j], j)):
        pts, closed = cl.paths[i], cl.closed[i]
        ext, cum = _arclength(pts, closed)
        length = cum[-1]
        if length < 1e-6:
            s = np.zeros(1)
        elif closed:
            n = max(3, int(length / spacing))
            s = (np.arange(n) + phase) * length / n
        elif at_nodes:
            n = max(1, int(length / spacing))
            k = np.arange(n + 1)
            keep = np.ones(n + 1, bool)
            keep[0] = cl.free_start[i]
            keep[-1] = cl.free_end[i]
            s = k[keep] * length / n
        else:
            if length < 0.5 * spacing:
                continue
            n = max(1, int(length / spacing))
            s = (np.arange(n) + 0.5) * length / n
        if s.size == 0:
            continue
        cand_p.append(_point_at(ext, cum, s))
        cand_t.append(_tangent_at(ext, cum, s, max(2.0, 0.25 * spacing), closed))
    if not cand_p:
        return np.zeros((0, 2)), np.zeros((0, 2))
    pos, tan = np.concatenate(cand_p), np.concatenate(cand_t)
    min_d = float(min_dist)
    grid: dict[tuple[int, int], list[int]] = {}
    keep_idx = []
    for i, (y, x) in enumerate(pos):
        gy, gx = int(y // min_d), int(x // min_d)
        near = False
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                for j in grid.get((gy + dy, gx + dx), ()):
                    if (pos[j, 0] - y) ** 2 + (pos[j, 1] - x) ** 2 < min_d * min_d:
                        near = True
                        break
        if not near:
            grid.setdefault((gy, gx), []).append(i)
            keep_idx.append(i)
    return pos[keep_idx], tan[keep_idx]


# --------------------------------------------------------------------------------------------
# Styles
# --------------------------------------------------------------------------------------------


def _centre_distance(shape: tuple[int, int], cl: _Centreline, reach: float) -> np.ndarray:
    """Distance from every pixel to the (smoothed) centre line, up to ``reach``."""
    p0, p1 = _polyline_segments(_resample(cl, 3.0))
    return _distance_field(shape, p0, p1, reach)


def _style_hatched(plain, cl, w, phase):
    """Outline at 1.5 w from the centre line, 45-degree hatching inside, period max(w, 4)."""
    radius, t_out, t_hatch, period = 1.5 * w, max(1.2, 0.25 * w), max(1.0, 0.2 * w), max(4.0, w)
    dist = _centre_distance(plain.shape, cl, radius + t_out + 1.0)
    yy, xx = np.mgrid[: plain.shape[0], : plain.shape[1]].astype(np.float32)
    h = (yy + xx) / math.sqrt(2.0) + phase * period
    hatch = _ramp(np.abs(h % period - period / 2), t_hatch / 2)
    inside = np.clip(radius - dist + 0.5, 0.0, 1.0)
    return np.maximum(_band(dist, radius, t_out / 2), hatch * inside)


def _style_beads(plain, cl, w, phase):
    """Filled beads of radius 1.3 w, regularly spaced, on a thin thread."""
    radius, thread = 1.3 * w, max(1.0, 0.3 * w)
    spacing = 2 * radius + max(2.0, 0.7 * w)
    pos, _ = _spread(cl, spacing, phase, at_nodes=True, min_dist=2 * radius + 1.0)
    beads = _ramp(_distance_field(plain.shape, pos, pos, radius + 1.0), radius)
    return np.maximum(beads, _render_lines(plain.shape, _resample(cl, 3.0), thread))


def _style_double(plain, cl, w, phase):
    """Two thin parallel lines at +-w from the centre line (outline of a 2w-wide stroke)."""
    radius, t = 1.0 * w, max(1.2, 0.3 * w)
    dist = _centre_distance(plain.shape, cl, radius + t + 1.0)
    return _band(dist, radius, t / 2)


def _style_barbed(plain, cl, w, phase):
    """The stroke itself plus X-shaped barbs (+-60 degrees to the stroke) every ~3.5 w."""
    spacing, half, t = 3.5 * w, 1.6 * w, max(1.0, 0.35 * w)
    pos, tan = _spread(cl, spacing, phase, at_nodes=False, min_dist=0.7 * spacing)
    segs0, segs1 = [], []
    for ang in (math.radians(60), math.radians(-60)):
        c, s = math.cos(ang), math.sin(ang)
        v = np.stack([tan[:, 0] * c + tan[:, 1] * s, -tan[:, 0] * s + tan[:, 1] * c], axis=1)
        segs0.append(pos - half * v)
        segs1.append(pos + half * v)
    p0, p1 = np.concatenate(segs0), np.concatenate(segs1)
    barbs = _ramp(_distance_field(plain.shape, p0, p1, t / 2 + 1.0), t / 2)
    return np.maximum(plain, barbs)


_STYLES = {
    "hatched": _style_hatched,
    "beads": _style_beads,
    "double": _style_double,
    "barbed": _style_barbed,
}


def apply_style(
    plain: np.ndarray, style: str, stroke_width: float | None = None, seed: int = 0
) -> np.ndarray:
    """Decorate a plain line drawing with one of the built-in styles.

    The drawing's centre line (skeleton, short spurs pruned, smoothed) is decorated:

    * ``hatched``: the stroke widened to 3 w, drawn as a thin outline filled with parallel
      45-degree hatching lines of period max(w, 4 px) (an engraved letter).
    * ``beads``: filled round beads of radius 1.3 w on every junction and stroke end, and
      evenly spaced between them (centres 3.3 w apart or a little more), threaded on a thin
      line.
    * ``double``: two thin parallel lines w away on either side of the centre line, empty
      inside (an outline font).
    * ``barbed``: the stroke itself with X-shaped barbs crossing it at +-60 degrees every
      3.5 w or a little more (barbed wire).

    All ink stays within about 1.75 w of the centre line. The result depends only on the
    drawing, ``stroke_width`` and ``seed``.

    Args:
        plain: ``(1, H, W)`` (or ``(C, H, W)``, channel maximum used) float ink in [0, 1],
            ink = 1; strokes of roughly uniform width.
        style: one of :data:`STYLE_NAMES`.
        stroke_width: the plain stroke width w in px; estimated from ``plain`` if None.
        seed: picks the phase of periodic patterns (hatching offset, bead start on loops).

    Returns:
        ``(1, H, W)`` float32 ink in [0, 1], ink = 1, aligned with ``plain``; all paper when
        ``plain`` has no ink.

    Raises:
        ValueError: for an unknown style or a non-positive stroke width.
    """
    if style not in _STYLES:
        raise ValueError(f"unknown style {style!r}: choose one of {', '.join(STYLE_NAMES)}")
    arr = np.asarray(plain, dtype=np.float32)
    if arr.ndim == 3:
        arr = arr.max(axis=0)
    if arr.ndim != 2:
        raise ValueError(f"expected a (1, H, W) array, got shape {np.shape(plain)}")
    if not (arr > 0.5).any():
        return np.zeros((1, *arr.shape), np.float32)
    w = float(stroke_width) if stroke_width is not None else estimate_stroke_width(arr)
    if not w > 0:
        raise ValueError(f"stroke_width must be positive, got {stroke_width}")
    phase = float(np.random.default_rng(seed).random())
    cl = _centreline(arr, w)
    out = _STYLES[style](arr, cl, w, phase)
    return np.clip(out, 0.0, 1.0).astype(np.float32)[None]


def paired_exemplar(
    style: str, size: int = 512, stroke_width: float = 6, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Aligned (styled, plain) exemplar pair of a built-in style.

    Args:
        style: one of :data:`STYLE_NAMES`.
        size: width and height in px.
        stroke_width: plain stroke width in px.
        seed: random seed of the plain stroke library (and the style's phase).

    Returns:
        ``(styled, plain)``, both ``(1, size, size)`` float32 ink in [0, 1], ink = 1.
    """
    plain = plain_exemplar(size, stroke_width, seed)
    return apply_style(plain, style, stroke_width=stroke_width, seed=seed), plain


# --------------------------------------------------------------------------------------------
# Bundled demo / test sketches
# --------------------------------------------------------------------------------------------


def _ellipse(cy: float, cx: float, ry: float, rx: float) -> Polyline:
    return _arc(cy, cx, ry, rx, 0.0, 2 * math.pi, step=1.5)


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
        _line((ground, 0.04 * w), (ground, 0.96 * w)),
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
            _line((y0, (x0 + x1) / 2), (y1, (x0 + x1) / 2)),
            _line(((y0 + y1) / 2, x0), ((y0 + y1) / 2, x1)),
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
    head = _arc(cy, cx, ry, rx, math.radians(-60), math.radians(240), step=1.5)
    nose = [(0.6 * s, 0.47 * s), (0.6 * s, 0.53 * s), (0.64 * s, 0.5 * s), (0.6 * s, 0.47 * s)]
    lines = [
        head,
        np.array([head[0], (0.14 * s, 0.74 * s), (brow, 0.6 * s)]),
        np.array([head[-1], (0.14 * s, 0.26 * s), (brow, 0.4 * s)]),
        _line((brow, 0.4 * s), (brow, 0.6 * s)),
        _ellipse(0.5 * s, 0.38 * s, 0.045 * s, 0.035 * s),
        _ellipse(0.5 * s, 0.62 * s, 0.045 * s, 0.035 * s),
        np.array(nose),
        _arc(0.66 * s, 0.455 * s, 0.045 * s, 0.045 * s, 0.0, math.pi, step=1.5),
        _arc(0.66 * s, 0.545 * s, 0.045 * s, 0.045 * s, 0.0, math.pi, step=1.5),
    ]
    for side in (-1, 1):
        for k in range(3):
            y0 = 0.62 * s + k * 0.04 * s
            tip = (y0 + (k - 1) * 0.05 * s, cx + side * 0.44 * s)
            lines.append(_line((y0, cx + side * 0.12 * s), tip))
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
        out[name] = _render_lines(shape, lines, stroke_width)[None]
    out["word"] = glyph_sheet(
        "sketch\nPATCH", width=int(1.2 * s), stroke_width=stroke_width, height=int(0.8 * s)
    )
    return out
