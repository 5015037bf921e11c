"""The solid body of a decorated stroke, and its centre line redrawn as a plain stroke.

:func:`stroke_body` closes a decoration's gaps (a disk of :func:`auto_close_radius`), fills
small holes and drops specks; :func:`centre_line` skeletonizes the body, prunes short spurs
and extends the ends to the body's end; :func:`draw_line` redraws a centre line at a stroke
width, antialiased. :mod:`sketchpatch.data.centerline` pairs glyphs with them.

Images: ``float32`` ``(C, H, W)`` (or ``(H, W)``) in ``[0, 1]``, ink = 1, paper = 0. Masks are
``(H, W)`` bool, True = ink / body / line.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from scipy import ndimage as ndi
from skimage.measure import regionprops
from skimage.morphology import skeletonize

# Binarisation level of the styled image (mid grey of the antialiased edge).
BODY_THRESHOLD = 0.5

# close_radius="auto": the paper between two ink elements of a decoration is a channel whose
# medial axis comes as close as g (half the gap) to ink at its narrowest point; a closing
# with a disk of radius r fills exactly the paper where no disk of radius r fits, i.e. the
# channels with g < r. The rule reads g at the *saddles* of the paper: medial-axis pixels of
# the paper whose distance to ink is a minimum along the medial axis (the middle of the gap
# between two dots, every pixel of the strip between two parallel stripes), not counting the
# axis's end points (they run into concave corners of the ink). Saddles up to
# AUTO_MAX_GAP_FRACTION of the ink's bounding-box height are kept (letter counters and the
# openings of C or U are wider), the most common value is taken (1 px bins, smoothed over
# 3 bins) and, as the gaps of one decoration vary (dots spaced unevenly, stripes widening
# round curves), the radius is the AUTO_GAP_QUANTILE of the saddles around that mode (0.5 to
# 1.5 times it) plus AUTO_MARGIN px. A mode held by fewer than AUTO_MIN_SITES separate
# saddles and by fewer saddle pixels than AUTO_MIN_SUPPORT times the bounding-box height is
# no decoration (a plain drawing only has a few narrow necks): then AUTO_MIN_RADIUS.
# Limit: g < r is what closes a long channel (stripes, rails, hatching). Isolated round dots
# of radius p with centres D apart stay apart under the closing until
# r >= (D^2 / 4 - p^2) / (2 p), far above D / 2 - p when the dots are small (Codystar: p ~ 4,
# D ~ 25 -> r ~ 17.5 against an auto radius of 11), and by then small counters close too.
AUTO_MAX_GAP_FRACTION = 0.08
AUTO_GAP_QUANTILE = 90.0
AUTO_MARGIN = 1
AUTO_MIN_SUPPORT = 0.5
AUTO_MIN_SITES = 4
AUTO_MIN_RADIUS = 1

# Holes left in the closed body are filled when smaller than a disk of HOLE_RADIUS_FACTOR
# times the closing radius (a hole that survives the closing is at least about that disk;
# pockets between decoration elements that were only just not closed are of that size), or
# when less solid (area / convex hull area) than HOLE_MIN_SOLIDITY: letter counters are
# convex-ish (those of A B D O P Q R 0 4 6 8 9 in Train One, Monoton, Rubik Dirt and Aileron
# measure 0.89-0.99 after the closing), the pockets of a distressed texture or between hatch
# lines are ragged (0.6-0.75 seen). Counters can be as small as 1.8 closing disks (Train
# One's 'A': 822 px against a disk of 452 px at radius 12), so the factor stays at 1. Holes below
# HOLE_MIN_FRACTION of the squared ink height are always filled (300 px at a cap height of
# 200: the pits of a distressed texture, up to ~10 px across, that a small closing leaves);
# the smallest counters seen are about 0.019 of it (Monoton's, Train One's, Rubik Dirt's 'A').
HOLE_RADIUS_FACTOR = 1.0
HOLE_MIN_SOLIDITY = 0.8
HOLE_MIN_FRACTION = 0.0075
# Body components smaller than this fraction of the largest one are specks and are dropped.
SPECK_FRACTION = 0.02
# Side branches of the skeleton shorter than this many body half widths are spurs (square
# stroke ends fork into two branches of about 1.4 half widths; corners and serifs give less).
SPUR_HALF_WIDTHS = 1.5

EIGHT = np.ones((3, 3), dtype=bool)  # 8-connectivity structure


def ink_plane(image: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` or ``(H, W)`` -> ``(H, W)`` float (channel maximum)."""
    image = np.asarray(image)
    if image.ndim == 3:
        return image.max(axis=0)
    if image.ndim != 2:
        raise ValueError(f"expected a (C, H, W) or (H, W) array, got shape {image.shape}")
    return image


