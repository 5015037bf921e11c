"""Pictures of the quilting: the traversal order (paper, Fig. 4 e) and GIF frames.

Inputs are internal ink images (``float32`` ``(C, H, W)`` in ``[0, 1]``, ink = 1); outputs are
paper polarity (white background), the only place here where the polarity flips.
"""

from __future__ import annotations

import colorsys
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image

from sketchpatch.imaging.ink import to_paper
from sketchpatch.quilting.grid import PatchGrid
from sketchpatch.quilting.orders import Traversal

# Order colours run along the HSV hue circle from blue (first patch) to red (last patch).
FIRST_HUE = 2.0 / 3.0
LAST_HUE = 0.0
# Grey level (paper polarity, 1 = white) of the faint patch borders.
BORDER_GREY = 0.85
# Reference behaviour ("Inference (full sketch)"): a GIF frame per translated patch; the
# frame duration and cap are chosen here to keep files small.
GIF_DURATION_MS = 60
GIF_MAX_FRAMES = 200


def order_colors(n: int) -> np.ndarray:
    """``(n, 3)`` RGB colours in ``[0, 1]`` from blue (index 0) to red (index n - 1)."""
    t = np.linspace(0.0, 1.0, n) if n > 1 else np.zeros(n)
    hues = FIRST_HUE + (LAST_HUE - FIRST_HUE) * t
    return np.array([colorsys.hsv_to_rgb(h, 1.0, 0.9) for h in hues], dtype=np.float32).reshape(
        n, 3
    )


def order_image(canvas: np.ndarray, grid: PatchGrid, traversal: Traversal) -> np.ndarray:
    """Strokes coloured by their patch's place in the traversal, on white, with patch borders.

    Each pixel belongs to the patch whose ``stride x stride`` cell holds it (the last row and
    column of cells also take the trailing overlap); ink of patches outside the order is drawn
    black.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1 (plain or styled).
        grid: its patch grid.
        traversal: the order to show.

    Returns:
        ``(3, H, W)`` float32 RGB in ``[0, 1]``, paper polarity (white background).
    """
    if canvas.ndim != 3 or canvas.shape[1:] != grid.canvas_shape:
        raise ValueError(f"canvas shape {canvas.shape} does not match grid {grid.canvas_shape}")
    h, w = grid.canvas_shape
    s, p = grid.stride, grid.patch
    colours = np.zeros((grid.rows, grid.cols, 3), dtype=np.float32)  # black: not in the order
    for rgb, rc in zip(order_colors(len(traversal.order)), traversal.order, strict=True):
        colours[rc] = rgb
    cell_r = np.minimum(np.arange(h) // s, grid.rows - 1)
    cell_c = np.minimum(np.arange(w) // s, grid.cols - 1)
    stroke = colours[cell_r[:, None], cell_c[None, :]]  # (H, W, 3)

    background = np.ones((h, w), dtype=np.float32)
    for r in range(grid.rows):
        background[[r * s, r * s + p - 1], :] = BORDER_GREY
    for c in range(grid.cols):
        background[:, [c * s, c * s + p - 1]] = BORDER_GREY

    alpha = np.clip(canvas.max(axis=0), 0.0, 1.0)[..., None]  # ink coverage (H, W, 1)
    rgb = background[..., None] * (1.0 - alpha) + stroke * alpha
    return np.moveaxis(rgb, -1, 0).astype(np.float32)


def _atomic_save(images: list[Image.Image], path: Path, duration_ms: int) -> None:
    """Write a GIF to a temporary file beside ``path``, then rename it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".gif")
    os.close(fd)
    try:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=duration_ms,
            loop=0,
        )
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_gif(
    frames: Sequence[np.ndarray],
    path: str | os.PathLike,
    duration_ms: int = GIF_DURATION_MS,
    max_frames: int = GIF_MAX_FRAMES,
) -> Path:
    """Save canvas snapshots as a black-on-white looping GIF.

    Args:
        frames: ``(C, H, W)`` ink images in ``[0, 1]`` (ink = 1, C = 1 or 3), all one shape.
        path: output file; written atomically (temporary file, then rename).
        duration_ms: display time of each frame.
        max_frames: at most this many frames are kept, evenly spaced, first and last included.

    Returns:
        The written path.

    Raises:
        ValueError: when ``frames`` is empty or the shapes differ.
    """
    if len(frames) == 0:
        raise ValueError("no frames to save")
    if max_frames < 1:
        raise ValueError(f"max_frames must be >= 1, got {max_frames}")
    shape = frames[0].shape
    if any(f.shape != shape for f in frames):
        raise ValueError("all frames must have the same shape")
    keep = np.unique(np.linspace(0, len(frames) - 1, min(max_frames, len(frames))).round())
    images = []
    for i in keep.astype(int):
        img = Image.fromarray(to_paper(np.asarray(frames[i], dtype=np.float32)))
        images.append(
            img.convert("P", palette=Image.Palette.ADAPTIVE) if img.mode == "RGB" else img
        )
    out = Path(path)
    _atomic_save(images, out, duration_ms)
    return out
