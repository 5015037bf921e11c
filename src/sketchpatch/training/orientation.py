"""How a style's ornaments are oriented, and the augmentation that keeps them learnable.

``relative``: the ornaments follow the strokes (outlines, beads, barbs: the paper's case),
so pairs rotated with their strokes are pairs of the same style. ``fixed``: they keep fixed
angles on the page (45-degree hatching), so a rotated pair teaches another angle for the
same stroke direction. ``auto`` measures which on aligned (styled, plain) exemplars.
"""

from __future__ import annotations

import numpy as np

from sketchpatch.data.style_source import StyleSource

ORIENTATIONS = ("relative", "fixed")
HALF_TURN = 180.0


def augmentation_for(orientation: str, rotation_step: float, flip: bool) -> tuple[float, bool]:
    """The mining rotation step and hybrid flips that keep a style learnable.

    ``relative``: as given (rotated and flipped pairs are pairs of the same style). ``fixed``:
    a rotation by ``a`` or a single flip turns a page-fixed ornament (45-degree hatching)
    into another angle for the same stroke direction, so a network taught all of them
    learns none and draws their mean (outlines with smudges); only the half turn, which
    maps every line onto itself, and no flips are kept.

    Returns:
        ``(rotation_step in degrees, flip)``.

    Raises:
        ValueError: an unknown orientation.
    """
    if orientation == "relative":
        return float(rotation_step), bool(flip)
    if orientation == "fixed":
        return HALF_TURN, False
    raise ValueError(f"style.orientation must be one of {ORIENTATIONS}, got {orientation!r}")


# style.orientation=auto: "fixed" when the exemplar's ornaments keep one angle on the page at
# least this consistently and this many times more than one angle to their strokes (built-in
# exemplars: hatched 1.00 on the page vs 0.06 to the strokes; beads, double, barbed 0.04-0.06
# vs 0.73-0.99; typefaces after centre-line pairing: Monoton's stripes 0.61 vs 0.93, Cabin
# Sketch's outline-and-hatching 0.96 vs 0.52, which stays relative: mined with the half turn
# only, its 36 glyphs gave 12 k pairs instead of 177 k and the model missed the style, style
# distance ratio 0.36 against 0.12 with rotations, experiments/typefaces/unpaired_typeface)
FIXED_MIN_CONSISTENCY = 0.5
FIXED_MIN_RATIO = 2.0


def measured_orientation(exemplars: StyleSource) -> tuple[str, str]:
    """Whether a style's ornaments follow its strokes or keep fixed angles on the page.

    Measured on the aligned exemplar pairs with
    :func:`~sketchpatch.evaluation.metrics.orientation_consistencies`, relative to the plain
    strokes and to the image axes (means over the pairs).

    Returns:
        ``("relative" | "fixed", reason)``; ``"relative"`` (the paper's case) for unpaired
        styles, which have no plain strokes to measure against.
    """
    from sketchpatch.evaluation.metrics import orientation_consistencies

    if not exemplars.paired or not exemplars.plain:
        return "relative", "no plain exemplar to measure against"
    pairs = list(zip(exemplars.styled, exemplars.plain, strict=True))
    to_strokes, on_page = np.nanmean([orientation_consistencies(s, p) for s, p in pairs], axis=0)
    fixed = on_page >= FIXED_MIN_CONSISTENCY and on_page >= FIXED_MIN_RATIO * to_strokes
    reason = (
        f"ornament angle consistency on the page {on_page:.2f}, to the strokes {to_strokes:.2f}"
    )
    return ("fixed" if fixed else "relative"), reason
