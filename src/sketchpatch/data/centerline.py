"""Plain counterparts of decorated strokes by their centre line (a pairing without a CycleGAN).

For styles whose decoration follows the stroke (parallel stripes, inline cuts, double rails,
dots, hatching inside an outline), the decorated stroke has a solid *body*: the ink with the
gaps of the decoration closed. The centre line of that body, redrawn at the stroke width of
the plain domain, is a plain drawing exactly aligned with the styled one, so styled / plain
patch pairs can be cut from the same positions without the patch CycleGAN of the paper.

Pipeline: :func:`stroke_body` (close the decoration's gaps with a disk, fill small holes,
drop specks) -> :func:`centre_line` (skeleton, short spurs pruned, ends extended to the
body's end) -> :func:`plain_from_styled` (the line redrawn at ``plain_width`` px, antialiased).
:func:`pair_glyphs` does this for a set of glyphs and scores how well each one fits the
assumption (:class:`PairScore`).

Images follow the package convention: ``float32`` ``(C, H, W)`` (or ``(H, W)``) in ``[0, 1]``,
ink = 1, paper = 0. Masks are ``(H, W)`` bool, True = ink / body / line. Pure numpy, scipy and
scikit-image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import ndimage as ndi
from skimage.measure import regionprops
from skimage.morphology import skeletonize

# Stroke width of the default plain domain (Pillow's bundled Aileron Regular) at cap height
# 200 px, as measured in ``sketchpatch.data.typeface.load_font``. Scale it with the cap height.
AILERON_WIDTH_AT_CAP_200 = 22.6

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
# Extra tolerance (px) of the consistency scores around the body's half width.
SCORE_TOLERANCE = 2.0
# A stroke is at least this many times as long as it is wide (Monoton's 'I', the stubbiest
# glyph seen, is about 3 body widths long); a blob is not.
MIN_ELONGATION = 3.0

_EIGHT = np.ones((3, 3), dtype=bool)


def _plane(image: np.ndarray) -> np.ndarray:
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
    sites = ndi.label(in_mode, structure=_EIGHT)[1]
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
    labels, n = ndi.label(mask, structure=_EIGHT)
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
    ink = _plane(styled) > threshold
    radius = auto_close_radius(ink) if close_radius == "auto" else int(close_radius)
    body = _closing(ink, radius)
    if max_hole_area == "auto":
        max_hole_area = max(
            math.pi * (HOLE_RADIUS_FACTOR * max(radius, 1)) ** 2,
            HOLE_MIN_FRACTION * _bbox_height(ink) ** 2,
        )
    body = _fill_small_holes(body, float(max_hole_area), min_hole_solidity)
    if body.any():
        largest = np.bincount(ndi.label(body, structure=_EIGHT)[0].ravel())[1:].max()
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
    return ndi.convolve(m, _EIGHT.astype(np.int32), mode="constant") - m


def _prune_spurs(skeleton: np.ndarray, max_length: float) -> np.ndarray:
    """Delete branches from an end point to a junction that hold fewer than ``max_length`` px."""
    n = _neighbours(skeleton)
    ends = skeleton & (n == 1)
    junctions = skeleton & (n >= 3)
    if not junctions.any():
        return skeleton.copy()
    branches = skeleton & ~junctions
    labels, count = ndi.label(branches, structure=_EIGHT)
    if count == 0:
        return skeleton.copy()
    index = np.arange(1, count + 1)
    sizes = ndi.sum(np.ones_like(labels), labels, index)
    has_end = ndi.maximum(ends, labels, index) > 0
    near_junction = ndi.binary_dilation(junctions, structure=_EIGHT)
    touches = ndi.maximum(near_junction, labels, index) > 0
    spur = np.zeros(count + 1, dtype=bool)
    spur[1:] = has_end & touches & (sizes < max_length)
    pruned = skeleton & ~spur[labels]
    return skeletonize(pruned)


def _extend_ends(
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
        line = _extend_ends(line, dist, end_margin, skip=reach, trace=reach)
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


@dataclass(frozen=True)
class PairScore:
    """How well one styled image fits the centre-line assumption (fractions in [0, 1]).

    Attributes:
        ink_near_line: fraction of styled ink within ``body_half_width + SCORE_TOLERANCE``
            px of the centre line (ink the plain stroke does not explain lowers it).
        line_supported: fraction of centre-line pixels with styled ink within
            ``max(body_half_width, close_radius) + SCORE_TOLERANCE`` px (a line through a
            filled region without ink lowers it).
        stroke_like: the smaller of the fraction of the body within
            ``body_half_width + SCORE_TOLERANCE`` px of the line (near 1 for a body of about
            constant width along its line) and
            ``min(1, line_length / (MIN_ELONGATION * 2 * body_half_width))`` (a blob is short
            for its width).
        one_piece: fraction of the body's area in its largest 8-connected part (a
            decoration that did not close into one body, e.g. dots spaced wider than the
            closing, falls apart into pieces that each look like a short stroke). Glyphs
            made of several parts (i, j, %) score below 1 here by nature.
        body_half_width: median half width of the body, px.
        close_radius: the closing radius used, px.
    """

    ink_near_line: float
    line_supported: float
    stroke_like: float
    one_piece: float
    body_half_width: float
    close_radius: int

    @property
    def score(self) -> float:
        """The weakest of the four fractions."""
        return min(self.ink_near_line, self.line_supported, self.stroke_like, self.one_piece)


@dataclass(frozen=True)
class CentreLinePair:
    """A styled image's recovered plain image and what it was made from.

    Attributes:
        plain: ``(C, H, W)`` float32 plain ink in [0, 1], ink = 1, aligned with the styled.
        body: ``(H, W)`` bool stroke body.
        line: ``(H, W)`` bool centre line.
        score: consistency of the styled image with the assumption.
    """

    plain: np.ndarray
    body: np.ndarray
    line: np.ndarray
    score: PairScore


def _score(
    ink: np.ndarray, body: np.ndarray, line: np.ndarray, half: float, radius: int
) -> PairScore:
    if not line.any() or not ink.any():
        return PairScore(0.0, 0.0, 0.0, 0.0, half, radius)
    to_line = ndi.distance_transform_edt(~line)
    to_ink = ndi.distance_transform_edt(~ink)
    near = float((to_line[ink] <= half + SCORE_TOLERANCE).mean())
    supported = float((to_ink[line] <= max(half, radius) + SCORE_TOLERANCE).mean())
    length = float(line.sum())
    constant_width = float((to_line[body] <= half + SCORE_TOLERANCE).mean())
    elongation = length / max(MIN_ELONGATION * 2.0 * half, 1.0)
    stroke_like = min(1.0, constant_width, elongation)
    labels, n = ndi.label(body, structure=_EIGHT)
    one_piece = float(np.bincount(labels.ravel())[1:].max() / body.sum()) if n else 0.0
    return PairScore(near, supported, stroke_like, one_piece, half, radius)


def centre_line_pair(
    styled: np.ndarray,
    plain_width: float | Literal["body"],
    close_radius: int | Literal["auto"] = "auto",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> CentreLinePair:
    """Body, centre line, plain image and consistency score of one styled image.

    Args:
        styled: ``(C, H, W)`` or ``(H, W)`` styled ink in [0, 1], ink = 1.
        plain_width: plain stroke width in px, or ``"body"`` for twice the body's own
            median half width.
        close_radius: see :func:`stroke_body`.
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: prolong the line's ends to half the plain width from the body's end.
        threshold: ink binarisation level.

    Returns:
        The pair; ``plain`` has the shape of ``styled`` (every channel the same).
    """
    styled = np.asarray(styled, dtype=np.float32)
    ink = _plane(styled) > threshold
    radius = auto_close_radius(ink) if close_radius == "auto" else int(close_radius)
    body = stroke_body(styled, radius, max_hole_area, threshold=threshold)
    line = centre_line(body, spur_length, end_margin=None)
    dist = ndi.distance_transform_edt(np.pad(body, 1))[1:-1, 1:-1]
    half = float(np.median(dist[line])) if line.any() else 0.0
    width = 2.0 * half if plain_width == "body" else float(plain_width)
    width = max(width, 1.0)
    # The scores use the line prolonged to the body's very end, so they do not depend on the
    # plain width (which sets how far the drawn line is prolonged).
    reach = max(3, int(round(half)))
    full = _extend_ends(line, dist, 0.0, skip=reach, trace=reach) if line.any() else line
    if extend_ends and line.any():  # as centre_line(end_margin=width / 2), pruned only once
        line = _extend_ends(line, dist, width / 2, skip=reach, trace=reach)
    plane = draw_line(line, width)
    plain = np.broadcast_to(plane, styled.shape).copy() if styled.ndim == 3 else plane
    return CentreLinePair(plain, body, line, _score(ink, body, full, half, radius))


def plain_from_styled(
    styled: np.ndarray,
    plain_width: float | Literal["body"],
    close_radius: int | Literal["auto"] = "auto",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> np.ndarray:
    """The plain drawing of a decorated one: its stroke body's centre line at ``plain_width``.

    Args:
        styled: ``(C, H, W)`` or ``(H, W)`` styled ink in [0, 1], ink = 1.
        plain_width: plain stroke width in px (e.g. ``AILERON_WIDTH_AT_CAP_200`` scaled to
            the cap height), or ``"body"`` for the body's own median width.
        close_radius: see :func:`stroke_body`.
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: see :func:`centre_line_pair`.
        threshold: ink binarisation level.

    Returns:
        ``float32`` plain ink in [0, 1], ink = 1, of the shape of ``styled`` (same canvas,
        aligned pixel for pixel), with a 1 px antialiased edge.
    """
    return centre_line_pair(
        styled, plain_width, close_radius, max_hole_area, spur_length, extend_ends, threshold
    ).plain


def pair_glyphs(
    styled_images: Sequence[np.ndarray],
    plain_width: float | Literal["body", "median_body"],
    close_radius: int | Literal["auto", "font"] = "font",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> tuple[list[np.ndarray], list[PairScore]]:
    """Plain counterparts of a set of styled images (e.g. a decorative typeface's glyphs).

    Args:
        styled_images: ``(C, H, W)`` styled ink images in [0, 1], ink = 1.
        plain_width: plain stroke width in px; ``"body"``: each glyph's own body width;
            ``"median_body"``: the median body width over all glyphs (one width per font).
        close_radius: see :func:`stroke_body`; ``"auto"`` is decided per glyph; ``"font"``
            (default): the median of the glyphs' ``"auto"`` radii, one radius for the set
            (a decoration's gaps are the same in every glyph, but a single glyph can
            mislead the rule: a few uneven gaps, or a glyph whose arms are narrower).
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: see :func:`centre_line_pair`.
        threshold: ink binarisation level.

    Returns:
        ``(plains, scores)``: one plain image (shape of its styled image) and one
        :class:`PairScore` per input, in order. Drop glyphs whose ``score.score`` is low
        (e.g. below 0.8): their decoration does not follow the stroke.
    """
    radius: int | Literal["auto"]
    if close_radius == "font":
        radii = [
            auto_close_radius(_plane(styled) > threshold)
            for styled in styled_images
            if (_plane(styled) > threshold).any()
        ]
        radius = int(np.median(radii)) if radii else AUTO_MIN_RADIUS
    else:
        radius = close_radius
    width: float | Literal["body"]
    if plain_width == "median_body":
        halves = []
        for styled in styled_images:
            body = stroke_body(styled, radius, max_hole_area, threshold=threshold)
            if body.any():
                halves.append(body_half_width(body))
        width = 2.0 * float(np.median(halves)) if halves else 1.0
    else:
        width = plain_width
    plains, scores = [], []
    for styled in styled_images:
        pair = centre_line_pair(
            styled, width, radius, max_hole_area, spur_length, extend_ends, threshold
        )
        plains.append(pair.plain)
        scores.append(pair.score)
    return plains, scores
