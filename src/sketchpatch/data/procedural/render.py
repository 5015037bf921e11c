"""Analytic rasterisation of capsules: polylines to antialiased ink, no supersampling.

Shapes are unions of capsules (segments with a radius) whose exact distance to each pixel
centre is mapped to ink by a one-pixel ramp, which gives crisp, antialiased edges.
"""

from __future__ import annotations

import math

import numpy as np

Polyline = np.ndarray  # (N, 2) float array of (y, x) pixel-centre coordinates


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


def distance_field(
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


def ramp(dist: np.ndarray, radius: float) -> np.ndarray:
    """Antialiased coverage of a shape ``radius`` px around a distance field (1 px ramp)."""
    return np.clip(radius + 0.5 - dist, 0.0, 1.0).astype(np.float32)


def band(dist: np.ndarray, level: float, half_width: float) -> np.ndarray:
    """Antialiased thin line along the ``level`` set of a distance field."""
    return ramp(np.abs(dist - level), half_width)


def polyline_segments(lines: list[Polyline]) -> tuple[np.ndarray, np.ndarray]:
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


def render_lines(shape: tuple[int, int], lines: list[Polyline], width: float) -> np.ndarray:
    """``(H, W)`` ink of round-capped, round-jointed polylines of stroke ``width``."""
    p0, p1 = polyline_segments(lines)
    return ramp(distance_field(shape, p0, p1, width / 2 + 1.0), width / 2)
