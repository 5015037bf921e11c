"""Hybrid patches: styled borders pasted onto plain patches (paper Sec. 3.2, Fig. 2).

A hybrid is the plain patch with the styled patch copied into its top ``t`` rows, bottom ``b``
rows, left ``l`` and right ``r`` columns. Two sampling rules for ``(t, b, l, r)``:

* ``"paper"``: each integer in ``[0, p/2 - delta]``; 0 with probability 0.5, the other values
  sharing the other 0.5 equally.
* ``"reference"`` (the authors' code): with probability 0.5 the hybrid is fully plain;
  otherwise each side independently (probability 0.5) gets an extent uniform in
  ``[p/16, p/2]``.

Spill borders (:func:`spill_extents`, ``data.hybrid.spill``): a border whose edge falls just
past a stroke that lies inside the styled strip, where the stroke's decoration spills into
the plain interior and the plain input there is empty. At inference this is how a stroke
running along a patch row meets the next patch (its plain ink is under the finished
neighbour's strip), and the networks drop that decoration (``experiments/quality/
lost_lines``); uniform extents meet the case rarely, so a share of the borders is moved there.

With a context ring (``data.hybrid.context``: the crops are ``p + 2 m`` px, the window their
centre), the extents are drawn for the window and each styled side styles its ring too
(:func:`ringed_extents`), as the canvas around a window looks at inference (``grid.context``).
"""

from __future__ import annotations

import numpy as np

from sketchpatch.imaging.sides import SIDES, side_view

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


def spill_scores(
    styled: np.ndarray, plain: np.ndarray, low: int, high: int, reach: int = 4
) -> np.ndarray:
    """How much decoration a top border of each extent ``e`` in ``[low, high]`` would leave
    without its plain source: the styled ink in rows ``[e, e + reach)`` of columns whose plain
    ink lies in rows ``[e - reach, e)`` (inside the strip) and not in ``[e, e + reach)``.

    Args:
        styled, plain: ``(p, p)`` bool ink masks of a paired patch.
        low, high: the extents tried (px, ``1 <= low <= high < p``).
        reach: how far decoration reaches from its stroke (px).

    Returns:
        ``(high - low + 1,)`` int pixel counts, 0 where the edge spills nothing.
    """
    p = plain.shape[0]
    zero = np.zeros((1, plain.shape[1]), np.int32)
    cp = np.concatenate([zero, np.cumsum(plain, axis=0, dtype=np.int32)])
    cs = np.concatenate([zero, np.cumsum(styled, axis=0, dtype=np.int32)])
    e = np.arange(low, high + 1)
    inner = np.minimum(e + reach, p)
    source = cp[e] - cp[np.maximum(e - reach, 0)] > 0
    covered = cp[inner] - cp[e] > 0
    return ((cs[inner] - cs[e]) * (source & ~covered)).sum(axis=1)


def spill_extents(
    rng: np.random.Generator,
    styled: np.ndarray,
    plain: np.ndarray,
    extents: tuple[int, int, int, int],
    reach: int = 4,
) -> tuple[int, int, int, int]:
    """Move each non-zero border of ``extents`` (top, bottom, left, right) to an extent whose
    edge spills decoration (:func:`spill_scores`), drawn with probability proportional to
    the spill, within ``[p/16, p/2]``; a side without such an extent keeps its own.

    Args:
        rng: random generator.
        styled, plain: ``(C, p, p)`` arrays, ink high (uint8 0..255 or float in [0, 1]).
        extents: the sampled borders (px).
        reach: see :func:`spill_scores`.
    """
    p = plain.shape[-1]
    scale = 255 if plain.dtype == np.uint8 else 1.0
    s_ink, p_ink = styled.max(axis=0) > 0.5 * scale, plain.max(axis=0) > 0.5 * scale
    low, high = max(1, p // 16), p // 2
    out = list(extents)
    for index, side in enumerate(SIDES):  # the order of ``extents``
        if not extents[index]:
            continue
        scores = spill_scores(side_view(s_ink, side), side_view(p_ink, side), low, high, reach)
        scores = scores.astype(np.float64)
        if scores.sum() > 0:
            out[index] = int(low + rng.choice(len(scores), p=scores / scores.sum()))
    return tuple(out)  # type: ignore[return-value]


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


def ringed_extents(extents: tuple[int, int, int, int], context: int) -> tuple[int, int, int, int]:
    """The borders of a window's ``extents`` in a crop with ``context`` px of ring around
    it: a styled side also styles the ring beyond it (a finished neighbour covers both, as
    at inference), an unstyled side leaves its ring plain."""
    return tuple(e + context if e else 0 for e in extents)  # type: ignore[return-value]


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
