"""Probe (not adopted): strips also leave plain (paper) the band next to a plain stroke
that lies just past their inner edge, outside the donor neighbour's window (the donor drew
there blind).

Patches ``quilting.quilt.strip_mask`` and runs the validation scorer with the given arguments:

    UNSEEN_REACH=6 UNSEEN_SPREAD=3 PYTHONPATH=. python \
        experiments/quality/lost_lines/unseen_notch_probe.py --style double \
        --ckpt shipped=src/sketchpatch/assets/checkpoints/double.ckpt --record OUT

``UNSEEN_REACH``: px past the band's inner edge searched for plain ink, and the depth of the
band left plain in those columns; ``UNSEEN_SPREAD``: px the columns are widened by.
"""

import importlib
import os
import sys

import numpy as np
from scipy import ndimage

from sketchpatch.imaging.sides import side_unview, side_view

quilt = importlib.import_module("sketchpatch.quilting.quilt")  # the module, not the function

REACH = int(os.environ.get("UNSEEN_REACH", "6"))
SPREAD = int(os.environ.get("UNSEEN_SPREAD", "3"))
_orig = quilt.strip_mask


def strip_mask(side: str, width: int, plain_ink: np.ndarray, notch: int = 0) -> np.ndarray:
    """The built-in strip mask, less ``REACH`` px at the band's inner edge in the columns
    where plain ink lies within ``REACH`` px past that edge and none within it."""
    band = side_view(_orig(side, width, plain_ink, notch), side).copy()
    ink = side_view(plain_ink, side)
    p = ink.shape[0]
    if REACH > 0 and width + REACH <= p:
        past = ink[width : width + REACH].any(axis=0)
        inside = ink[width - REACH : width].any(axis=0)
        cols = past & ~inside
        if SPREAD > 0:
            cols = ndimage.binary_dilation(cols, iterations=SPREAD) & ~inside
        band[width - REACH : width, cols] = False
    return side_unview(band, side)


quilt.strip_mask = strip_mask

from experiments.quality.validation import run  # noqa: E402

run.main(sys.argv[1:])