def _closing(mask: np.ndarray, radius: int) -> np.ndarray:
    """Binary closing with a Euclidean disk of ``radius`` px (paper beyond the border)."""
    if radius <= 0:
        return mask.copy()
    pad = radius + 2
    padded = np.pad(mask, pad)
    dilated = ndi.distance_transform_edt(~padded) <= radius
    closed = ndi.distance_transform_edt(dilated) > radius
    return closed[pad:-pad, pad:-pad]


def _bbox_height(mask: np.ndarray) -> int:
    rows = np.flatnonzero(mask.any(axis=1))
    return 0 if rows.size == 0 else int(rows[-1] - rows[0] + 1)


def auto_close_radius(ink: np.ndarray) -> int:
    """Closing radius that merges the elements of a decoration into one stroke body.

    Rule (see ``AUTO_*`` above): the most common half gap between ink elements, read at the
    saddles of the paper's distance to ink along the paper's medial axis, with a margin;
    :data:`AUTO_MIN_RADIUS` when no gap size is common enough to be a decoration.

    Args:
        ink: ``(H, W)`` bool ink mask.

    Returns:
        Radius in px (>= ``AUTO_MIN_RADIUS``).
    """
    height = _bbox_height(ink)
    if height == 0:
        return AUTO_MIN_RADIUS
    pad = 2
    paper = ~np.pad(ink, pad, constant_values=False)
    gap = ndi.distance_transform_edt(paper)
    ridge = skeletonize(paper)
    on_ridge = np.where(ridge, gap, np.inf)
    lowest_around = ndi.minimum_filter(on_ridge, size=3, mode="constant", cval=np.inf)
    saddle = ridge & (gap <= lowest_around + 1e-6) & (_neighbours(ridge) >= 2)
    saddle &= (gap >= 1.0) & (gap <= AUTO_MAX_GAP_FRACTION * height)
    values = gap[saddle]
    if values.size == 0:
        return AUTO_MIN_RADIUS
    counts = np.bincount(np.rint(values).astype(int))
    smoothed = np.convolve(counts, np.ones(3), mode="same")
    mode = int(np.argmax(smoothed))
    in_mode = saddle & (np.abs(gap - mode) <= 1.5)
    sites = ndi.label(in_mode, structure=EIGHT)[1]
    if sites < AUTO_MIN_SITES and smoothed[mode] < AUTO_MIN_SUPPORT * height:
        return AUTO_MIN_RADIUS
    near = values[(values >= 0.5 * mode) & (values <= 1.5 * mode + 1.0)]
    return max(AUTO_MIN_RADIUS, math.ceil(np.percentile(near, AUTO_GAP_QUANTILE)) + AUTO_MARGIN)


def _fill_small_holes(mask: np.ndarray, max_area: float, min_solidity: float) -> np.ndarray:
    """Fill the holes (paper enclosed by the mask) of at most ``max_area`` px or ragged ones."""
    holes = ndi.binary_fill_holes(mask) & ~mask
    labels, n = ndi.label(holes)
    if n == 0:
        return mask.copy()
    fill = np.zeros(n + 1, dtype=bool)
    for region in regionprops(labels):
        fill[region.label] = region.area <= max_area or region.solidity < min_solidity
    return mask | fill[labels]


def _drop_specks(mask: np.ndarray, min_area: float) -> np.ndarray:
    """Remove 8-connected components smaller than ``min_area`` px."""
    labels, n = ndi.label(mask, structure=EIGHT)
    if n == 0:
        return mask.copy()
    areas = np.bincount(labels.ravel())
    keep = areas >= min_area
    keep[0] = False
    return keep[labels]


