"""Seam metrics: does the patch grid show in a stylized sketch?

:func:`seam_visibility` measures the oriented intensity step across the grid's seam lines
against the same step elsewhere; :func:`seam_profile` gives that step for every phase of the
grid, :func:`profile_peak` and :func:`seam_excess` turn a profile into one number. Images are
``(C, H, W)`` or ``(H, W)`` ink in [0, 1], ink = 1.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.feature import structure_tensor

from sketchpatch.evaluation.grey import to_grey
from sketchpatch.imaging.ink import INK_THRESHOLD
from sketchpatch.quilting.grid import OVERLAP, PATCH_SIZE

# The quilting grid (paper Sec. 3.3): stride 48 = patch 64 - overlap 16.
STRIDE = PATCH_SIZE - OVERLAP


def seam_positions(
    size: int,
    stride: int = STRIDE,
    overlap: int = OVERLAP,
    origin: int = 0,
    cut: int | None = None,
) -> np.ndarray:
    """Seam lines along one axis of a patch grid.

    Patch ``k`` covers ``[origin + k * stride, origin + k * stride + stride + overlap)``. The
    stitcher pastes each patch leaving out half of the overlap it shares with a neighbour
    translated before it (reference: 8 of 16 px), so the cut between patches ``k - 1`` and
    ``k`` lies at ``origin + k * stride + cut`` with ``cut = overlap // 2`` (k >= 1). A line at
    position ``p`` is the boundary between pixel rows (or columns) ``p - 1`` and ``p``; only
    ``1 <= p <= size - 1`` are kept.

    Args:
        size: image height (rows) or width (columns).
        stride: grid stride in px.
        overlap: overlap of neighbouring patches in px.
        origin: first patch's top (or left) edge in image coordinates, may be negative.
        cut: seam offset from a patch's edge; default ``overlap // 2``; 0 for patches pasted
            whole over their predecessors.

    Returns:
        ``int64`` array of seam line positions.
    """
    first = origin + stride + (overlap // 2 if cut is None else cut)
    k0 = max(0, -((first - 1) // stride))  # smallest k >= 0 with first + k * stride >= 1
    pos = first + stride * np.arange(k0, k0 + size // stride + 2)
    return pos[(pos >= 1) & (pos <= size - 1)].astype(np.int64)


def _control_positions(size: int, stride: int, seam: int) -> np.ndarray:
    """Lines at least ``stride / 4`` (circularly, in grid phase) from every seam line."""
    pos = np.arange(1, size)
    phase = (pos - seam) % stride
    dist = np.minimum(phase, stride - phase)
    return pos[dist >= stride / 4]


def _line_steps(
    grey: np.ndarray,
    tensor: tuple[np.ndarray, np.ndarray, np.ndarray],
    near: np.ndarray,
    cols: np.ndarray,
    max_shift: float,
    straight_run: int,
) -> tuple[float, int]:
    """Sum and count of oriented steps across vertical lines ``cols`` (see seam_visibility).

    Args:
        grey: ``(H, W)`` grey ink.
        tensor: its structure tensor ``(Arr, Arc, Acc)``.
        near: ``(H, W)`` bool, True where ink is near.
        cols: line positions; line ``p`` lies between columns ``p - 1`` and ``p``.
        max_shift: largest row shift (px) of the local direction over one column.
        straight_run: along-line window (px) of the opening that removes straight edges.
    """
    if cols.size == 0:
        return 0.0, 0
    arr, arc, acc = (0.5 * (t[:, cols] + t[:, cols - 1]) for t in tensor)  # (H, n) each
    # Dominant gradient angle phi from the column axis towards the row axis; the local
    # pattern runs perpendicular to it, i.e. it moves dy = -cot(phi) rows per column.
    phi = 0.5 * np.arctan2(2.0 * arc, acc - arr)
    sin = np.sin(phi)
    safe = np.where(np.abs(sin) < 1e-6, 1e-6, sin)
    dy = np.clip(-np.cos(phi) / safe, -max_shift, max_shift)
    dy[arr + acc < 1e-9] = 0.0  # flat: compare straight across
    rows = np.arange(grey.shape[0], dtype=np.float64)[:, None] + np.zeros(cols.size)
    before = np.broadcast_to(cols - 1, rows.shape).astype(np.float64)
    left = ndimage.map_coordinates(grey, [rows - dy / 2, before], order=1, mode="nearest")
    right = ndimage.map_coordinates(grey, [rows + dy / 2, before + 1], order=1, mode="nearest")
    step = np.abs(right - left)  # (H, n)
    if straight_run > 1:  # drop long straight edges lying along the line (strokes, not seams)
        step = step - ndimage.grey_opening(step, size=(straight_run, 1), mode="nearest")
    keep = near[:, cols] | near[:, cols - 1]
    return float(step[keep].sum()), int(keep.sum())


def seam_visibility(
    output: np.ndarray,
    stride: int = STRIDE,
    overlap: int = OVERLAP,
    origin: tuple[int, int] = (0, 0),
    cut: int | None = None,
    tensor_sigma: float = 1.5,
    max_shift: float = 3.0,
    straight_run: int = 9,
    ink_radius: int = 2,
    eps: float = 1e-3,
) -> float:
    """How much stronger the image's discontinuities are on the patch seams than elsewhere.

    Definition: the *oriented step* across a vertical line between columns ``p - 1`` and
    ``p`` at row ``y`` is ``|g(y + dy/2, p) - g(y - dy/2, p - 1)|`` (linear interpolation
    along the column), where ``dy = -cot(phi)`` (clipped to ``+-max_shift``) follows the local
    pattern direction: ``phi`` is the dominant gradient angle of the structure tensor
    (integration std ``tensor_sigma``, tensors of the two columns averaged), so continuous
    strokes and patterns of any orientation give small steps and broken ones large steps.
    Along each line, the 1-D grey opening of the step profile over ``straight_run`` px is
    subtracted (a white top-hat), which removes straight edges that happen to lie along the
    line for that long. Horizontal lines are treated the same way on the transposed image.
    ``J(L)`` is the mean of these steps over lines ``L`` at the positions with ink within
    ``ink_radius`` px (square neighbourhood) on either side. Seam lines are the stitching
    cuts ``origin + k * stride + cut`` (k >= 1, ``cut = overlap // 2`` by default, see
    :func:`seam_positions`); control lines are all lines whose grid phase is at least
    ``stride / 4`` from a seam (the half of each grid period centred on the half-stride
    offset). The metric is ``(J(seams) + eps) / (J(control) + eps)``: about 1 (within roughly
    0.5 to 1.6 on seamless test drawings) when seams are invisible, above 2 when patches
    disagree across their borders. For non-overlapping patch grids (PBCG) pass
    ``stride=64, overlap=0``.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        stride: grid stride in px (patch size minus overlap).
        overlap: overlap between neighbouring patches in px.
        origin: ``(y, x)`` of the top-left patch's top-left corner, in output coordinates.
        cut: seam offset from a patch edge, default ``overlap // 2`` (the stitcher's cut).
        tensor_sigma: integration std (px) of the structure tensor giving the directions.
        max_shift: largest along-line shift (px) per px across the line.
        straight_run: length (px) from which a straight edge along a line is ignored.
        ink_radius: how far (px) ink may be from a step for the step to count.
        eps: added to both means so that near-empty statistics stay finite.

    Returns:
        The ratio; ``1.0`` when no seam or no control line has ink nearby (e.g. a blank image).
    """
    grey = to_grey(output)
    mask = grey > INK_THRESHOLD
    if not mask.any():
        return 1.0
    size = 2 * ink_radius + 1
    near = ndimage.binary_dilation(mask, structure=np.ones((size, size), bool))
    arr, arc, acc = structure_tensor(grey, sigma=tensor_sigma, mode="constant", cval=0.0)
    offset = overlap // 2 if cut is None else int(cut)
    seam_sum = seam_n = ctrl_sum = ctrl_n = 0.0
    # Vertical lines on the image, then horizontal lines as vertical lines of the transpose
    # (transposing swaps the roles of Arr and Acc).
    views = (
        (grey, (arr, arc, acc), near, int(origin[1])),
        (grey.T, (acc.T, arc.T, arr.T), near.T, int(origin[0])),
    )
    for g, tensor, nr, o in views:
        length = g.shape[1]
        seams = seam_positions(length, stride, overlap, o, offset)
        controls = _control_positions(length, stride, o + offset)
        s, n = _line_steps(g, tensor, nr, seams, max_shift, straight_run)
        c, k = _line_steps(g, tensor, nr, controls, max_shift, straight_run)
        seam_sum, seam_n, ctrl_sum, ctrl_n = seam_sum + s, seam_n + n, ctrl_sum + c, ctrl_n + k
    if seam_n == 0 or ctrl_n == 0:
        return 1.0
    return float((seam_sum / seam_n + eps) / (ctrl_sum / ctrl_n + eps))


def seam_profile(
    output: np.ndarray,
    stride: int = STRIDE,
    origin: tuple[int, int] = (0, 0),
    tensor_sigma: float = 1.5,
    max_shift: float = 3.0,
    straight_run: int = 9,
    ink_radius: int = 2,
) -> np.ndarray:
    """Mean oriented step (see :func:`seam_visibility`) across the lines of each grid phase.

    Phase ``k`` collects the vertical lines at ``origin_x + k + n * stride`` and the horizontal
    lines at ``origin_y + k + n * stride``, so phase 0 is the patches' own edges and, with the
    reference stitching, phase ``overlap // 2`` their cuts. A seamless image gives a flat
    profile; knots at a fixed place of every patch give a peak there, wherever the stitcher
    cuts. Use :func:`profile_peak` for one number.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        stride: grid stride in px.
        origin: ``(y, x)`` of the top-left patch's corner in output coordinates.

    Returns:
        ``(stride,)`` float64 mean step per phase (0 where a phase has no ink nearby).
    """
    grey = to_grey(output)
    mask = grey > INK_THRESHOLD
    profile = np.zeros(stride)
    if not mask.any():
        return profile
    size = 2 * ink_radius + 1
    near = ndimage.binary_dilation(mask, structure=np.ones((size, size), bool))
    arr, arc, acc = structure_tensor(grey, sigma=tensor_sigma, mode="constant", cval=0.0)
    views = (
        (grey, (arr, arc, acc), near, int(origin[1])),
        (grey.T, (acc.T, arc.T, arr.T), near.T, int(origin[0])),
    )
    sums, counts = np.zeros(stride), np.zeros(stride)
    for g, tensor, nr, o in views:
        for k in range(stride):
            first = (o + k) % stride or stride  # lines start at 1
            cols = np.arange(first, g.shape[1], stride)
            s, n = _line_steps(g, tensor, nr, cols, max_shift, straight_run)
            sums[k] += s
            counts[k] += n
    np.divide(sums, counts, out=profile, where=counts > 0)
    return profile


def profile_peak(profile: np.ndarray) -> float:
    """Largest phase of a :func:`seam_profile` over its median: about 1-1.3 for a seamless
    image, higher when every patch breaks the pattern at the same place."""
    med = float(np.median(profile))
    return float(profile.max() / med) if med > 0 else 1.0


def seam_excess(profile: np.ndarray, truth_profile: np.ndarray) -> float:
    """Steps an output adds over its ground truth's at the worst grid phase, in units of the
    truth's median step (two :func:`seam_profile` results of the same grid): 0 or below = no
    patch-periodic defect beyond the truth's own, 1 = a knot as strong as a typical step."""
    med = float(np.median(truth_profile))
    return float(np.max(profile - truth_profile) / med) if med > 0 else 0.0
