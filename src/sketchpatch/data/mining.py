"""Patch mining: rotate exemplars and cut overlapping patches (paper Sec. 3.1, "Problem setting").

Pure functions on ``(C, H, W)`` float ink arrays (ink = 1); patches come out as ``uint8``
(ink = 255) stacks ``(N, K, C, p, p)`` where ``K`` = 2 for (styled, plain) pairs, 1 for a
single domain. The cached stage is :func:`sketchpatch.stages.mining.mine_cached`.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from skimage.transform import rotate

from sketchpatch.imaging.ink import INK_THRESHOLD, ink_bbox, to_uint8

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class MiningConfig:
    """Settings of patch mining; defaults are the paper's.

    Attributes:
        patch_size: side of a square patch (paper: 64).
        stride: px between patch origins, both axes (paper: p = 8).
        rotation_step: degrees between rotated copies over 360 (paper: d = 8).
        ink_min / ink_max: keep a patch when its ink fraction (on the plain side for pairs)
            lies in [ink_min, ink_max] (reference: 0.1 and 0.9).
        pad: paper px added around the ink bounding box before rotating (reference: p / 2).
        threshold: ink threshold on [0, 1] ink (reference: 50 / 255 on the inverted image).
        max_patches: if > 0, keep a seeded random subset of at most this many patches.
        seed: seed of that subset.
    """

    patch_size: int = 64
    stride: int = 8
    rotation_step: float = 8.0
    ink_min: float = 0.1
    ink_max: float = 0.9
    pad: int | None = None
    threshold: float = INK_THRESHOLD
    max_patches: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.patch_size <= 0 or self.stride <= 0:
            raise ValueError("patch_size and stride must be positive")
        if not 0 < self.rotation_step <= 360:
            raise ValueError("rotation_step must be in (0, 360]")
        if not 0 <= self.ink_min <= self.ink_max <= 1:
            raise ValueError("need 0 <= ink_min <= ink_max <= 1")


def _windows(image: np.ndarray, patch: int, stride: int) -> np.ndarray:
    """``(C, H, W)`` -> view ``(rows, cols, C, patch, patch)`` of windows every ``stride`` px."""
    view = sliding_window_view(image, (patch, patch), axis=(1, 2))  # (C, H', W', p, p)
    return np.moveaxis(view[:, ::stride, ::stride], 0, 2)


def _window_ink_fraction(mask: np.ndarray, patch: int, stride: int) -> np.ndarray:
    """Ink fraction of every ``patch`` window every ``stride`` px of a bool ``(H, W)`` mask."""
    integral = np.pad(mask.astype(np.int64).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    h, w = mask.shape
    ys = np.arange(0, h - patch + 1, stride)
    xs = np.arange(0, w - patch + 1, stride)
    y0, x0 = np.meshgrid(ys, xs, indexing="ij")
    total = (
        integral[y0 + patch, x0 + patch]
        - integral[y0, x0 + patch]
        - integral[y0 + patch, x0]
        + integral[y0, x0]
    )
    return total / float(patch * patch)


def rotate_ink(ink: np.ndarray, angle: float) -> np.ndarray:
    """Rotate ``(C, H, W)`` ink by ``angle`` degrees (counter-clockwise), bicubic, canvas grown
    to fit, corners filled with paper (ink 0), values clipped to [0, 1]."""
    if angle % 360 == 0:
        return ink
    return np.stack(
        [
            np.clip(
                rotate(
                    ch, angle, resize=True, order=3, mode="constant", cval=0.0, preserve_range=True
                ),
                0.0,
                1.0,
            ).astype(np.float32)
            for ch in ink
        ]
    )


def rotations(step: float) -> np.ndarray:
    """Angles in degrees ``0, step, 2 step, ...`` below 360."""
    return np.arange(0.0, 360.0 - 1e-9, step)


def mine_patches(
    images: Sequence[np.ndarray], cfg: MiningConfig = MiningConfig(), test_index: int = -1
) -> np.ndarray:
    """Cut rotated, overlapping patches out of aligned images with identical transforms.

    Args:
        images: ``K`` aligned ``(C, H, W)`` ink arrays of one exemplar, e.g. (styled, plain).
            All are cropped with the bounding box of ``images[test_index]``, padded, rotated
            by the same angles (bicubic, paper filled in) and cut at the same windows.
        cfg: mining settings.
        test_index: which image decides crop box and the ink-fraction test (the plain one).

    Returns:
        ``(N, K, C, p, p)`` uint8 patches, ink = 255.
    """
    shapes = {im.shape for im in images}
    if len(shapes) != 1:
        raise ValueError(f"paired images must share one shape, got {sorted(shapes)}")
    p = cfg.patch_size
    pad = p // 2 if cfg.pad is None else cfg.pad
    box = ink_bbox(images[test_index], cfg.threshold)
    if box is None:
        raise ValueError("exemplar holds no ink")
    top, left, bottom, right = box
    base = [
        np.pad(im[:, top:bottom, left:right], ((0, 0), (pad, pad), (pad, pad))) for im in images
    ]
    chunks: list[np.ndarray] = []
    for angle in rotations(cfg.rotation_step):
        rotated = [rotate_ink(im, angle) for im in base]
        if min(rotated[0].shape[1:]) < p:
            continue
        test = rotated[test_index].max(axis=0) > cfg.threshold
        frac = _window_ink_fraction(test, p, cfg.stride)
        keep = (frac >= cfg.ink_min) & (frac <= cfg.ink_max)
        if not keep.any():
            continue
        stacked = np.stack([_windows(to_uint8(r), p, cfg.stride)[keep] for r in rotated], axis=1)
        chunks.append(stacked)
    if not chunks:
        return np.zeros((0, len(images), images[0].shape[0], p, p), dtype=np.uint8)
    patches = np.concatenate(chunks)
    if 0 < cfg.max_patches < len(patches):
        rng = np.random.default_rng(cfg.seed)
        patches = patches[np.sort(rng.choice(len(patches), cfg.max_patches, replace=False))]
    return patches


def pick_seed_patch(
    styled: np.ndarray, patch_size: int = 64, target_ink: float = 0.35, stride: int = 8
) -> np.ndarray:
    """The unrotated exemplar window whose ink fraction is closest to ``target_ink``.

    Used for orientation seeding at inference (paper Sec. 5).

    Args:
        styled: ``(C, H, W)`` styled exemplar, ink = 1 (at least ``patch_size`` on each side).

    Returns:
        ``(C, p, p)`` uint8 patch, ink = 255.
    """
    mask = styled.max(axis=0) > INK_THRESHOLD
    if min(mask.shape) < patch_size:
        return np.zeros((styled.shape[0], patch_size, patch_size), np.uint8)
    frac = _window_ink_fraction(mask, patch_size, stride)
    r, c = np.unravel_index(np.argmin(np.abs(frac - target_ink)), frac.shape)
    y, x = r * stride, c * stride
    return to_uint8(styled[:, y : y + patch_size, x : x + patch_size])


def mine_exemplars(
    exemplars: Sequence[Sequence[np.ndarray]], cfg: MiningConfig = MiningConfig()
) -> np.ndarray:
    """Mine several exemplars (tuples of aligned images) into one ``(N, K, C, p, p)`` stack.

    ``cfg.max_patches`` caps each exemplar's patches and then the total (a seeded random
    subset, in mining order).
    """
    stacks = [mine_patches(images, cfg) for images in exemplars]
    if not stacks:
        return np.zeros((0,), np.uint8)
    patches = np.concatenate(stacks)
    if 0 < cfg.max_patches < len(patches):
        rng = np.random.default_rng([cfg.seed, len(patches)])
        patches = patches[np.sort(rng.choice(len(patches), cfg.max_patches, replace=False))]
    return patches


__all__ = [
    "MiningConfig",
    "mine_exemplars",
    "mine_patches",
    "rotate_ink",
    "rotations",
]


def load_patches(path: str | Path) -> np.ndarray:
    """Memory-map a mined ``(N, K, C, p, p)`` uint8 ``.npy`` stack (read-only)."""
    return np.load(path, mmap_mode="r")
