"""Style distance: do a stylized sketch's local patches look like the exemplar's?

Sliced Wasserstein distance between the ink patches of two images (ink and gradient planes,
at several scales). Images are ``(C, H, W)`` or ``(H, W)`` ink in [0, 1], ink = 1.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import ndimage

from sketchpatch.evaluation.grey import to_grey
from sketchpatch.imaging.ink import INK_THRESHOLD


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
