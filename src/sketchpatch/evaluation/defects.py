"""Defect measures: knots at the patch period, lost ink, fragments, merged or missing
elements and broken joints, each against a known styled truth (or, where named, without one).

Images are ``(C, H, W)`` or ``(H, W)`` ink in [0, 1], ink = 1. Unless a function says
otherwise a pixel is *ink* above :data:`SOLID` (0.5): what reads as drawn, so that a grey
ghost of a line counts as lost. Distances are Euclidean, in px. Each measure has a self-check
in ``tests/test_defects.py`` that injects its defect into ground truths and shows that the
measure flags it while the clean truths pass.

- :func:`ink_recall`: share of the truth's ink with output ink within a pixel or two
  (lost lines, missing decoration), and the converse (ink where the truth has none).
- :func:`periodic_error`: error against the truth profiled by position modulo the grid
  stride, at every phase: knots made at the same place of every patch, wherever the cut is.
- :func:`fragments`: output pieces that touch none of the truth's ink, at any distance.
- :func:`small_pieces`: the truth-free count of small connected pieces (typefaces, user
  sketches); :func:`score_truth_free` gathers the truth-free measures.
- :func:`element_stats` / :func:`element_agreement`: the pieces a style draws off the stroke
  core (beads, barbs, ticks, the two lines of a double stroke) counted and sized against the
  truth's: merges lower the count, breaks raise it.
- :func:`joint_continuity`: ink recall around the sketch's junctions, corners and stroke ends.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from skimage.feature import structure_tensor
from skimage.morphology import skeletonize

from sketchpatch.evaluation.grey import to_grey
from sketchpatch.evaluation.seams import STRIDE
from sketchpatch.imaging.ink import ink_mask
from sketchpatch.imaging.strokes import estimate_stroke_width

SOLID = 0.5  # an ink pixel, for every measure here
_EIGHT = np.ones((3, 3), bool)  # 8-connected pieces
MIN_ELEMENT_AREA = 3  # element pieces smaller than this (px) are specks


def _mask(image: np.ndarray, what: str, like: np.ndarray | None = None) -> np.ndarray:
    mask = ink_mask(np.asarray(image), SOLID)
    if like is not None and mask.shape != like.shape:
        raise ValueError(f"{what}: image sizes differ, {mask.shape} vs {like.shape}")
    return mask


def _distance_to(mask: np.ndarray) -> np.ndarray:
    """Distance of every pixel to the nearest ``True`` pixel (inf when there is none)."""
    if not mask.any():
        return np.full(mask.shape, np.inf)
    return ndimage.distance_transform_edt(~mask)


def _width(sketch: np.ndarray | None, fallback: float = 1.0) -> float:
    if sketch is None:
        return fallback
    try:
        return float(estimate_stroke_width(to_grey(sketch)))
    except ValueError:  # no ink
        return fallback


# --------------------------------------------------------------------------- lost ink


def ink_recall(output: np.ndarray, truth: np.ndarray, reach: float = 2.0) -> dict[str, float]:
    """Share of the truth's ink pixels with output ink within ``reach`` px (``recall``), and
    of the output's ink pixels with truth ink within ``reach`` (``precision``).

    A lost line or a missing ornament lowers ``recall`` by its share of the truth's ink
    however thin it is; ink drawn where the truth has none lowers ``precision``. Both are 1
    for the truth itself, ``nan`` when the image they are shares of holds no ink.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        truth: the styled truth, same size.
        reach: radius in px (1-2: a slightly shifted line still counts, a missing one not).
    """
    gt = _mask(truth, "ink_recall")
    out = _mask(output, "ink_recall", gt)
    recall = float((_distance_to(out)[gt] <= reach).mean()) if gt.any() else math.nan
    precision = float((_distance_to(gt)[out] <= reach).mean()) if out.any() else math.nan
    return {"recall": recall, "precision": precision}


# --------------------------------------------------------------------------- knots


def _axis_weights(truth: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel, how much the truth's structure runs along x (crosses vertical grid lines)
    and along y, from its structure tensor: ``(along_x, along_y)``, each in [0, 1]."""
    arr, arc, acc = structure_tensor(truth, sigma=sigma, mode="constant", cval=0.0)
    total = arr + acc
    safe = np.where(total > 1e-12, total, 1.0)
    # strokes along x have their gradient along y: energy in arr (d/drow squared)
    along_x = np.where(total > 1e-12, arr / safe, 0.5)
    return along_x, 1.0 - along_x


