"""Built-in paired styles computed from plain line drawings (no files, no downloads).

A *plain* drawing is a ``(1, H, W)`` ``float32`` ink image in [0, 1] (ink = 1, paper = 0) of
antialiased strokes of one width. :func:`apply_style` turns any such drawing into a decorated
version by a deterministic geometric construction on its centre line, so that

* :func:`paired_exemplar` yields an aligned (styled, plain) exemplar pair, and
* the ground truth of any test sketch is ``apply_style(sketch, style)``.

Modules: :mod:`.render` (analytic capsule rasterisation), :mod:`.glyphs` (monoline glyphs),
:mod:`.library` (the stroke library, plain exemplars), :mod:`.centerline` and
:mod:`.positions` (the centre line of a drawing and positions along it), :mod:`.styles`
(the styles: :data:`STYLE_NAMES`, trained and shipped, and the validation-only
:data:`VALIDATION_STYLE_NAMES`, never shipped), :mod:`.samples` (bundled demo sketches).
"""

from sketchpatch.data.procedural.glyphs import DEFAULT_GLYPH_TEXT, glyph_sheet
from sketchpatch.data.procedural.library import plain_exemplar, stroke_library
from sketchpatch.data.procedural.render import Polyline
from sketchpatch.data.procedural.samples import sample_sketches
from sketchpatch.data.procedural.styles import (
    ALL_STYLE_NAMES,
    STYLE_NAMES,
    VALIDATION_STYLE_NAMES,
    apply_style,
    paired_exemplar,
)

__all__ = [
    "ALL_STYLE_NAMES",
    "DEFAULT_GLYPH_TEXT",
    "STYLE_NAMES",
    "VALIDATION_STYLE_NAMES",
    "Polyline",
    "apply_style",
    "glyph_sheet",
    "paired_exemplar",
    "plain_exemplar",
    "sample_sketches",
    "stroke_library",
]
