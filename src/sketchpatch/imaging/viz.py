"""Image grids for TensorBoard and contact sheets (no torchvision)."""

from __future__ import annotations

import numpy as np
import torch


def make_grid(
    images: torch.Tensor | np.ndarray, nrow: int = 8, padding: int = 2, pad_value: float = 0.5
) -> np.ndarray:
    """Tile a batch of images into one image.

    Args:
        images: ``(N, C, H, W)`` with values in [0, 1] (any polarity; kept as is).
        nrow: images per row.
        padding: px of ``pad_value`` between tiles and around the border.
        pad_value: value of the separating lines.

    Returns:
        ``(C, rows * (H + padding) + padding, nrow * (W + padding) + padding)`` float32 array.
    """
    if isinstance(images, torch.Tensor):
        images = images.detach().float().cpu().numpy()
    n, c, h, w = images.shape
    ncol = min(nrow, n)
    nrows = (n + ncol - 1) // ncol
    grid = np.full(
        (c, nrows * (h + padding) + padding, ncol * (w + padding) + padding),
        pad_value,
        dtype=np.float32,
    )
    for i in range(n):
        r, col = divmod(i, ncol)
        y, x = padding + r * (h + padding), padding + col * (w + padding)
        grid[:, y : y + h, x : x + w] = images[i]
    return grid


def paper_view(ink: torch.Tensor | np.ndarray) -> torch.Tensor | np.ndarray:
    """Ink (ink = 1) -> black-on-white view (1 - ink) for display, same type and shape."""
    return 1.0 - ink
