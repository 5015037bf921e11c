"""Positions along a centre line: arc length, points and tangents, evenly spread marks."""

from __future__ import annotations

import math

import numpy as np

from sketchpatch.data.procedural.centerline import Centreline
from sketchpatch.data.procedural.render import Polyline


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


def resample(cl: Centreline, step: float) -> list[Polyline]:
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


def spread(
    cl: Centreline, spacing: float, phase: float, at_nodes: bool, min_dist: float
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
