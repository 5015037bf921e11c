"""One grey ink plane from an ink image: what every metric measures on."""

from __future__ import annotations

import numpy as np


def to_grey(image: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` or ``(H, W)`` ink in [0, 1] -> ``(H, W)`` float64 ink (channel maximum)."""
    image = np.asarray(image)
    if image.ndim == 3:
        image = image.max(axis=0)
    if image.ndim != 2:
        raise ValueError(f"expected a (C, H, W) or (H, W) image, got shape {image.shape}")
    return np.clip(image.astype(np.float64), 0.0, 1.0)