def periodic_error(
    output: np.ndarray,
    truth: np.ndarray,
    stride: int = STRIDE,
    origin: tuple[int, int] = (0, 0),
    sigma: float = 1.0,
    near: int = 3,
) -> dict[str, float | list[float]]:
    """Error against the truth by position modulo the patch grid's stride.

    ``e = |G_sigma * output - G_sigma * truth|`` near ink (within ``near`` px of either).
    Phase ``k`` of the profile collects ``e`` at the columns ``origin_x + k + n * stride``
    weighted by how much the truth's strokes run along x there (they cross those columns),
    and at the rows ``origin_y + k + n * stride`` weighted by how much they run along y; the
    profile is that weighted mean over the same weights. A knot or jog made at the same place
    of every patch piles up at one phase wherever the stitcher cuts; errors that do not follow
    the grid spread evenly.

    Returns:
        ``profile`` (``stride`` values), ``mean`` (the mean error near ink), ``peak``
        (largest phase over the median phase: about 1-1.5 when the error ignores the grid;
        ``nan`` when there is no error at all) and ``phase`` of the peak.
    """
    gt, out = to_grey(truth), to_grey(output)
    if gt.shape != out.shape:
        raise ValueError(f"periodic_error: image sizes differ, {out.shape} vs {gt.shape}")
    err = np.abs(ndimage.gaussian_filter(out, sigma) - ndimage.gaussian_filter(gt, sigma))
    ink = (gt > SOLID) | (out > SOLID)
    region = ndimage.binary_dilation(ink, structure=_EIGHT, iterations=near)
    along_x, along_y = _axis_weights(gt, max(sigma, 1.5))
    sums, weights = np.zeros(stride), np.zeros(stride)
    rows, cols = np.indices(gt.shape)
    for pos, o, wmap in ((cols, origin[1], along_x), (rows, origin[0], along_y)):
        phase = (pos - o) % stride
        w = np.where(region, wmap, 0.0)
        sums += np.bincount(phase.ravel(), (w * err).ravel(), stride)
        weights += np.bincount(phase.ravel(), w.ravel(), stride)
    profile = np.divide(sums, weights, out=np.zeros(stride), where=weights > 0)
    med = float(np.median(profile))
    mean = float(err[region].mean()) if region.any() else 0.0
    peak = float(profile.max() / med) if med > 1e-9 else math.nan
    return {
        "profile": profile.tolist(),
        "mean": mean,
        "peak": peak,
        "phase": int(np.argmax(profile)),
    }


# --------------------------------------------------------------------------- fragments


