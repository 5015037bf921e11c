"""Small pure helpers on ink images: the single internal polarity and its conversions.

Convention: ``float32`` arrays ``(C, H, W)`` in ``[0, 1]``, ink = 1, paper = 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # torch only for the tensor helpers: numpy-only callers never import it
    import torch

# Reference behaviour: a pixel counts as ink above 50 / 255 on the inverted image when
# cropping (the reference implementation's image conventions).
INK_THRESHOLD = 50 / 255


def ink_mask(ink: np.ndarray, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """Binary ink mask.

    Args:
        ink: ``(C, H, W)`` or ``(H, W)`` array in [0, 1], ink = 1.
        threshold: a pixel is ink when its channel maximum exceeds this.

    Returns:
        ``(H, W)`` bool array, True where there is ink.
    """
    if ink.ndim == 3:
        ink = ink.max(axis=0)
    return ink > threshold


def ink_bbox(
    ink: np.ndarray, threshold: float = INK_THRESHOLD
) -> tuple[int, int, int, int] | None:
    """Bounding box of the ink as ``(top, left, bottom, right)`` (exclusive end), or None."""
    mask = ink_mask(ink, threshold)
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    return int(rows[0]), int(cols[0]), int(rows[-1]) + 1, int(cols[-1]) + 1


def crop_to_ink(ink: np.ndarray, pad: int = 0, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """Crop a ``(C, H, W)`` ink image to its ink bounding box plus ``pad`` px of paper.

    Raises:
        ValueError: when the image holds no ink.
    """
    box = ink_bbox(ink, threshold)
    if box is None:
        raise ValueError("image holds no ink")
    top, left, bottom, right = box
    cropped = ink[:, top:bottom, left:right]
    return np.pad(cropped, ((0, 0), (pad, pad), (pad, pad)))


def ink_fraction(ink: np.ndarray, threshold: float = INK_THRESHOLD) -> float:
    """Fraction of pixels of a ``(C, H, W)`` or ``(H, W)`` ink image that are ink."""
    return float(ink_mask(ink, threshold).mean())


def to_uint8(ink: np.ndarray) -> np.ndarray:
    """``[0, 1]`` float ink -> ``uint8`` ink (ink = 255), rounded."""
    return np.clip(np.rint(ink * 255.0), 0, 255).astype(np.uint8)


def from_uint8(ink: np.ndarray) -> np.ndarray:
    """``uint8`` ink (ink = 255) -> ``float32`` ink in ``[0, 1]``."""
    return ink.astype(np.float32) / 255.0


def to_net(ink: torch.Tensor) -> torch.Tensor:
    """Ink in ``[0, 1]`` (or uint8 ink = 255) -> network range ``[-1, 1]`` (ink = +1)."""
    import torch  # already imported by whoever holds a tensor

    if ink.dtype == torch.uint8:
        return ink.float().div_(127.5).sub_(1.0)
    return ink * 2.0 - 1.0


def from_net(x: torch.Tensor) -> torch.Tensor:
    """Network output in ``[-1, 1]`` (ink = +1) -> ink in ``[0, 1]``, clamped."""
    return ((x + 1.0) * 0.5).clamp_(0.0, 1.0)


def to_paper(ink: np.ndarray) -> np.ndarray:
    """Internal ``(C, H, W)`` ink -> ``(H, W)`` or ``(H, W, 3)`` uint8 black-on-white image."""
    img = 255 - to_uint8(ink)
    return img[0] if img.shape[0] == 1 else np.moveaxis(img, 0, -1)


def repeat_channels(images: Sequence[np.ndarray], channels: int) -> list[np.ndarray]:
    """Repeat single-channel ``(1, H, W)`` images to ``channels`` (procedural and glyph images
    are grey); others are returned as they are."""
    return [
        np.repeat(im, channels, axis=0) if im.shape[0] == 1 and channels > 1 else im
        for im in images
    ]
