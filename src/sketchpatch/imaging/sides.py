"""A patch turned so that one of its sides is row 0: lets per-side logic (the strips of
quilting, the borders of training hybrids) be written once, for the top side."""

from __future__ import annotations

import numpy as np

SIDES = ("top", "bottom", "left", "right")


def side_view(mask: np.ndarray, side: str) -> np.ndarray:
    """``(p, p)`` ``mask`` turned (a view, no copy) so that ``side`` is row 0 and rows run
    inwards from it; undone by :func:`side_unview`."""
    if side == "top":
        return mask
    if side == "bottom":
        return mask[::-1]
    if side == "left":
        return mask.T
    if side == "right":
        return mask.T[::-1]
    raise ValueError(f"side must be one of {SIDES}, got {side!r}")


def side_unview(view: np.ndarray, side: str) -> np.ndarray:
    """Undo :func:`side_view` (a view): ``side_unview(side_view(m, s), s)`` is ``m``."""
    if side == "right":
        return view[::-1].T
    return side_view(view, side)