def _pieces(
    output: np.ndarray, truth: np.ndarray, reach: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(labels, lone, sizes)`` of the output's 8-connected ink pieces: the label image, for
    each label (0 = paper) whether it is a piece that comes within ``reach`` px of none of
    the truth's ink, and each label's pixel count."""
    gt = _mask(truth, "fragments")
    out = _mask(output, "fragments", gt)
    labels, n = ndimage.label(out, structure=_EIGHT)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    if n == 0:
        return labels, np.zeros(1, bool), sizes
    close = _distance_to(gt) <= reach
    touches = ndimage.maximum(close, labels, np.arange(1, n + 1)) > 0
    return labels, np.concatenate([[False], ~touches]), sizes


def fragment_mask(output: np.ndarray, truth: np.ndarray, reach: float = 1.0) -> np.ndarray:
    """The ``(H, W)`` bool mask of the output's fragments: its connected ink pieces
    (8-connected, ink > 0.5 in ``(C, H, W)`` images in [0, 1], ink = 1) that come within
    ``reach`` px of none of the truth's ink."""
    labels, lone, _ = _pieces(output, truth, reach)
    return lone[labels]


def fragments(
    output: np.ndarray,
    truth: np.ndarray,
    stroke_width: float | None = None,
    reach: float = 1.0,
) -> dict[str, float]:
    """Connected pieces of the output's ink (8-connected) that come within ``reach`` px of
    none of the truth's ink, however near or far from the strokes they float
    (:func:`fragment_mask`).

    Returns:
        ``count``; ``area`` (their share of the output's ink); ``largest`` (px) and
        ``largest_w2`` (the largest in units of ``stroke_width`` squared, ``nan`` without a
        width). All 0 for the truth itself.
    """
    _, lone, sizes = _pieces(output, truth, reach)
    if not lone.any():
        return {"count": 0.0, "area": 0.0, "largest": 0.0, "largest_w2": 0.0}
    largest = float(sizes[lone].max())
    w2 = stroke_width**2 if stroke_width else math.nan
    return {
        "count": float(lone.sum()),
        "area": float(sizes[lone].sum() / sizes[1:].sum()),
        "largest": largest,
        "largest_w2": largest / w2 if stroke_width else math.nan,
    }


def small_pieces(
    image: np.ndarray, stroke_width: float, max_area_w2: float = 4.0
) -> dict[str, float]:
    """Truth-free: connected ink pieces (8-connected) smaller than ``max_area_w2`` stroke
    widths squared: the dashes, specks and little squares a model scatters around strokes
    (a plain sketch has about none; a style of separate dots has its own count, so compare
    with the exemplar's or the truth's).

    Returns:
        ``count`` and ``ink_share`` (their share of all ink).
    """
    mask = _mask(image, "small_pieces")
    labels, n = ndimage.label(mask, structure=_EIGHT)
    if n == 0:
        return {"count": 0.0, "ink_share": 0.0}
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    small = sizes[sizes < max_area_w2 * stroke_width**2]
    return {"count": float(small.size), "ink_share": float(small.sum() / mask.sum())}


# --------------------------------------------------------------------------- elements


def _core(sketch: np.ndarray, width: float, core: float) -> np.ndarray:
    """Pixels within ``core * width`` of the sketch's skeleton."""
    skeleton = skeletonize(_mask(sketch, "element_stats"))
    return _distance_to(skeleton) <= core * width


def element_stats(
    image: np.ndarray,
    sketch: np.ndarray,
    core: float = 0.75,
    min_area: int = MIN_ELEMENT_AREA,
    stroke_width: float | None = None,
) -> dict[str, float]:
    """The pieces of ink a style draws off the stroke's core.

    The ink within ``core`` stroke widths of the sketch's skeleton is removed; what is left
    falls apart into the style's elements as seen from the line: two caps per bead, four arms
    per barb cross, two halves per tick, the two lines of a double stroke. Merged beads join
    caps (fewer pieces), missing ones drop them, a broken line splits (more pieces).

    Args:
        image: styled ink (an output or a truth).
        sketch: the plain drawing it decorates, same size.
        core: half-width of the removed core, in stroke widths.
        min_area: pieces smaller than this (px) are ignored as specks.
        stroke_width: the sketch's stroke width, estimated when None.

    Returns:
        ``count``, ``median_area`` (px) and ``area_cv`` (std / mean of the areas; 0 for none).
    """
    width = stroke_width or _width(sketch)
    return _piece_stats(image, _core(sketch, width, core), min_area)


def _piece_stats(image: np.ndarray, core: np.ndarray, min_area: int) -> dict[str, float]:
    """:func:`element_stats` of ``image`` with the core mask ``core`` already drawn."""
    mask = _mask(image, "element_stats", core) & ~core
    labels, n = ndimage.label(mask, structure=_EIGHT)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)[1:]
    sizes = sizes[sizes >= min_area].astype(np.float64)
    if sizes.size == 0:
        return {"count": 0.0, "median_area": 0.0, "area_cv": 0.0}
    return {
        "count": float(sizes.size),
        "median_area": float(np.median(sizes)),
        "area_cv": float(sizes.std() / sizes.mean()),
    }


