"""Full-sketch CycleGAN baseline (FSCG): whole-image data and whole-sketch inference.

Paper, Sec. 4.2 "Baselines": a CycleGAN trained on whole glyphs of the styled and the plain
typeface, each rotated in increments of one degree (36 glyphs x 360 = 12,960, "about 13k"
images); at test time it translates the whole sketch at once. Both sides share one
normalisation, :func:`fit_square`: the ink box is centred in a square that it fills to
``fill`` of the side, resized to the network's resolution.

Pure numpy / scikit-image; images are ``float32`` ``(C, H, W)`` in [0, 1], ink = 1, and the
training stacks ``uint8`` ``(N, 1, C, S, S)`` (ink = 255), the layout of mined patches, so the
patch CycleGAN's data module reads them unchanged.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from skimage.transform import resize

from sketchpatch.data.mining import MiningConfig, rotate_ink, rotations
from sketchpatch.imaging.ink import INK_THRESHOLD, crop_to_ink, ink_bbox, to_uint8
from sketchpatch.inference.sketch import StylizeResult
from sketchpatch.quilting.quilt import Translator
from sketchpatch.runtime.files import atomic_path
from sketchpatch.stages.cache import content_key

logger = logging.getLogger(__name__)

# Paper, Sec. 4.2: glyphs rotated "in increments of one degree".
ROTATION_STEP = 1.0
# Training resolution (CycleGAN's usual 256 px).
RESOLUTION = 256
# Share of the image side spanned by the ink box (the rest is paper margin, room for ornaments
# that reach past the plain strokes).
FILL = 0.8


@dataclass(frozen=True)
class Placement:
    """Where a :func:`fit_square` square lies in its source image.

    Attributes:
        top, left: the square's corner in source coordinates (may be negative).
        side: the square's side in source px.
    """

    top: int
    left: int
    side: int


def _resize(ink: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Bilinear resize of ``(C, H, W)`` ink to ``(C, *size)``, anti-aliased when shrinking."""
    shrink = size[0] < ink.shape[1] or size[1] < ink.shape[2]
    out = resize(
        ink, (ink.shape[0], *size), order=1, mode="constant", cval=0.0, anti_aliasing=shrink
    )
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def fit_square(
    ink: np.ndarray, size: int, fill: float = FILL, threshold: float = INK_THRESHOLD
) -> tuple[np.ndarray, Placement]:
    """Cut the square around the ink box that the box fills to ``fill``, resized to ``size``.

    Args:
        ink: ``(C, H, W)`` ink in [0, 1], ink = 1, with some ink.
        size: output side in px.
        fill: share of the square's side spanned by the longer side of the ink box, in (0, 1].
        threshold: a pixel is ink above this.

    Returns:
        ``((C, size, size) float32 ink, placement)``; pixels outside the source are paper.

    Raises:
        ValueError: no ink, or ``fill`` outside (0, 1].
    """
    if not 0 < fill <= 1:
        raise ValueError(f"fill must be in (0, 1], not {fill}")
    box = ink_bbox(ink, threshold)
    if box is None:
        raise ValueError("image holds no ink")
    top, left, bottom, right = box
    side = max(1, math.ceil(max(bottom - top, right - left) / fill))
    y0 = (top + bottom) // 2 - side // 2
    x0 = (left + right) // 2 - side // 2
    square = np.zeros((ink.shape[0], side, side), np.float32)
    h, w = ink.shape[1:]
    ys, xs = slice(max(y0, 0), min(y0 + side, h)), slice(max(x0, 0), min(x0 + side, w))
    square[:, ys.start - y0 : ys.stop - y0, xs.start - x0 : xs.stop - x0] = ink[:, ys, xs]
    return _resize(square, (size, size)), Placement(y0, x0, side)


