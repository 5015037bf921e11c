"""The built-in styles: deterministic decorations of a plain drawing's centre line, so the
ground truth of any sketch is ``apply_style(sketch, style)``.
"""

from __future__ import annotations

import math

import numpy as np

from sketchpatch.data.procedural.centerline import Centreline, centreline
from sketchpatch.data.procedural.library import plain_exemplar
from sketchpatch.data.procedural.positions import resample, spread
from sketchpatch.data.procedural.render import (
    band,
    distance_field,
    polyline_segments,
    ramp,
    render_lines,
)
from sketchpatch.imaging.strokes import estimate_stroke_width

STYLE_NAMES = ("hatched", "beads", "double", "barbed")
"""The built-in styles that models are trained on and shipped for."""
VALIDATION_STYLE_NAMES = ("ticks", "rope")
"""Styles drawn like the built-ins but for validation only: never trained into a shipped model
(held-out styles to test methods on)."""
ALL_STYLE_NAMES = STYLE_NAMES + VALIDATION_STYLE_NAMES
"""Every style :func:`apply_style` draws."""


def _centre_distance(shape: tuple[int, int], cl: Centreline, reach: float) -> np.ndarray:
    """Distance from every pixel to the (smoothed) centre line, up to ``reach``."""
    p0, p1 = polyline_segments(resample(cl, 3.0))
    return distance_field(shape, p0, p1, reach)


def _style_hatched(plain, cl, w, phase):
    """Outline at 1.5 w from the centre line, 45-degree hatching inside, period max(w, 4)."""
    radius, t_out, t_hatch, period = 1.5 * w, max(1.2, 0.25 * w), max(1.0, 0.2 * w), max(4.0, w)
    dist = _centre_distance(plain.shape, cl, radius + t_out + 1.0)
    yy, xx = np.mgrid[: plain.shape[0], : plain.shape[1]].astype(np.float32)
    h = (yy + xx) / math.sqrt(2.0) + phase * period
    hatch = ramp(np.abs(h % period - period / 2), t_hatch / 2)
    inside = np.clip(radius - dist + 0.5, 0.0, 1.0)
    return np.maximum(band(dist, radius, t_out / 2), hatch * inside)


def _style_beads(plain, cl, w, phase):
    """Filled beads of radius 1.3 w, regularly spaced, on a thin thread."""
    radius, thread = 1.3 * w, max(1.0, 0.3 * w)
    spacing = 2 * radius + max(2.0, 0.7 * w)
    pos, _ = spread(cl, spacing, phase, at_nodes=True, min_dist=2 * radius + 1.0)
    beads = ramp(distance_field(plain.shape, pos, pos, radius + 1.0), radius)
    return np.maximum(beads, render_lines(plain.shape, resample(cl, 3.0), thread))


def _style_double(plain, cl, w, phase):
    """Two thin parallel lines at +-w from the centre line (outline of a 2w-wide stroke)."""
    radius, t = 1.0 * w, max(1.2, 0.3 * w)
    dist = _centre_distance(plain.shape, cl, radius + t + 1.0)
    return band(dist, radius, t / 2)


def _crossing_segments(
    shape: tuple[int, int],
    cl: Centreline,
    phase: float,
    spacing: float,
    half: float,
    angles: tuple[float, ...],
    thickness: float,
) -> np.ndarray:
    """Ink of straight segments crossing the centre line: at marks every ``spacing`` px or a
    little more (:func:`spread`, between junctions; marks closer than 0.7 ``spacing`` dropped),
    one segment per angle in ``angles`` (degrees from the local stroke direction), each
    centred on its mark, ``half`` px long on either side and ``thickness`` px thick."""
    pos, tan = spread(cl, spacing, phase, at_nodes=False, min_dist=0.7 * spacing)
    segs0, segs1 = [], []
    for ang in angles:
        c, s = math.cos(math.radians(ang)), math.sin(math.radians(ang))
        v = np.stack([tan[:, 0] * c + tan[:, 1] * s, -tan[:, 0] * s + tan[:, 1] * c], axis=1)
        segs0.append(pos - half * v)
        segs1.append(pos + half * v)
    p0, p1 = np.concatenate(segs0), np.concatenate(segs1)
    return ramp(distance_field(shape, p0, p1, thickness / 2 + 1.0), thickness / 2)


