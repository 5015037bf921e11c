"""Centre line of a raster drawing: skeleton, traced into smoothed paths between junctions and
free ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_OFFSETS = ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1))


@dataclass(frozen=True)
class Centreline:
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
    from scipy import ndimage as ndi  # imported on use: kept off the package import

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


def centreline(plain: np.ndarray, stroke_width: float) -> Centreline:
    """Centre-line graph of a ``(H, W)`` ink drawing: skeleton, spurs pruned, smoothed."""
    from skimage.morphology import skeletonize  # imported on use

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
    return Centreline(paths_out, closed_out, free_s, free_e, junctions)
