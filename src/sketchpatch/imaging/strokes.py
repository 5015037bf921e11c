"""Stroke weight: measure it and change it by morphology or by resampling the drawing.

All images follow the package convention: ``float32`` in ``[0, 1]``, ink = 1, paper = 0,
shaped ``(C, H, W)`` or ``(H, W)``.
"""

from __future__ import annotations

import math

import numpy as np

# Inference-time binarisation level of the reference pipeline (175 on the ink image).
ADJUST_THRESHOLD = 175 / 255

# The width is measured on a 2x bilinear upsampling of the drawing, which halves the one-pixel
# quantisation of distances on the binarised image. Calibration on antialiased straight lines
# of width 3..20 px at angles 0..90 degrees and random sub-pixel offsets: the mean overshoot
# of 2 * distance-to-paper at skeleton pixels is below 0.01 px (worst single line 0.7 px),
# so the correction is zero; aliased (binary) lines read about 0.4 px thin.
_MEASURE_UPSAMPLING = 2
_WIDTH_CORRECTION = 0.0

# 3 x 3 footprints, alternated by the morphology (4- then 8-connected growth)
_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)
_SQUARE = np.ones((3, 3), bool)


def _as_2d(ink: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` or ``(H, W)`` -> ``(H, W)`` (channel maximum)."""
    if ink.ndim == 3:
        return ink.max(axis=0)
    if ink.ndim != 2:
        raise ValueError(f"expected a (C, H, W) or (H, W) array, got shape {ink.shape}")
    return ink


def estimate_stroke_width(ink: np.ndarray, threshold: float = 0.5) -> float:
    """Typical stroke width of a line drawing, in pixels.

    The drawing is upsampled 2x (bilinear), binarised, skeletonized, and the median over
    skeleton pixels of twice the Euclidean distance to the nearest paper pixel is taken, minus
    a calibration offset (zero at this upsampling), so that an antialiased straight line
    ``w`` px wide gives ``w`` within about half a pixel.

    Args:
        ink: ``(C, H, W)`` or ``(H, W)`` array in [0, 1], ink = 1.
        threshold: a pixel is ink when its value (channel maximum) exceeds this.

    Returns:
        The estimated width in pixels (at least 1.0).

    Raises:
        ValueError: when no pixel is above ``threshold``.
    """
    from scipy import ndimage as ndi  # imported on use: keeps it off a plain call's start-up
    from skimage.morphology import skeletonize

    plane = np.asarray(_as_2d(ink), dtype=np.float32)
    if not (plane > threshold).any():
        raise ValueError("image holds no ink")
    # Pad so that ink touching the border still sees paper beyond it.
    plane = np.pad(plane, 1)
    up = ndi.zoom(plane, _MEASURE_UPSAMPLING, order=1, grid_mode=True, mode="grid-constant")
    mask = up > threshold
    if not mask.any():  # a lone faint pixel can vanish under interpolation
        mask = np.kron(plane > threshold, np.ones((_MEASURE_UPSAMPLING,) * 2, dtype=bool))
    skeleton = skeletonize(mask)
    dist = ndi.distance_transform_edt(mask)
    width = 2.0 * float(np.median(dist[skeleton])) / _MEASURE_UPSAMPLING - _WIDTH_CORRECTION
    return max(width, 1.0)


def adjust_stroke_weight(
    ink: np.ndarray,
    iterations: int,
    threshold: float = ADJUST_THRESHOLD,
    soft: bool = True,
) -> np.ndarray:
    """Thicken (``iterations > 0``) or thin (``iterations < 0``) the strokes of a drawing.

    Each iteration grows or shrinks every stroke by about one pixel on each side, i.e. changes
    the width by about 2 px. Iterations alternate a 3x3 cross and a 3x3 square structuring
    element (cross first), which approximates a disk: a cross alone grows 45 degree strokes
    by only ~0.7 px per side, a square alone by ~1.4 px.

    With ``soft=True`` (default) the antialiased image itself goes through *grey* morphology
    (running minimum / maximum over the same elements). Thresholding the result at any level
    gives exactly the binary erosion / dilation of the input thresholded at that level, so the
    strokes move like binary morphology while edges keep their soft antialiased ramp. With
    ``soft=False`` the input is binarised at ``threshold`` first and a ``{0, 1}`` image is
    returned. Strokes thinner than about ``2 * |iterations|`` px vanish under erosion.

    Args:
        ink: ``(C, H, W)`` or ``(H, W)`` array in [0, 1], ink = 1. Each channel is processed
            on its own.
        iterations: signed number of iterations; 0 returns a copy.
        threshold: binarisation level, used only when ``soft=False``.
        soft: grey morphology on the antialiased image instead of binary morphology.

    Returns:
        ``float32`` array of the same shape as ``ink``, values in [0, 1], ink = 1.
    """
    from scipy import ndimage as ndi

    out = np.array(ink, dtype=np.float32, copy=True)
    if out.ndim not in (2, 3):
        raise ValueError(f"expected a (C, H, W) or (H, W) array, got shape {out.shape}")
    planes = out if out.ndim == 3 else out[None]
    if not soft:
        planes[...] = (planes > threshold).astype(np.float32)
    if iterations == 0:
        return out
    grow = iterations > 0
    for c in range(planes.shape[0]):
        plane = planes[c]
        for i in range(abs(iterations)):
            footprint = _CROSS if i % 2 == 0 else _SQUARE
            if grow:
                plane = ndi.grey_dilation(plane, footprint=footprint, mode="constant", cval=0.0)
            else:
                plane = ndi.grey_erosion(plane, footprint=footprint, mode="constant", cval=0.0)
        planes[c] = plane
    return out


def iterations_to_match(sketch_width: float, target_width: float) -> int:
    """Signed iteration count for :func:`adjust_stroke_weight` that moves one width to another.

    Each iteration changes the width by about 2 px, so the count is
    ``(target_width - sketch_width) / 2`` rounded to the nearest integer; exact halves are
    rounded toward zero (the smaller change wins). Positive = dilate, negative = erode.

    Args:
        sketch_width: current stroke width in px (> 0).
        target_width: wanted stroke width in px (> 0).

    Returns:
        The signed number of iterations (0 when the widths differ by at most 1 px).

    Raises:
        ValueError: when a width is not positive.
    """
    if not (sketch_width > 0 and target_width > 0):
        raise ValueError(
            f"widths must be positive, got sketch={sketch_width}, target={target_width}"
        )
    half_diff = (target_width - sketch_width) / 2.0
    count = max(math.ceil(abs(half_diff) - 0.5), 0)
    return count if half_diff > 0 else -count


# stroke.adjust=auto: morphology while the training width / sketch width ratio lies in
# [SCALE_BELOW, SCALE_ABOVE] (a few px of dilation or erosion keep a drawing's details), resampling
# outside it (dilating a 7 px sketch to 40 px glyph strokes merges its details, eroding a wide one
# breaks thin parts). Chosen by measurement: experiments/typefaces/unpaired_typeface/README.md.
SCALE_BELOW = 0.67
SCALE_ABOVE = 1.5


def resample(ink: np.ndarray, scale: float) -> np.ndarray:
    """Resize a drawing by ``scale`` (antialiased: Gaussian prefilter when shrinking, bilinear).

    Args:
        ink: ``(C, H, W)`` float in [0, 1], ink = 1.
        scale: size factor (> 0); the output is ``round(H * scale)`` x ``round(W * scale)``.

    Returns:
        ``(C, H', W')`` float32 in [0, 1], ink = 1.
    """
    if not scale > 0:
        raise ValueError(f"scale must be positive, got {scale}")
    shape = (max(1, round(ink.shape[-2] * scale)), max(1, round(ink.shape[-1] * scale)))
    return resize_to(ink, shape)


def resize_to(ink: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Resize a ``(C, H, W)`` drawing (ink = 1, [0, 1]) to ``(C, *shape)``, antialiased."""
    from skimage.transform import resize

    shrink = shape[0] < ink.shape[-2] or shape[1] < ink.shape[-1]
    out = resize(
        np.asarray(ink, dtype=np.float32),
        (ink.shape[0], *shape),
        order=1,
        mode="constant",
        cval=0.0,
        anti_aliasing=shrink,
        preserve_range=True,
    )
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def match_mode(adjust: str, sketch_width: float, target_width: float) -> str:
    """``"scale"`` or ``"morphology"`` for ``stroke.adjust`` = ``"auto"``, ``"scale"`` or
    ``"morphology"``: auto resamples when ``target_width / sketch_width`` is outside
    [:data:`SCALE_BELOW`, :data:`SCALE_ABOVE`]."""
    if adjust in ("scale", "morphology"):
        return adjust
    ratio = target_width / sketch_width
    return "morphology" if SCALE_BELOW <= ratio <= SCALE_ABOVE else "scale"