def _style_barbed(plain, cl, w, phase):
    """The stroke itself plus X-shaped barbs (+-60 degrees to the stroke) every ~3.5 w."""
    spacing, half, t = 3.5 * w, 1.6 * w, max(1.0, 0.35 * w)
    barbs = _crossing_segments(plain.shape, cl, phase, spacing, half, (60.0, -60.0), t)
    return np.maximum(plain, barbs)


def _style_ticks(plain, cl, w, phase):
    """Validation only: the stroke itself plus straight ticks across it at 90 degrees to the
    stroke, 3.2 w long, every ~2.6 w."""
    spacing, half, t = 2.6 * w, 1.6 * w, max(1.0, 0.35 * w)
    ticks = _crossing_segments(plain.shape, cl, phase, spacing, half, (90.0,), t)
    return np.maximum(plain, ticks)


def _style_rope(plain, cl, w, phase):
    """Validation only: dense strokes slanted at 45 degrees to the stroke, 2.8 w long and
    centred on the centre line, every ~1.3 w, no centre stroke (a twisted rope)."""
    spacing, half, t = 1.3 * w, 1.4 * w, max(1.2, 0.3 * w)
    return _crossing_segments(plain.shape, cl, phase, spacing, half, (45.0,), t)


_STYLES = {
    "hatched": _style_hatched,
    "beads": _style_beads,
    "double": _style_double,
    "barbed": _style_barbed,
    "ticks": _style_ticks,
    "rope": _style_rope,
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

    and, for validation only (:data:`VALIDATION_STYLE_NAMES`, never trained into a shipped
    model):

    * ``ticks``: the stroke itself with short straight ticks across it at 90 degrees to the
      local stroke direction, 3.2 w long (1.6 w each side), every 2.6 w or a little more.
    * ``rope``: no centre stroke, but dense strokes slanted at 45 degrees to the local stroke
      direction, 2.8 w long and centred on the centre line, every 1.3 w or a little more (a
      twisted rope).

    All ink stays within about 1.75 w of the centre line (``ticks``: 1.6 w plus half a tick's
    thickness). The result depends only on the
    drawing, ``stroke_width`` and ``seed``.

    Args:
        plain: ``(1, H, W)`` (or ``(C, H, W)``, channel maximum used) float ink in [0, 1],
            ink = 1; strokes of roughly uniform width.
        style: one of :data:`ALL_STYLE_NAMES` (the built-ins :data:`STYLE_NAMES` and the
            validation-only :data:`VALIDATION_STYLE_NAMES`).
        stroke_width: the plain stroke width w in px; estimated from ``plain`` if None.
        seed: picks the phase of periodic patterns (hatching offset, the start of beads,
            barbs, ticks and rope strokes on closed loops).

    Returns:
        ``(1, H, W)`` float32 ink in [0, 1], ink = 1, aligned with ``plain``; all paper when
        ``plain`` has no ink.

    Raises:
        ValueError: for an unknown style or a non-positive stroke width.
    """
    if style not in _STYLES:
        choices = ", ".join(ALL_STYLE_NAMES)
        raise ValueError(f"unknown style {style!r}: choose one of {choices}")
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
    cl = centreline(arr, w)
    out = _STYLES[style](arr, cl, w, phase)
    return np.clip(out, 0.0, 1.0).astype(np.float32)[None]


def paired_exemplar(
    style: str, size: int = 512, stroke_width: float = 6, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Aligned (styled, plain) exemplar pair of a built-in (or validation-only) style.

    Args:
        style: one of :data:`ALL_STYLE_NAMES`.
        size: width and height in px.
        stroke_width: plain stroke width in px.
        seed: random seed of the plain stroke library (and the style's phase).

    Returns:
        ``(styled, plain)``, both ``(1, size, size)`` float32 ink in [0, 1], ink = 1.
    """
    plain = plain_exemplar(size, stroke_width, seed)
    return apply_style(plain, style, stroke_width=stroke_width, seed=seed), plain