def unfit(image: np.ndarray, placement: Placement, shape: tuple[int, int]) -> np.ndarray:
    """Inverse of :func:`fit_square`: put a square image back on a ``shape`` paper canvas.

    Args:
        image: ``(C, S, S)`` ink in [0, 1].
        placement: where the square came from.
        shape: ``(H, W)`` of the source image.

    Returns:
        ``(C, H, W)`` float32 ink; the part of the square outside the frame is dropped.
    """
    square = _resize(image, (placement.side, placement.side))
    out = np.zeros((image.shape[0], *shape), np.float32)
    y0, x0, side = placement.top, placement.left, placement.side
    ys = slice(max(y0, 0), min(y0 + side, shape[0]))
    xs = slice(max(x0, 0), min(x0 + side, shape[1]))
    out[:, ys, xs] = square[:, ys.start - y0 : ys.stop - y0, xs.start - x0 : xs.stop - x0]
    return out


def translate_whole(
    sketch: np.ndarray, translate: Translator, resolution: int, fill: float = FILL
) -> StylizeResult:
    """Translate a whole sketch at the network's resolution (FSCG inference).

    Args:
        sketch: ``(C, H, W)`` float32 plain sketch in [0, 1], ink = 1.
        translate: batch translator ``(1, C, S, S) -> (1, C, S, S)`` ink in [0, 1].
        resolution: the network's training side ``S``.
        fill: the training normalisation's fill (stored in the checkpoint).

    Returns:
        A :class:`~sketchpatch.inference.sketch.StylizeResult` of the input's shape (no grid); a
        sketch without ink comes back unchanged (``empty``).
    """
    try:
        square, placement = fit_square(sketch, resolution, fill)
    except ValueError:
        return StylizeResult(styled=sketch.copy(), empty=True)
    styled = translate(square[None])[0]
    return StylizeResult(styled=unfit(styled, placement, sketch.shape[1:]))


def rotated_stack(
    images: Sequence[np.ndarray],
    rotation_step: float = ROTATION_STEP,
    resolution: int = RESOLUTION,
    fill: float = FILL,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Every image rotated by ``0, step, 2 step, ... < 360`` degrees and normalised.

    Args:
        images: ``(C, H, W)`` ink images (glyphs), each with ink.
        rotation_step: degrees between rotated copies (paper: 1).
        resolution: output side in px.
        fill: see :func:`fit_square`.
        out: optional preallocated ``(N, 1, C, S, S)`` uint8 array (e.g. a memmap) to fill.

    Returns:
        ``(len(images) * n_angles, 1, C, S, S)`` uint8, ink = 255, image-major order.
    """
    angles = rotations(rotation_step)
    n = len(images) * len(angles)
    c = images[0].shape[0] if images else 1
    if out is None:
        out = np.zeros((n, 1, c, resolution, resolution), np.uint8)
    for i, image in enumerate(images):
        cropped = crop_to_ink(image, pad=2)
        for j, angle in enumerate(angles):
            square, _ = fit_square(rotate_ink(cropped, float(angle)), resolution, fill)
            out[i * len(angles) + j, 0] = to_uint8(square)
    return out


def rotated_stack_cached(
    images: Sequence[np.ndarray],
    rotation_step: float,
    resolution: int,
    fill: float,
    cache_dir: str | Path,
    tag: str,
) -> Path:
    """:func:`rotated_stack` written to ``<cache_dir>/<tag>-<key>.npy`` (a memmap while it is
    filled, renamed when complete) and reused on a rerun with the same images and settings."""
    extra = f"fscg:{rotation_step}:{resolution}:{fill}"
    key = content_key([list(images)], asdict(MiningConfig()), extra=extra)
    path = Path(cache_dir) / f"{tag}-{key}.npy"
    if path.exists():
        logger.info("reusing whole-image stack %s", path)
        return path
    n = len(images) * len(rotations(rotation_step))
    c = images[0].shape[0]
    with atomic_path(path) as tmp:  # a memmap while it is filled, renamed when complete
        stack = np.lib.format.open_memmap(
            tmp, mode="w+", dtype=np.uint8, shape=(n, 1, c, resolution, resolution)
        )
        rotated_stack(images, rotation_step, resolution, fill, out=stack)
        stack.flush()
        del stack
    logger.info("%s: %d images of %d px -> %s", tag, n, resolution, path)
    return path