def stroke_body(
    styled: np.ndarray,
    close_radius: int | Literal["auto"] = "auto",
    max_hole_area: float | Literal["auto"] = "auto",
    speck_fraction: float = SPECK_FRACTION,
    threshold: float = BODY_THRESHOLD,
    min_hole_solidity: float = HOLE_MIN_SOLIDITY,
) -> np.ndarray:
    """The solid body of decorated strokes.

    The ink is binarised, closed with a disk (stripes, inline cuts, rails, dots and hatching
    merge into one solid body), holes up to ``max_hole_area`` and ragged holes are filled
    (real counters of letters such as O, A, B are larger and convex and stay open), and
    components smaller than ``speck_fraction`` of the largest are dropped.

    Args:
        styled: ``(C, H, W)`` or ``(H, W)`` styled ink in [0, 1], ink = 1.
        close_radius: closing disk radius in px, or ``"auto"`` (:func:`auto_close_radius`).
        max_hole_area: largest hole (px) that is filled, or ``"auto"``: the larger of the area
            of a disk of ``HOLE_RADIUS_FACTOR * close_radius`` px radius and
            ``HOLE_MIN_FRACTION`` times the squared height of the ink's bounding box.
        speck_fraction: components below this fraction of the largest one's area are dropped.
        threshold: a pixel is ink when its value (channel maximum) exceeds this.
        min_hole_solidity: holes less solid than this (area / convex hull area) are filled
            whatever their size; 0 turns this off.

    Returns:
        ``(H, W)`` bool mask, True inside the body.
    """
    ink = ink_plane(styled) > threshold
    radius = auto_close_radius(ink) if close_radius == "auto" else int(close_radius)
    body = _closing(ink, radius)
    if max_hole_area == "auto":
        max_hole_area = max(
            math.pi * (HOLE_RADIUS_FACTOR * max(radius, 1)) ** 2,
            HOLE_MIN_FRACTION * _bbox_height(ink) ** 2,
        )
    body = _fill_small_holes(body, float(max_hole_area), min_hole_solidity)
    if body.any():
        largest = np.bincount(ndi.label(body, structure=EIGHT)[0].ravel())[1:].max()
        body = _drop_specks(body, speck_fraction * largest)
    return body


def body_half_width(body: np.ndarray, skeleton: np.ndarray | None = None) -> float:
    """Median distance from the centre line to the body's edge, px (half the body width).

    Args:
        body: ``(H, W)`` bool body mask.
        skeleton: its centre line; None for :func:`centre_line` without end extension
            (spurs, which run into the corners, would bias the median low).

    Returns:
        Half width in px (0.0 for an empty body).
    """
    if skeleton is None:
        skeleton = centre_line(body, end_margin=None)
    if not skeleton.any():
        return 0.0
    dist = ndi.distance_transform_edt(np.pad(body, 1))[1:-1, 1:-1]
    return float(np.median(dist[skeleton]))


def _neighbours(mask: np.ndarray) -> np.ndarray:
    """Number of 8-neighbours of each pixel that are in ``mask``."""
    m = mask.astype(np.int32)
    return ndi.convolve(m, EIGHT.astype(np.int32), mode="constant") - m


def _prune_spurs(skeleton: np.ndarray, max_length: float) -> np.ndarray:
    """Delete branches from an end point to a junction that hold fewer than ``max_length`` px."""
    n = _neighbours(skeleton)
    ends = skeleton & (n == 1)
    junctions = skeleton & (n >= 3)
    if not junctions.any():
        return skeleton.copy()
    branches = skeleton & ~junctions
    labels, count = ndi.label(branches, structure=EIGHT)
    if count == 0:
        return skeleton.copy()
    index = np.arange(1, count + 1)
    sizes = ndi.sum(np.ones_like(labels), labels, index)
    has_end = ndi.maximum(ends, labels, index) > 0
    near_junction = ndi.binary_dilation(junctions, structure=EIGHT)
    touches = ndi.maximum(near_junction, labels, index) > 0
    spur = np.zeros(count + 1, dtype=bool)
    spur[1:] = has_end & touches & (sizes < max_length)
    pruned = skeleton & ~spur[labels]
    return skeletonize(pruned)


