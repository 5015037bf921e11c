"""Clean-up of a quilted canvas: faint grey on the paper, and islands left by margin patches.

Images are ``(C, H, W)`` float32 ink in [0, 1] (ink = 1, paper = 0). ``scipy.ndimage`` is
imported on first use (a fifth of a second that a call pays only once its patches are being
translated: see :data:`SCIPY_MODULES`, which :func:`sketchpatch.inference.sketch.stylize_array`
preloads in the background).
"""

from __future__ import annotations

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD

# Output ink fainter than this, where the plain input is paper, becomes paper (the faint grey
# a generator leaves in empty parts of a patch; 0 turns the clean-up off).
CLEAN_PAPER = 0.15

# What the clean-up imports on first use.
SCIPY_MODULES = ("scipy.ndimage",)


def clean_paper(styled: np.ndarray, plain: np.ndarray, level: float) -> np.ndarray:
    """Set to paper every pixel that is paper in the plain input and fainter than ``level``
    in the output (the faint grey a generator leaves in empty parts of a patch).

    Args:
        styled: ``(C, H, W)`` output ink.
        plain: ``(C, H, W)`` plain input ink on the same canvas.
        level: ink below this becomes 0 (0 turns the clean-up off).

    Returns:
        A cleaned copy; pixels with ink in the input are never changed.
    """
    if level <= 0:
        return styled
    faint = (styled.max(axis=0) < level) & (plain.max(axis=0) <= 0)
    return _to_paper(styled, faint)


def _to_paper(styled: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """A copy of ``(C, H, W)`` ``styled`` with the ``(H, W)`` ``mask`` pixels set to paper."""
    return np.where(mask, styled.dtype.type(0), styled)


def components_touching(ink: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``(H, W)`` bool: the 8-connected components of ``ink`` that have a pixel in ``mask``."""
    from scipy import ndimage as ndi

    labels, n = ndi.label(ink, structure=np.ones((3, 3), bool))
    if n == 0:
        return np.zeros_like(ink)
    return np.isin(labels, np.unique(labels[ink & mask])) & ink


def drop_islands(
    after: np.ndarray, before: np.ndarray, threshold: float = INK_THRESHOLD
) -> np.ndarray:
    """Undo ink that a completion pass drew unconnected to any ink that was already there.

    Margin patches should only finish ornaments that spill out of a stroke; strokes they
    invent from nothing (8-connected ink components of ``after`` that touch no ink of
    ``before``) are reset to ``before``.

    Args:
        after: ``(C, H, W)`` canvas after the pass.
        before: ``(C, H, W)`` canvas before it.
        threshold: a pixel is ink above this.

    Returns:
        ``after`` with the invented islands replaced by ``before``'s pixels.
    """
    ink_after = after.max(axis=0) > threshold
    island = ink_after & ~components_touching(ink_after, before.max(axis=0) > threshold)
    if not island.any():
        return after
    out = after.copy()
    out[:, island] = before[:, island]
    return out


def drop_detached(
    styled: np.ndarray, plain: np.ndarray, reach: float, threshold: float = INK_THRESHOLD
) -> np.ndarray:
    """Clear output ink that lies wholly away from the sketch's strokes.

    A generator sometimes draws stray fragments (dashes, boxes) in the empty part of a patch.
    Every 8-connected component of output ink with no pixel within ``reach`` px (Euclidean)
    of the plain sketch's ink is set to paper, and so is every faint pixel (not ink) beyond
    ``reach`` that does not border kept ink (the grey haze such fragments leave). Ornaments
    attached to a stroke, or that come within ``reach`` of one, are kept whatever their
    extent, with their anti-aliased rim.

    Args:
        styled: ``(C, H, W)`` output ink.
        plain: ``(C, H, W)`` plain input ink on the same canvas.
        reach: how far (px) from a stroke a component may lie and still be kept; 0: off.
        threshold: a pixel is ink above this.

    Returns:
        A cleaned copy (or ``styled`` itself when nothing is cleared).
    """
    from scipy import ndimage as ndi

    ink_in = plain.max(axis=0) > threshold
    if reach <= 0 or not ink_in.any():
        return styled
    near = ndi.distance_transform_edt(~ink_in) <= reach
    keep = components_touching(styled.max(axis=0) > threshold, near)
    rim = ndi.binary_dilation(keep, np.ones((3, 3), bool))
    clear = ~near & ~rim & (styled.max(axis=0) > 0)
    return _to_paper(styled, clear) if clear.any() else styled