def element_agreement(
    output: np.ndarray,
    truth: np.ndarray,
    sketch: np.ndarray,
    core: float = 0.75,
    stroke_width: float | None = None,
) -> dict[str, float]:
    """:func:`element_stats` of the output against the truth's (``stroke_width``: the
    sketch's, estimated when None).

    Returns:
        ``count_ratio`` (output count / truth count; 1 = as many elements),
        ``count_error`` (``|count_ratio - 1|``), ``size_ratio`` (median areas) and
        ``cv_excess`` (output area spread minus the truth's); ``nan`` when the truth has no
        elements.
    """
    removed = _core(sketch, stroke_width or _width(sketch), core)
    got = _piece_stats(output, removed, MIN_ELEMENT_AREA)
    want = _piece_stats(truth, removed, MIN_ELEMENT_AREA)
    if want["count"] == 0:
        return dict.fromkeys(("count_ratio", "count_error", "size_ratio", "cv_excess"), math.nan)
    ratio = got["count"] / want["count"]
    return {
        "count_ratio": ratio,
        "count_error": abs(ratio - 1.0),
        "size_ratio": got["median_area"] / want["median_area"],
        "cv_excess": got["area_cv"] - want["area_cv"],
    }


# --------------------------------------------------------------------------- joints


def joint_points(
    sketch: np.ndarray, stroke_width: float | None = None, min_coherence: float = 0.4
) -> np.ndarray:
    """Skeleton pixels of a plain sketch at stroke ends, junctions and sharp corners.

    Ends have one skeleton neighbour, junctions three or more; corners are where the
    sketch's structure tensor (integration std = the stroke width) loses its single
    direction (coherence below ``min_coherence``).

    Returns:
        ``(H, W)`` bool mask.
    """
    mask = _mask(sketch, "joint_points")
    skeleton = skeletonize(mask)
    if not skeleton.any():
        return skeleton
    width = stroke_width or _width(sketch)
    neighbours = ndimage.convolve(skeleton.astype(np.int32), _EIGHT.astype(np.int32)) - 1
    ends_or_junctions = skeleton & ((neighbours == 1) | (neighbours >= 3))
    arr, arc, acc = structure_tensor(
        mask.astype(np.float64), sigma=max(2.0, width), mode="constant", cval=0.0
    )
    trace = arr + acc
    aniso = np.sqrt((acc - arr) ** 2 + 4 * arc**2)
    corner = skeleton & (aniso < min_coherence * np.maximum(trace, 1e-12))
    return ends_or_junctions | corner


