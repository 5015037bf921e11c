"""Weight-free quality metrics for stylized sketches.

Every metric takes internal ink images: ``float32`` arrays ``(C, H, W)`` (or ``(H, W)``) in
``[0, 1]`` with ink = 1 and paper = 0. Multi-channel images are reduced to one grey ink
channel by their channel maximum. A pixel counts as ink above
:data:`sketchpatch.ink.INK_THRESHOLD` (50 / 255, the reference cropping threshold).

The metrics put numbers on what the paper's comparisons judge by eye (Sec. 4.2, 4.3):

- :func:`seam_visibility`: are the patch borders visible?
- :func:`content_preservation`: is the sketch's geometry kept, without stray ink?
- :func:`style_distance`: do the local patches look like the exemplar's?
- :func:`ground_truth_similarity`: how close is the output to a known styled target?
- :func:`orientation_consistency`: does the ornament keep one orientation along strokes?

:func:`score_all` runs every metric that the given images allow.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import ndimage
from skimage.feature import structure_tensor
from skimage.metrics import structural_similarity
from skimage.morphology import skeletonize

from sketchpatch.ink import INK_THRESHOLD
from sketchpatch.quilting.grid import OVERLAP, PATCH_SIZE
from sketchpatch.strokes import estimate_stroke_width

# The quilting grid (paper Sec. 3.3): stride 48 = patch 64 - overlap 16.
STRIDE = PATCH_SIZE - OVERLAP


def to_grey(image: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` or ``(H, W)`` ink in [0, 1] -> ``(H, W)`` float64 ink (channel maximum)."""
    image = np.asarray(image)
    if image.ndim == 3:
        image = image.max(axis=0)
    if image.ndim != 2:
        raise ValueError(f"expected a (C, H, W) or (H, W) image, got shape {image.shape}")
    return np.clip(image.astype(np.float64), 0.0, 1.0)


def _same_shape(a: np.ndarray, b: np.ndarray, what: str) -> None:
    if a.shape != b.shape:
        raise ValueError(f"{what}: image sizes differ, {a.shape} vs {b.shape}")


def stroke_width(sketch: np.ndarray) -> float:
    """Typical stroke width of a sketch in px, ``nan`` when it holds no ink.

    :func:`sketchpatch.strokes.estimate_stroke_width`: twice the median distance to paper
    over the skeleton of the (2x upsampled, binarised at 0.5) strokes, at least 1.

    Args:
        sketch: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
    """
    grey = to_grey(sketch)
    try:
        return float(estimate_stroke_width(grey))
    except ValueError:  # no pixel above the measuring threshold
        return math.nan


# --------------------------------------------------------------------------- seams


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


# --------------------------------------------------------------------------- style


