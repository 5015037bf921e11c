"""Hybrid patches: styled borders pasted onto plain patches (paper Sec. 3.2, Fig. 2).

A hybrid is the plain patch with the styled patch copied into its top ``t`` rows, bottom ``b``
rows, left ``l`` and right ``r`` columns. Two sampling rules for ``(t, b, l, r)``:

* ``"paper"``: each integer in ``[0, p/2 - delta]``; 0 with probability 0.5, the other values
  sharing the other 0.5 equally.
* ``"reference"`` (the authors' code): with probability 0.5 the hybrid is fully plain;
  otherwise each side independently (probability 0.5) gets an extent uniform in
  ``[p/16, p/2]``.
"""

from __future__ import annotations

import numpy as np

HYBRID_RULES = ("paper", "reference", "none")


def sample_extents(
    rng: np.random.Generator,
    patch_size: int = 64,
    rule: str = "reference",
    delta: int = 8,
    p_plain: float = 0.5,
) -> tuple[int, int, int, int]:
    """Draw the styled border extents ``(top, bottom, left, right)`` in px.

    Args:
        rng: random generator.
        patch_size: ``p``.
        rule: ``"paper"``, ``"reference"`` or ``"none"`` (always fully plain: no hybrids, the
            patch-pix2pix ablation).
        delta: paper rule only: extents go up to ``p/2 - delta`` (our choice: 8 px, leaving a
            plain core of at least 16 px).
        p_plain: probability of a zero extent (paper) or of a fully plain hybrid (reference).
    """
    half = patch_size // 2
    if rule == "none":
        return 0, 0, 0, 0
    if rule == "paper":
        high = half - delta
        if high < 1:
            raise ValueError("paper rule needs p/2 - delta >= 1")
        zero = rng.random(4) < p_plain
        values = rng.integers(1, high + 1, size=4)
        return tuple(int(v) for v in np.where(zero, 0, values))  # type: ignore[return-value]
    if rule == "reference":
        if rng.random() < p_plain:
            return 0, 0, 0, 0
        sides = rng.random(4) < 0.5
        values = rng.integers(patch_size // 16, half + 1, size=4)
        return tuple(int(v) for v in np.where(sides, values, 0))  # type: ignore[return-value]
    raise ValueError(f"unknown hybrid rule {rule!r}: choose one of {HYBRID_RULES}")


def extents_mask(extents: tuple[int, int, int, int], patch_size: int = 64) -> np.ndarray:
    """``(p, p)`` bool mask, True where the hybrid takes the styled patch."""
    t, b, left, r = extents
    mask = np.zeros((patch_size, patch_size), dtype=bool)
    if t:
        mask[:t] = True
    if b:
        mask[patch_size - b :] = True
    if left:
        mask[:, :left] = True
    if r:
        mask[:, patch_size - r :] = True
    return mask


def make_hybrid(styled: np.ndarray, plain: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Styled where ``mask`` is True, plain elsewhere; arrays ``(C, p, p)``, mask ``(p, p)``."""
    return np.where(mask[None], styled, plain)


def random_flip(rng: np.random.Generator) -> str:
    """One of ``"none"``, ``"ud"``, ``"lr"``, each with probability 1/3 (reference)."""
    return ("none", "ud", "lr")[int(rng.integers(3))]


def apply_flip(array: np.ndarray, flip: str) -> np.ndarray:
    """Flip a ``(..., H, W)`` array up-down (``"ud"``), left-right (``"lr"``) or not."""
    if flip == "ud":
        return array[..., ::-1, :]
    if flip == "lr":
        return array[..., ::-1]
    return array
