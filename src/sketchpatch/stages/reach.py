"""Reach stage: how far from the plain strokes a style puts its ink, measured on the training
pairs (sets ``net.generator.reach=auto``, see :func:`sketchpatch.nn.generators.reach_gate`)."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

# patches measured (a seeded sample of the stack when it holds more)
MAX_PATCHES = 2000


def style_reach(
    patches: np.ndarray, quantile: float = 0.999, margin: float = 2.0, seed: int = 0
) -> int:
    """The reach (px) of a style: the ``quantile`` of the distance from each styled ink pixel
    to the nearest plain ink, plus ``margin``, rounded up.

    Only styled ink in the central half of a patch is measured (distances there are exact up
    to a quarter of the patch, the nearest plain ink outside the patch lying at least that
    far), and only in patches that hold plain ink.

    Args:
        patches: ``(N, 2, C, p, p)`` uint8 paired patches (styled, plain), ink = 255.
        quantile: share of the styled ink the reach must cover.
        margin: px added to that distance.
        seed: the sample of patches measured when there are more than :data:`MAX_PATCHES`.

    Returns:
        The reach in px, or 0 when the style's ink lies farther than a quarter of the patch
        from its strokes (no reach measurable on these patches: the gate stays off).
    """
    n, p = len(patches), patches.shape[-1]
    pick = np.random.default_rng(seed).permutation(n)[: min(n, MAX_PATCHES)]
    lo, hi = p // 4, p - p // 4
    distances = []
    for i in np.sort(pick):
        styled = np.asarray(patches[i, 0]).max(axis=0) > 127
        plain = np.asarray(patches[i, 1]).max(axis=0) > 127
        if not plain.any():
            continue
        centre = styled[lo:hi, lo:hi]
        if centre.any():
            far = ndimage.distance_transform_edt(~plain)[lo:hi, lo:hi]
            distances.append(far[centre])
    if not distances:
        return 0
    reach = float(np.quantile(np.concatenate(distances), quantile)) + margin
    return 0 if reach > p // 4 else math.ceil(reach)
