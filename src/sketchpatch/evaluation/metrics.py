"""Weight-free quality metrics for stylized sketches.

Every metric takes internal ink images: ``float32`` arrays ``(C, H, W)`` (or ``(H, W)``) in
``[0, 1]`` with ink = 1 and paper = 0. Multi-channel images are reduced to one grey ink
channel by their channel maximum. A pixel counts as ink above
:data:`sketchpatch.imaging.ink.INK_THRESHOLD` (50 / 255, the reference cropping threshold).

The metrics put numbers on what the paper's comparisons judge by eye (Sec. 4.2, 4.3):

- :func:`seam_visibility`: are the patch borders visible?
- :func:`content_preservation`: is the sketch's geometry kept, without stray ink?
- :func:`style_distance`: do the local patches look like the exemplar's?
- :func:`ground_truth_similarity`: how close is the output to a known styled target?
- :func:`orientation_consistency`: does the ornament keep one orientation along strokes?

:func:`score_all` runs every metric that the given images allow. The seam and style metrics
live in :mod:`sketchpatch.evaluation.seams` and :mod:`sketchpatch.evaluation.style` and are
importable from here too.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from skimage.feature import structure_tensor
from skimage.metrics import structural_similarity
from skimage.morphology import skeletonize

from sketchpatch.evaluation.defects import score_defects
from sketchpatch.evaluation.grey import to_grey
from sketchpatch.evaluation.seams import (
    STRIDE,
    profile_peak,
    seam_excess,
    seam_positions,
    seam_profile,
    seam_visibility,
)
from sketchpatch.evaluation.style import ink_patches, sliced_wasserstein, style_distance
from sketchpatch.imaging.ink import INK_THRESHOLD
from sketchpatch.imaging.strokes import estimate_stroke_width
from sketchpatch.quilting.grid import OVERLAP

__all__ = [
    "STRIDE",
    "content_preservation",
    "ground_truth_similarity",
    "ink_patches",
    "orientation_consistencies",
    "orientation_consistency",
    "profile_peak",
    "score_all",
    "seam_excess",
    "seam_positions",
    "seam_profile",
    "seam_visibility",
    "sliced_wasserstein",
    "stroke_width",
    "style_distance",
    "to_grey",
]


def _same_shape(a: np.ndarray, b: np.ndarray, what: str) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{what}: image sizes differ, {a.shape} vs {b.shape}")


def stroke_width(sketch: np.ndarray) -> float:
    """Typical stroke width of a sketch in px, ``nan`` when it holds no ink.

    :func:`sketchpatch.imaging.strokes.estimate_stroke_width`: twice the median distance to paper
    over the skeleton of the (2x upsampled, binarised at 0.5) strokes, at least 1.

    Args:
        sketch: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
    """
    grey = to_grey(sketch)
    try:
        return float(estimate_stroke_width(grey))
    except ValueError:  # no pixel above the measuring threshold
        return math.nan


# --------------------------------------------------------------------------- content


def content_preservation(
    output: np.ndarray,
    sketch: np.ndarray,
    tolerance: float | None = None,
    spurious_distance: float | None = None,
) -> dict[str, float]:
    """Does the output keep the sketch's strokes, and only them?

    Definitions, with ``w`` = :func:`stroke_width` of the sketch:

    - ``coverage``: fraction of the sketch's skeleton pixels that have an output ink pixel
      within ``tolerance`` px (Euclidean; default ``max(1.5, 1.5 * w)``, loose enough for
      decorations that replace or flank the stroke).
    - ``spurious``: fraction of the output's ink pixels farther than ``spurious_distance`` px
      (default ``max(4, 4 * w)``) from every sketch ink pixel; 0 when the output holds no ink.
    - ``score``: ``coverage * (1 - spurious)``.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        sketch: the plain input, same size.
        tolerance: coverage radius in px, default from the stroke width.
        spurious_distance: distance in px beyond which output ink is spurious.

    Returns:
        ``{"coverage", "spurious", "score"}``; all ``nan`` when the sketch holds no ink.
    """
    out, sk = to_grey(output), to_grey(sketch)
    _same_shape(out, sk, "content_preservation")
    sk_mask, out_mask = sk > INK_THRESHOLD, out > INK_THRESHOLD
    if not sk_mask.any():
        return {"coverage": math.nan, "spurious": math.nan, "score": math.nan}
    width = stroke_width(sk)
    width = 1.0 if math.isnan(width) else width  # ink too faint to measure
    tolerance = max(1.5, 1.5 * width) if tolerance is None else float(tolerance)
    far = max(4.0, 4.0 * width) if spurious_distance is None else float(spurious_distance)
    skeleton = skeletonize(sk_mask)
    if out_mask.any():
        to_out = ndimage.distance_transform_edt(~out_mask)
        coverage = float((to_out[skeleton] <= tolerance).mean())
        to_sketch = ndimage.distance_transform_edt(~sk_mask)
        spurious = float((to_sketch[out_mask] > far).mean())
    else:
        coverage, spurious = 0.0, 0.0
    return {"coverage": coverage, "spurious": spurious, "score": coverage * (1.0 - spurious)}


# --------------------------------------------------------------------------- ground truth


def ground_truth_similarity(
    output: np.ndarray, truth: np.ndarray, sigma: float = 2.0
) -> dict[str, float]:
    """Similarity of an output to a known styled target of the same size.

    Definitions (on grey ink):

    - ``blur_l1``: ``mean |G_sigma * output - G_sigma * truth|`` with a Gaussian of std
      ``sigma`` px (paper outside the image): tolerant to small phase shifts of the pattern;
      0 is identical, lower is better.
    - ``ssim``: ``skimage.metrics.structural_similarity(output, truth, data_range=1)``
      (7 x 7 uniform windows); 1 is identical, higher is better.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        truth: target ink, same size (at least 7 x 7).
        sigma: blur std in px.
    """
    out, gt = to_grey(output), to_grey(truth)
    _same_shape(out, gt, "ground_truth_similarity")
    blurred = [ndimage.gaussian_filter(x, sigma, mode="constant") for x in (out, gt)]
    blur_l1 = float(np.abs(blurred[0] - blurred[1]).mean())
    ssim = float(structural_similarity(out, gt, data_range=1.0))
    return {"blur_l1": blur_l1, "ssim": ssim}


# --------------------------------------------------------------------------- orientation


def _doubled_angle(grey: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """Structure tensor as ``z = (Acc - Arr) + 2i Arc`` and its trace ``Arr + Acc``.

    ``arg z`` is twice the dominant gradient angle, ``|z| = lambda1 - lambda2`` its
    anisotropy energy (sign-free, so opposite edges of a stroke agree).
    """
    arr, arc, acc = structure_tensor(grey, sigma=sigma, mode="constant", cval=0.0)
    return (acc - arr) + 2j * arc, arr + acc


def orientation_consistency(
    output: np.ndarray,
    sketch: np.ndarray,
    sigma: float | None = None,
    stroke_sigma: float | None = None,
    min_coherence: float = 0.5,
    relative: bool = True,
) -> float:
    """Consistency of the ornament's orientation relative to the local stroke direction
    (``relative=False``: to the image axes); one of :func:`orientation_consistencies`."""
    pair = orientation_consistencies(output, sketch, sigma, stroke_sigma, min_coherence)
    return pair[0] if relative else pair[1]


def orientation_consistencies(
    output: np.ndarray,
    sketch: np.ndarray,
    sigma: float | None = None,
    stroke_sigma: float | None = None,
    min_coherence: float = 0.5,
) -> tuple[float, float]:
    """Consistency of the ornament's orientation relative to the local stroke direction,
    and to the image axes, from one pass over the structure tensors.

    Definition: ``z_o`` is the output's structure tensor (integration std ``sigma``, default
    ``max(1.5, w / 2)`` with ``w`` = :func:`stroke_width` of the sketch) written as a doubled
    angle ``(Acc - Arr) + 2i Arc = (lambda1 - lambda2) e^{2i theta}``, and ``z_s`` the same for
    the sketch (``stroke_sigma``, default ``max(2, w)``), which gives the stroke direction. At
    the sketch's skeleton pixels where the stroke is well defined (coherence
    ``|z_s| / trace >= min_coherence``, so junctions and blobs are left out), the relative
    doubled angle ``2 theta_o - 2 theta_s`` is collected with weight ``|z_o|``. The metric is
    the weighted mean resultant length ``|sum z_o conj(z_s) / |z_s|| / sum |z_o|`` in [0, 1]:
    1 when the ornament keeps one angle relative to the stroke everywhere, near 0 when it
    flips at random. The second value leaves the stroke direction out
    (``|sum z_o| / sum |z_o|`` over the same pixels): the consistency of one global pattern
    angle, for styles such as engraving hatching that keep a fixed angle on the page.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        sketch: the plain input, same size.
        sigma: integration std (px) of the output's structure tensor.
        stroke_sigma: integration std (px) of the sketch's structure tensor.
        min_coherence: minimal stroke coherence of a sampled skeleton pixel.

    Returns:
        ``(relative to the strokes, to the image axes)``, each ``nan`` when the output has
        no oriented structure on the strokes (e.g. blank) or the sketch has no usable stroke.
    """
    out, sk = to_grey(output), to_grey(sketch)
    _same_shape(out, sk, "orientation_consistency")
    sk_mask = sk > INK_THRESHOLD
    if not sk_mask.any() or not (out > INK_THRESHOLD).any():
        return math.nan, math.nan
    width = stroke_width(sk)
    width = 1.0 if math.isnan(width) else width  # ink too faint to measure
    sigma = max(1.5, width / 2) if sigma is None else float(sigma)
    stroke_sigma = max(2.0, width) if stroke_sigma is None else float(stroke_sigma)
    z_s, trace_s = _doubled_angle(sk_mask.astype(np.float64), stroke_sigma)
    z_o, _ = _doubled_angle(out, sigma)
    skeleton = skeletonize(sk_mask)
    mag_s = np.abs(z_s)
    keep = skeleton & (mag_s >= min_coherence * np.maximum(trace_s, 1e-12)) & (mag_s > 0)
    if not keep.any():
        return math.nan, math.nan
    total = float(np.abs(z_o[keep]).sum())
    if total <= 1e-12:
        return math.nan, math.nan
    rel = z_o[keep] * np.conj(z_s[keep]) / mag_s[keep]
    return float(abs(rel.sum()) / total), float(abs(z_o[keep].sum()) / total)


# --------------------------------------------------------------------------- all


def score_all(
    output: np.ndarray,
    sketch: np.ndarray,
    exemplar: np.ndarray | None = None,
    truth: np.ndarray | None = None,
    stride: int = STRIDE,
    overlap: int = OVERLAP,
    origin: tuple[int, int] = (0, 0),
    style_kwargs: dict | None = None,
    sigma: float = 2.0,
    seam_cut: int | None = None,
) -> dict[str, float]:
    """Every metric that the given images allow, as one flat dict.

    Keys: ``seam_visibility``, ``seam_peak`` (cut-independent, :func:`seam_profile`),
    ``content_coverage``, ``content_spurious``, ``content_score``,
    ``orientation_consistency`` (relative to the strokes), ``orientation_global`` (the same
    in image axes, ``relative=False``); with an exemplar ``style_distance``; with a ground truth
    ``gt_blur_l1``, ``gt_ssim``, ``seam_excess`` (:func:`seam_excess`) and the defect measures
    of :func:`sketchpatch.evaluation.defects.score_defects`. ``output``,
    ``sketch`` and ``truth`` must share a size.

    Args:
        output: ``(C, H, W)`` ink in [0, 1], ink = 1.
        sketch: the plain input of the same size.
        exemplar: styled exemplar (any size) or None.
        truth: styled ground truth of the output's size or None.
        stride, overlap, origin: the patch grid, see :func:`seam_visibility`.
        style_kwargs: extra arguments of :func:`style_distance`.
        sigma: blur std of :func:`ground_truth_similarity`.
        seam_cut: seam offset from a patch edge (:func:`seam_visibility`'s ``cut``).
    """
    scores = {"seam_visibility": seam_visibility(output, stride, overlap, origin, seam_cut)}
    profile = seam_profile(output, stride, origin)
    scores["seam_peak"] = profile_peak(profile)
    content = content_preservation(output, sketch)
    scores.update({f"content_{k}": v for k, v in content.items()})
    relative, on_page = orientation_consistencies(output, sketch)
    scores["orientation_consistency"], scores["orientation_global"] = relative, on_page
    if exemplar is not None:
        scores["style_distance"] = style_distance(output, exemplar, **(style_kwargs or {}))
    if truth is not None:
        gt = ground_truth_similarity(output, truth, sigma)
        scores.update({f"gt_{k}": v for k, v in gt.items()})
        scores["seam_excess"] = seam_excess(profile, seam_profile(truth, stride, origin))
        scores.update(score_defects(output, truth, sketch, stride, origin))
    return scores