def joint_continuity(
    output: np.ndarray,
    truth: np.ndarray,
    sketch: np.ndarray,
    reach: float = 2.0,
    radius: float = 2.5,
    broken_below: float = 0.9,
    stroke_width: float | None = None,
) -> dict[str, float]:
    """Ink recall (:func:`ink_recall`) of the truth around the sketch's joints
    (``stroke_width``: the sketch's, estimated when None).

    :func:`joint_points` within a stroke width of each other form one joint; the truth's ink
    within ``radius`` stroke widths of a joint is its window, and each window's recall is
    measured at ``reach`` px.

    Returns:
        ``recall`` (over the union of the windows), ``worst`` (the lowest window), ``broken``
        (windows below ``broken_below``) and ``joints``; ``nan`` recall without joints.
    """
    gt = _mask(truth, "joint_continuity")
    out = _mask(output, "joint_continuity", gt)
    width = stroke_width or _width(sketch)
    points = joint_points(sketch, width)
    grown = ndimage.binary_dilation(points, structure=_EIGHT, iterations=max(1, round(width)))
    clusters, n = ndimage.label(grown, structure=_EIGHT)
    hit = _distance_to(out) <= reach
    union = np.zeros_like(gt)
    local = []
    for k in range(1, n + 1):
        window = gt & (_distance_to(points & (clusters == k)) <= radius * width)
        if window.any():
            local.append(float(hit[window].mean()))
            union |= window
    if not local:
        return {"recall": math.nan, "worst": math.nan, "broken": 0.0, "joints": float(n)}
    return {
        "recall": float(hit[union].mean()),
        "worst": min(local),
        "broken": float(sum(r < broken_below for r in local)),
        "joints": float(len(local)),
    }


# --------------------------------------------------------------------------- all


def score_defects(
    output: np.ndarray,
    truth: np.ndarray,
    sketch: np.ndarray,
    stride: int = STRIDE,
    origin: tuple[int, int] = (0, 0),
) -> dict[str, float]:
    """Every defect measure of one output against its truth, as one flat dict.

    Keys: ``recall_1px``, ``recall_2px``, ``precision_2px``, ``knot_peak``, ``knot_error``,
    ``fragments``, ``fragment_area``, ``fragment_largest_w2``, ``small_pieces``,
    ``small_pieces_truth``, ``element_ratio``, ``element_error``, ``element_cv_excess``,
    ``joint_recall``, ``joint_worst``, ``joints_broken``.
    """
    width = _width(sketch)
    near, strict = ink_recall(output, truth, 2.0), ink_recall(output, truth, 1.0)
    knots = periodic_error(output, truth, stride, origin)
    frag = fragments(output, truth, width)
    elements = element_agreement(output, truth, sketch, stroke_width=width)
    joints = joint_continuity(output, truth, sketch, stroke_width=width)
    return {
        "recall_1px": strict["recall"],
        "recall_2px": near["recall"],
        "precision_2px": near["precision"],
        "knot_peak": knots["peak"],
        "knot_error": knots["mean"],
        "fragments": frag["count"],
        "fragment_area": frag["area"],
        "fragment_largest_w2": frag["largest_w2"],
        "small_pieces": small_pieces(output, width)["count"],
        "small_pieces_truth": small_pieces(truth, width)["count"],
        "element_ratio": elements["count_ratio"],
        "element_error": elements["count_error"],
        "element_cv_excess": elements["cv_excess"],
        "joint_recall": joints["recall"],
        "joint_worst": joints["worst"],
        "joints_broken": joints["broken"],
    }


def score_truth_free(
    output: np.ndarray, sketch: np.ndarray, stroke_width: float | None = None
) -> dict[str, float]:
    """The defect measures that need no styled truth (typefaces, a user's own style).

    ``output`` and ``sketch`` (its plain input) share a size; ``stroke_width`` is the plain
    stroke's width in px at that size (measured from ``sketch`` when None).

    Keys: ``small_pieces`` and ``small_ink`` (count and ink share of pieces under 4 stroke
    widths squared, :func:`small_pieces`; a plain sketch has about none), ``detached``,
    ``detached_area``, ``detached_largest_w2`` (output pieces that come within one stroke
    width of none of the sketch's ink, :func:`fragments` with the sketch as the truth: a
    strict reach, where the older spurious-ink measure allows four; every built-in style's
    truth has none).
    """
    width = stroke_width or _width(sketch)
    pieces = small_pieces(output, width)
    lone = fragments(output, sketch, width, reach=width)
    return {
        "small_pieces": pieces["count"],
        "small_ink": pieces["ink_share"],
        "detached": lone["count"],
        "detached_area": lone["area"],
        "detached_largest_w2": lone["largest_w2"],
    }
