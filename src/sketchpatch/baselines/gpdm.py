"""GPDM (Elnekave and Weiss, ECCV 2022) as a weight-free style-transfer baseline.

"Generating natural images with direct patch distributions matching": no network, no
training, no pretrained features. The output's pixels are optimised so that, at every scale
of a coarse-to-fine pyramid, the distribution of its raw ``patch x patch`` pixel patches
matches the distribution of the style image's patches, measured by the sliced Wasserstein
distance (SWD). For style transfer the optimisation starts from the content image, so the
layout comes from the content and the local texture from the style. Here the style image is
a styled exemplar (e.g. :func:`sketchpatch.data.procedural.paired_exemplar`'s ``styled``)
and the content a plain sketch. All images follow the package convention: ``float32``
``(C, H, W)`` in ``[0, 1]``, ink = 1, paper = 0; the optimisation runs in that space.

What is implemented:

* Loss at one scale, :func:`sliced_wasserstein`: the patches of both images are flattened to
  vectors of ``C * patch * patch`` values and projected onto ``n_projections`` random unit
  directions (Gaussian vectors, normalised; redrawn at every step), each projected set is
  sorted, and the loss is the mean squared difference of the sorted projections (the squared
  1-D Wasserstein-2 distance per direction, averaged). When the two sets differ in size, the
  sorted style projections are linearly resampled at the synthesised set's quantiles.
* Patches, :func:`sample_patches`: every ``patch x patch`` window inside the image (stride 1,
  no padding). When an image has more than ``n_patches`` windows a random subset of
  ``n_patches`` is drawn (without replacement) at every step, for the output and the style
  independently; the patches are gathered by index, so the cost of a step does not grow with
  the image size.
* Pyramid, :func:`pyramid_sizes`: scales ``scale_factor ** k`` (``k = n - 1 ... 0``), the
  coarsest the first whose shorter side is at most ``coarsest`` px; the style is
  resized by the same factors (so a stroke has the same width, relative to the patch, in
  both images at every scale). Images are downscaled by antialiased bilinear resizing.
  Levels whose style would be smaller than a patch are dropped.
* Optimisation: the coarsest output is the content resized to the coarsest level; each finer
  level starts from the bilinearly upsampled previous result; at every level ``steps``
  iterations of Adam (``lr``) on the pixels minimise that level's SWD. The result at the
  content's full size is returned.

As in the paper there is no content loss: the content acts only through the initialisation.
On the CPU the sorts go through NumPy (``torch.sort`` is several times slower on one thread);
results are deterministic for a seed there.

Departures from the paper (for CPU speed or for ink images):

* Coarsest level: ``coarsest=192`` px (for a 384 px sketch: 162, 216, 288, 384 px, four
  levels) instead of the paper's 28 - 32 px. At 29 px a 7 x 7 patch spans a quarter of the
  image, and SWD matching there re-synthesises the whole layout from the exemplar: on the
  bundled ``house`` sketch with the ``double`` exemplar no trace of the house survived. From
  a coarsest level where a patch covers a stroke and its ornament, the content's layout is
  kept and the finer levels restyle the strokes.
* Random patch subsets (``n_patches``, default 8192) instead of every patch at every step.
* Fewer steps per level (``steps=100`` instead of a few hundred) with ``lr=0.03`` (within
  the 0.01 - 0.05 range; on the ``house`` / ``double`` pair 0.01 kept the strokes closer to
  the plain ones but ended at a higher loss and left clusters of specks on the paper).
* Pixels are clamped to [0, 1] after every Adam step (ink images have hard bounds), not only
  at the end.
* Channels: the output has the style's channels. A 1-channel content is repeated to 3
  channels for an RGB style; an RGB content is reduced to its luminance for a 1-channel
  style.

Defaults, ready for a ``conf/method/gpdm.yaml`` block::

    gpdm:
      patch: 7             # patch side in px (paper: 7)
      n_projections: 64    # random directions per step, redrawn every step (paper: 64-256)
      n_patches: 8192      # random patches per image per step (paper: all)
      scale_factor: 0.75   # pyramid factor between levels (paper: 0.75)
      coarsest: 192        # shorter side of the coarsest level, px (paper: 28-32; see above)
      steps: 100           # Adam steps per level (paper: a few hundred)
      lr: 0.03             # Adam learning rate on [0, 1] pixels (paper: 0.01-0.05)
      seed: 0
      device: cpu

Runtime with these defaults: see the final line of :func:`gpdm_transfer`'s docstring.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
import torch.nn.functional as F

_LUMA = (0.299, 0.587, 0.114)

# Defaults (see the module docstring for their sources).
PATCH = 7
N_PROJECTIONS = 64
N_PATCHES = 8192
SCALE_FACTOR = 0.75
COARSEST = 192
STEPS = 100
LR = 0.03


def _check_image(img: np.ndarray, name: str) -> None:
    """Raise ValueError unless ``img`` is a non-empty ``(C, H, W)`` array with C in {1, 3}."""
    if not isinstance(img, np.ndarray) or img.ndim != 3:
        raise ValueError(f"{name} must be a (C, H, W) array, got shape {np.shape(img)}")
    if img.shape[0] not in (1, 3):
        raise ValueError(f"{name} must have 1 or 3 channels, got {img.shape[0]}")
    if img.size == 0:
        raise ValueError(f"{name} is empty: shape {img.shape}")
    if not np.isfinite(img).all():
        raise ValueError(f"{name} holds NaN or infinite values")


def _match_channels(content: torch.Tensor, channels: int) -> torch.Tensor:
    """``(C, H, W)`` content -> ``(channels, H, W)`` (repeat grey, or RGB -> luminance)."""
    if content.shape[0] == channels:
        return content
    if channels == 3:
        return content.expand(3, -1, -1).contiguous()
    luma = torch.tensor(_LUMA, dtype=content.dtype, device=content.device).view(3, 1, 1)
    return (content * luma).sum(dim=0, keepdim=True)


def _resize(img: torch.Tensor, size: tuple[int, int]) -> torch.Tensor:
    """Bilinear resize of ``(C, H, W)`` to ``size`` (antialiased when shrinking)."""
    if tuple(img.shape[1:]) == tuple(size):
        return img
    shrink = size[0] < img.shape[1] or size[1] < img.shape[2]
    out = F.interpolate(
        img[None], size=size, mode="bilinear", align_corners=False, antialias=shrink
    )
    return out[0]


def pyramid_sizes(
    shape: tuple[int, int],
    scale_factor: float = SCALE_FACTOR,
    coarsest: int = COARSEST,
    min_side: int = PATCH,
) -> list[tuple[int, int]]:
    """Level sizes of a coarse-to-fine pyramid, coarsest first, the last one ``shape``.

    Args:
        shape: ``(H, W)`` of the finest level.
        scale_factor: size ratio of consecutive levels, in (0, 1).
        coarsest: the coarsest level is the first whose shorter side is at most this (px);
            an image already at most this small gets one level.
        min_side: levels with a side under this (px) are left out (never the finest).

    Returns:
        ``[(h_0, w_0), ..., (H, W)]``, ``h_k = round(H * scale_factor ** (n - 1 - k))``.
    """
    if not 0.0 < scale_factor < 1.0:
        raise ValueError(f"scale_factor must be in (0, 1), got {scale_factor}")
    h, w = shape
    short = min(h, w)
    n = 1
    if short > coarsest:
        n = 1 + int(np.ceil(np.log(coarsest / short) / np.log(scale_factor) - 1e-9))
    sizes = []
    for k in range(n - 1, -1, -1):
        s = scale_factor**k
        size = (max(1, round(h * s)), max(1, round(w * s)))
        if min(size) >= min_side or k == 0:
            sizes.append(size)
    return sizes


def _patch_index(shape: tuple[int, int, int], patch: int, device: torch.device) -> torch.Tensor:
    """Flat offsets of a ``(C, patch, patch)`` window inside a ``(C, H, W)`` image, ``(D,)``."""
    c, h, w = shape
    ch = torch.arange(c, device=device).view(c, 1, 1) * (h * w)
    dy = torch.arange(patch, device=device).view(1, patch, 1) * w
    dx = torch.arange(patch, device=device).view(1, 1, patch)
    return (ch + dy + dx).reshape(-1)


def sample_patches(
    img: torch.Tensor,
    patch: int,
    n_patches: int | None,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """Flattened ``patch x patch`` windows of an image (stride 1, no padding).

    Args:
        img: ``(C, H, W)`` float tensor (any range), ``H, W >= patch``.
        patch: window side in px.
        n_patches: at most this many windows, a random subset without replacement drawn
            with ``generator``; ``None`` (or at least the number of windows): all of them,
            in raster order.
        generator: torch generator on ``img``'s device for the subset.

    Returns:
        ``(N, C * patch * patch)`` patches, differentiable with respect to ``img``.
    """
    c, h, w = img.shape
    if h < patch or w < patch:
        raise ValueError(f"image {tuple(img.shape)} is smaller than a {patch} px patch")
    nh, nw = h - patch + 1, w - patch + 1
    total = nh * nw
    if n_patches is None or n_patches >= total:
        pick = torch.arange(total, device=img.device)
    else:
        pick = torch.randperm(total, generator=generator, device=img.device)[:n_patches]
    top_left = (pick // nw) * w + pick % nw  # (N,) flat index of each window's corner
    idx = top_left[:, None] + _patch_index((c, h, w), patch, img.device)[None]  # (N, D)
    return img.reshape(-1)[idx]


def _sort_rows(v: torch.Tensor) -> torch.Tensor:
    """Each row of ``(K, N)`` sorted ascending, differentiable (gradients follow the order).

    On the CPU the order comes from NumPy's argsort, several times faster than
    ``torch.sort`` on one thread; elsewhere from ``torch.sort``.
    """
    if v.device.type != "cpu":
        return torch.sort(v, dim=1).values
    if not v.requires_grad:
        return torch.from_numpy(np.sort(v.numpy(), axis=1))
    order = np.argsort(v.detach().numpy(), axis=1)  # (K, N), introsort: deterministic
    return torch.gather(v, 1, torch.from_numpy(order))


def sliced_wasserstein(
    x: torch.Tensor,
    y: torch.Tensor,
    n_projections: int = N_PROJECTIONS,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """Sliced Wasserstein loss between two sets of vectors (mean squared sorted difference).

    Args:
        x: ``(N, D)`` synthesised patches (gradients flow through these).
        y: ``(M, D)`` target patches; when ``M != N`` its sorted projections are linearly
            resampled at the ``N`` quantiles of ``x``.
        n_projections: random unit directions, drawn with ``generator``.
        generator: torch generator on ``x``'s device.

    Returns:
        Scalar: the mean over directions and quantiles of the squared difference between
        the sorted projections; 0 for identical sets.
    """
    if x.ndim != 2 or y.ndim != 2 or x.shape[1] != y.shape[1]:
        raise ValueError(f"patch sets must be (N, D) and (M, D), got {x.shape} and {y.shape}")
    if len(x) == 0 or len(y) == 0:
        raise ValueError("patch sets must not be empty")
    d = x.shape[1]
    dirs = torch.randn(n_projections, d, generator=generator, device=x.device, dtype=x.dtype)
    dirs = dirs / dirs.norm(dim=1, keepdim=True)  # (K, D) unit rows
    px = _sort_rows(dirs @ x.T)  # (K, N), each row ascending
    with torch.no_grad():
        py = _sort_rows(dirs @ y.T)  # (K, M)
    if py.shape[1] != px.shape[1]:
        n, m = px.shape[1], py.shape[1]
        pos = torch.linspace(0, m - 1, n, device=x.device, dtype=x.dtype)
        lo = pos.floor().long().clamp_(max=m - 1)
        hi = (lo + 1).clamp_(max=m - 1)
        t = pos - lo.to(x.dtype)
        py = py[:, lo] * (1 - t) + py[:, hi] * t
    return ((px - py) ** 2).mean()


def patch_swd(
    img: np.ndarray | torch.Tensor,
    style: np.ndarray | torch.Tensor,
    *,
    patch: int = PATCH,
    n_projections: int = N_PROJECTIONS,
    n_patches: int | None = N_PATCHES,
    seed: int = 0,
) -> float:
    """SWD between the ``patch x patch`` patch distributions of two images at one scale.

    Args:
        img, style: ``(C, H, W)`` ink in [0, 1] with the same ``C``.
        patch, n_projections, n_patches: as in :func:`gpdm_transfer`.
        seed: seed of the projections and patch subsets.

    Returns:
        The loss of :func:`sliced_wasserstein` (0 for identical images with all patches).
    """
    a = torch.as_tensor(np.asarray(img, dtype=np.float32))
    b = torch.as_tensor(np.asarray(style, dtype=np.float32))
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        xa = sample_patches(a, patch, n_patches, gen)
        xb = sample_patches(b, patch, n_patches, gen)
        return float(sliced_wasserstein(xa, xb, n_projections, gen))


def gpdm_transfer(
    content: np.ndarray,
    style: np.ndarray,
    *,
    patch: int = PATCH,
    n_projections: int = N_PROJECTIONS,
    n_patches: int | None = N_PATCHES,
    scale_factor: float = SCALE_FACTOR,
    coarsest: int = COARSEST,
    steps: int = STEPS,
    lr: float = LR,
    seed: int = 0,
    device: torch.device | str = "cpu",
    history: list[tuple[int, float]] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> np.ndarray:
    """Stylise ``content`` with the patch distribution of ``style`` (GPDM style transfer).

    See the module docstring for the algorithm and its departures from the paper.

    Args:
        content: ``(C, H, W)`` plain sketch, ink in [0, 1] (ink = 1, paper = 0); C in {1, 3}.
        style: ``(C', H', W')`` styled exemplar, same polarity; C' in {1, 3}; every side at
            least ``patch``.
        patch: patch side in px.
        n_projections: random projection directions per step (redrawn every step).
        n_patches: random patches per image per step; ``None``: all patches.
        scale_factor: size ratio of consecutive pyramid levels, in (0, 1).
        coarsest: shorter side (px) of the content's coarsest level.
        steps: Adam steps per level (0: only resizes the content through the pyramid).
        lr: Adam learning rate on the [0, 1] pixels.
        seed: seed of every random choice (projections, patch subsets).
        device: where to optimise (CPU results are deterministic for a seed).
        history: if given, ``(level, loss)`` is appended after every step (level 0 is the
            coarsest).
        progress: optional ``callback(level, n_levels)`` called when a level starts.

    Returns:
        ``(C', H, W)`` float32 ink in [0, 1]: the content's size, the style's channels.

    Raises:
        ValueError: for an empty or non-``(C, H, W)`` image, a style smaller than a patch,
            or bad settings.

    Runtime: a 384 px sketch (``sample_sketches()["house"]``, 384 x 460) with a 384 px
    exemplar and the defaults (four levels x 100 steps) takes about 10 s of CPU time on one
    thread of an x86 CPU.
    """
    _check_image(content, "content")
    _check_image(style, "style")
    if patch < 1:
        raise ValueError(f"patch must be positive, got {patch}")
    if min(style.shape[1:]) < patch or min(content.shape[1:]) < patch:
        raise ValueError(f"content {content.shape} and style {style.shape} need sides >= {patch}")
    if n_projections < 1 or steps < 0 or lr <= 0 or (n_patches is not None and n_patches < 1):
        raise ValueError("n_projections, n_patches and lr must be positive, steps >= 0")
    device = torch.device(device)
    gen = torch.Generator(device=device).manual_seed(seed)
    s = torch.from_numpy(np.ascontiguousarray(style, dtype=np.float32)).to(device)
    c = torch.from_numpy(np.ascontiguousarray(content, dtype=np.float32)).to(device)
    c = _match_channels(c, s.shape[0])
    h, w = c.shape[1:]

    # Levels: the content's pyramid; the style is resized by the same factor at each level,
    # and levels where it would no longer hold a patch are left out (never the finest).
    levels = []
    for size in pyramid_sizes((h, w), scale_factor, coarsest, min_side=patch):
        r = size[0] / h
        style_size = (max(1, round(s.shape[1] * r)), max(1, round(s.shape[2] * r)))
        if min(style_size) >= patch:
            levels.append((size, style_size))

    x = _resize(c, levels[0][0]).clamp(0.0, 1.0)
    with torch.enable_grad():
        for level, (size, style_size) in enumerate(levels):
            if progress is not None:
                progress(level, len(levels))
            target = _resize(s, style_size).clamp(0.0, 1.0)
            x = _resize(x.detach(), size).clamp(0.0, 1.0).requires_grad_(True)
            opt = torch.optim.Adam([x], lr=lr)
            for _ in range(steps):
                opt.zero_grad(set_to_none=True)
                px = sample_patches(x, patch, n_patches, gen)
                py = sample_patches(target, patch, n_patches, gen)
                loss = sliced_wasserstein(px, py, n_projections, gen)
                loss.backward()
                opt.step()
                with torch.no_grad():
                    x.clamp_(0.0, 1.0)
                if history is not None:
                    history.append((level, float(loss.detach())))
    out = _resize(x.detach(), (h, w)).clamp(0.0, 1.0)
    return np.ascontiguousarray(out.cpu().numpy(), dtype=np.float32)