def _block_mean(grey: np.ndarray, factor: int) -> np.ndarray:
    """Downsample ``(H, W)`` by averaging ``factor x factor`` blocks (edges cropped)."""
    if factor == 1:
        return grey
    h, w = (grey.shape[0] // factor) * factor, (grey.shape[1] // factor) * factor
    return grey[:h, :w].reshape(h // factor, factor, w // factor, factor).mean(axis=(1, 3))


def style_planes(grey: np.ndarray) -> np.ndarray:
    """Feature planes compared by :func:`style_distance`: ink and its gradient magnitude.

    Returns:
        ``(2, H, W)``: the grey ink, and ``|Sobel gradient| / 4`` (about 1 across a sharp
        paper-to-ink edge), which weighs thin strokes and outlines as much as solid ink.
    """
    grad = np.hypot(
        ndimage.sobel(grey, 0, mode="constant"), ndimage.sobel(grey, 1, mode="constant")
    )
    return np.stack([grey, grad / 4.0])


def ink_patches(
    grey: np.ndarray,
    patch: int,
    n_patches: int,
    min_ink: float,
    rng: np.random.Generator,
    planes: np.ndarray | None = None,
) -> np.ndarray:
    """Random ``patch x patch`` windows of an ``(H, W)`` grey ink image that contain ink.

    A window is a candidate when at least ``min_ink`` of its pixels are ink; up to
    ``n_patches`` candidates (all top-left positions) are drawn without replacement.

    Args:
        grey: ``(H, W)`` grey ink in [0, 1] (decides which windows hold ink).
        patch: window side in px.
        n_patches: most windows returned.
        min_ink: least ink fraction of a window.
        rng: the sampling generator.
        planes: ``(P, H, W)`` images the windows are cut from; default ``grey`` alone.

    Returns:
        ``(N, P * patch * patch)`` float64 array, ``N`` possibly 0.
    """
    planes = grey[None] if planes is None else planes
    dim = planes.shape[0] * patch * patch
    h, w = grey.shape
    if h < patch or w < patch:
        return np.zeros((0, dim))
    mask = (grey > INK_THRESHOLD).astype(np.int64)
    integral = np.pad(mask.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    counts = (
        integral[patch:, patch:]
        - integral[:-patch, patch:]
        - integral[patch:, :-patch]
        + integral[:-patch, :-patch]
    )  # (H - patch + 1, W - patch + 1): ink pixels in the window with that top-left
    ys, xs = np.nonzero(counts >= min_ink * patch * patch)
    if ys.size == 0:
        return np.zeros((0, dim))
    pick = rng.choice(ys.size, size=min(n_patches, ys.size), replace=False)
    windows = sliding_window_view(planes, (patch, patch), axis=(1, 2))  # (P, h', w', p, p)
    return np.moveaxis(windows[:, ys[pick], xs[pick]], 0, 1).reshape(pick.size, dim)


def sliced_wasserstein(
    a: np.ndarray, b: np.ndarray, directions: np.ndarray, n_quantiles: int = 256
) -> float:
    """Sliced 2-Wasserstein distance between two point sets.

    ``sqrt(mean_{u, t} (Q_a,u(t) - Q_b,u(t))^2)``, where ``Q_x,u`` is the empirical quantile
    function of the projections ``x @ u`` and ``t`` runs over ``n_quantiles`` mid-point levels.

    Args:
        a: ``(N, D)`` points; b: ``(M, D)`` points.
        directions: ``(P, D)`` unit projection directions.
        n_quantiles: quantile levels compared per direction.
    """
    levels = (np.arange(n_quantiles) + 0.5) / n_quantiles
    qa = np.quantile(a @ directions.T, levels, axis=0)  # (n_quantiles, P)
    qb = np.quantile(b @ directions.T, levels, axis=0)
    return float(np.sqrt(np.mean((qa - qb) ** 2)))


def style_distance(
    output: np.ndarray,
    exemplar: np.ndarray,
    patch: int = 8,
    n_patches: int = 4000,
    n_projections: int = 64,
    seed: int = 0,
    scales: tuple[int, ...] = (1,),
    min_ink: float = 0.05,
) -> float:
    """Distance between the local-patch distributions of an output and a styled exemplar.

    Definition: at each scale ``s`` (the grey image averaged over ``s x s`` blocks), up to
    ``n_patches`` ``patch x patch`` windows holding at least ``min_ink`` ink are drawn from the
    output and from the exemplar (:func:`ink_patches`); each window is the vector of its
    :func:`style_planes` (ink and gradient magnitude). The two sets are compared by their
    :func:`sliced_wasserstein` distance along ``n_projections`` random unit directions (fixed
    random linear filters). The metric is the mean over the scales where both images have such
    windows; lower is closer to the exemplar's style. Sampling and directions come from
    generators seeded by ``(seed, role, scale)``, so every output meets the same exemplar
    windows and filters. Windows of 8 px (about the stroke width) tell the built-in styles
    apart better than larger windows or coarser scales, which the solid stroke body dominates.

    Args:
        output: ``(C, H, W)`` or ``(H, W)`` ink in [0, 1].
        exemplar: styled exemplar ink, any size.
        patch: window size in px at each scale.
        n_patches: windows drawn per image and scale.
        n_projections: random projection directions.
        seed: seed of the sampling and of the directions.
        scales: downsampling factors.
        min_ink: minimal ink fraction of a window.

    Returns:
        The distance (>= 0); ``inf`` when the output has no ink window at the first scale
        (a blank output is the worst possible).

    Raises:
        ValueError: when the exemplar has no ink window at the first scale.
    """
    out, ex = to_grey(output), to_grey(exemplar)
    distances = []
    for scale in scales:
        sets = []
        for role, image in ((1, out), (2, ex)):
            grey = _block_mean(image, scale)
            rng = np.random.default_rng([seed, role, scale])
            sets.append(ink_patches(grey, patch, n_patches, min_ink, rng, style_planes(grey)))
        a, b = sets
        if scale == scales[0]:
            if b.shape[0] == 0:
                raise ValueError("style_distance: the exemplar holds no ink patch")
            if a.shape[0] == 0:
                return math.inf
        if a.shape[0] == 0 or b.shape[0] == 0:
            continue
        directions = np.random.default_rng([seed, 0, scale]).standard_normal(
            (n_projections, a.shape[1])
        )
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        distances.append(sliced_wasserstein(a, b, directions))
    return float(np.mean(distances))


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
    ``gt_blur_l1``, ``gt_ssim`` and ``seam_excess`` (:func:`seam_excess`). ``output``,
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
    return scores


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