def extend_line_ends(
    line: np.ndarray, dist: np.ndarray, margin: float, skip: int, trace: int
) -> np.ndarray:
    """Straighten and prolong each end of the line until it comes within ``margin`` of paper.

    Skeletons bend into a corner of a stroke's end (the one fork branch that survives
    pruning), so the last ``skip`` pixels of each end branch are dropped and the line goes on
    straight in the direction of the ``trace`` pixels before them. End branches too short for
    that (they reach a junction first) keep their pixels and use what they have.

    Args:
        line: ``(H, W)`` bool line.
        dist: ``(H, W)`` distance from each body pixel to the nearest paper pixel (0 outside).
        margin: stop where ``dist`` falls to this.
        skip: pixels dropped at each end before the direction is measured.
        trace: pixels along the line that set the direction.

    Returns:
        The straightened, prolonged line.
    """
    out = line.copy()
    h, w = line.shape
    count = _neighbours(line)
    for end in np.argwhere(line & (count == 1)):
        # Walk back along the branch (not through a junction).
        path = [(int(end[0]), int(end[1]))]
        seen = set(path)
        while len(path) < skip + trace:
            r, c = path[-1]
            nxt = None
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)):
                p = (r + dr, c + dc)
                if 0 <= p[0] < h and 0 <= p[1] < w and line[p] and p not in seen:
                    nxt = p
                    break
            if nxt is None or count[nxt] >= 3:
                break
            seen.add(nxt)
            path.append(nxt)
        if len(path) >= skip + 3:
            for p in path[:skip]:
                out[p] = False
            path = path[skip:]
        if len(path) < 3:
            continue
        direction = np.subtract(path[0], path[-1]).astype(np.float64)
        direction /= np.hypot(*direction)
        pos = np.asarray(path[0], dtype=np.float64)
        while True:
            pos = pos + 0.5 * direction
            r, c = int(round(pos[0])), int(round(pos[1]))
            if not (0 <= r < h and 0 <= c < w) or dist[r, c] <= margin:
                break
            out[r, c] = True
    return out


def centre_line(
    body: np.ndarray,
    spur_length: float | Literal["auto"] = "auto",
    end_margin: float | None = 0.0,
) -> np.ndarray:
    """Centre line of a stroke body: its skeleton without spurs, ends prolonged to the body end.

    Args:
        body: ``(H, W)`` bool body mask (:func:`stroke_body`).
        spur_length: side branches (end point to junction) shorter than this many px are
            removed; ``"auto"``: ``SPUR_HALF_WIDTHS`` body half widths.
        end_margin: each end of the pruned line is prolonged straight on until it is this
            close to the body's edge (pass the plain half width so that a round-capped plain
            stroke ends where the body ends); None leaves the ends as the skeleton has them.

    Returns:
        ``(H, W)`` bool one-pixel-wide line.
    """
    skeleton = skeletonize(body)
    if not skeleton.any():
        return skeleton
    dist = ndi.distance_transform_edt(np.pad(body, 1))[1:-1, 1:-1]
    half = float(np.median(dist[skeleton]))
    length = SPUR_HALF_WIDTHS * half if spur_length == "auto" else float(spur_length)
    line = _prune_spurs(skeleton, length)
    if end_margin is not None and line.any():
        reach = max(3, int(round(np.median(dist[line]))))
        line = extend_line_ends(line, dist, end_margin, skip=reach, trace=reach)
    return line


def draw_line(line: np.ndarray, width: float) -> np.ndarray:
    """Redraw a one-pixel line as a stroke ``width`` px wide with a 1 px antialiased edge.

    Args:
        line: ``(H, W)`` bool line.
        width: stroke width in px (> 0).

    Returns:
        ``(H, W)`` float32 ink in [0, 1], ink = 1: ``clip(width / 2 + 0.5 - d, 0, 1)`` with
        ``d`` the distance to the line.
    """
    if width <= 0:
        raise ValueError(f"width must be positive, got {width}")
    if not line.any():
        return np.zeros(line.shape, dtype=np.float32)
    dist = ndi.distance_transform_edt(~line)
    return np.clip(width / 2 + 0.5 - dist, 0.0, 1.0).astype(np.float32)
