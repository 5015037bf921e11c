"""The style images that Image Analogies (A', A) and neural style transfer (style) are given.

An ``exemplar`` config node picks one source (first match wins):

* ``styled`` (+ ``plain``): image files; A' = the styled exemplar, A = its aligned plain
  version (a paired style);
* ``builtin``: a built-in procedural style drawn in code: its training exemplar
  (``size``, ``stroke_width``, ``seed``, as ``conf/style/<name>.yaml``), or with
  ``glyphs: true`` the 6x6 grid of its 36 glyphs (plain and styled grids aligned);
* ``font``: a decorative typeface's 6x6 glyph grid (paper Sec. 4.2); A is the glyph grid of
  ``fscg``'s styled-to-plain generator applied to every styled glyph (the paper's way, aligned)
  or, without ``fscg``, of ``plain_font`` (default Pillow's bundled font; not aligned).

Images are ``float32`` ``(C, H, W)`` in [0, 1], ink = 1.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sketchpatch.baselines.fscg import translate_whole
from sketchpatch.data import io, typeface
from sketchpatch.data.procedural import paired_exemplar
from sketchpatch.data.whole_images import aligned_grid, procedural_glyphs
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_generator

logger = logging.getLogger(__name__)


@dataclass
class StyleImages:
    """A styled image, its plain counterpart when known, and what they are.

    Attributes:
        styled: ``(C, H, W)`` ink (A' / the NST style image).
        plain: ``(C, H, W)`` ink of the same size (A), or None.
        aligned: whether ``plain`` is pixel-aligned with ``styled``.
        style_info: ``{"kind", "pattern"}`` (built-in styles give ground truth).
        source: a short description for the record.
    """

    styled: np.ndarray
    plain: np.ndarray | None
    aligned: bool
    style_info: dict[str, Any] = field(default_factory=dict)
    source: str = ""


def _given(value: Any) -> bool:
    return value not in (None, "", "???")


def _font_grids(spec: Mapping[str, Any], channels: int) -> StyleImages:
    canvas, cap = int(spec.get("canvas", 400)), int(spec.get("cap_height", 200))
    charset = str(spec.get("charset") or typeface.DEFAULT_CHARSET)
    styled = list(typeface.render_glyphs(spec["font"], charset, canvas, cap).values())
    if _given(spec.get("fscg")):
        plain = _fscg_plain(styled, str(spec["fscg"]))
        aligned, how = True, f"plain glyphs by FSCG {spec['fscg']}"
    else:
        font = spec.get("plain_font")
        plain = list(typeface.render_glyphs(font or None, charset, canvas, cap).values())
        aligned, how = False, f"plain glyphs of {font or 'the bundled font'} (not aligned)"
    grid_s, grid_p = aligned_grid(styled, plain)
    assert grid_p is not None
    rep = (channels, 1, 1) if channels > 1 else (1, 1, 1)
    return StyleImages(
        np.tile(grid_s, rep),
        np.tile(grid_p, rep),
        aligned,
        {"kind": "typeface", "pattern": None},
        f"glyph grid of {spec['font']}; {how}",
    )


def _fscg_plain(styled: list[np.ndarray], ckpt: str) -> list[np.ndarray]:
    """Plain version of each styled glyph by a full-sketch CycleGAN's ``g_ab``."""
    g_ab, meta = load_generator(ckpt, kind="fscg", prefix="g_ab.")
    translate = torch_translator(g_ab)
    res, fill = int(meta["resolution"]), float(meta.get("fill", 0.8))
    return [translate_whole(g, translate, res, fill).styled for g in styled]


def style_images(spec: Mapping[str, Any], channels: int = 1) -> StyleImages:
    """Resolve an ``exemplar`` config node (see the module docstring).

    Args:
        spec: keys ``styled``, ``plain``, ``builtin``, ``glyphs``, ``size``, ``stroke_width``,
            ``seed``, ``font``, ``plain_font``, ``fscg``, ``canvas``, ``cap_height``.
        channels: channels of the returned images.

    Raises:
        io.InputError: no source given, or unreadable files / fonts.
    """
    if _given(spec.get("styled")):
        styled = io.read_ink(spec["styled"], channels=channels)
        plain = (
            io.read_ink(spec["plain"], channels=channels) if _given(spec.get("plain")) else None
        )
        if plain is not None and plain.shape != styled.shape:
            raise io.InputError(
                f"{spec['plain']}: plain exemplar {plain.shape[1:]} differs in size from the "
                f"styled one {styled.shape[1:]}"
            )
        return StyleImages(styled, plain, plain is not None, {}, f"files {spec['styled']}")
    if _given(spec.get("builtin")):
        name = str(spec["builtin"])
        width, seed = float(spec.get("stroke_width", 6)), int(spec.get("seed", 0))
        info = {"kind": "procedural", "pattern": name}
        if spec.get("glyphs", False):
            styled_g, plain_g = procedural_glyphs(name, width, seed=seed)
            grid_s, grid_p = aligned_grid(styled_g, plain_g)
            images = (grid_s, grid_p)
            source = f"6x6 glyph grid of the built-in style {name}"
        else:
            images = paired_exemplar(name, int(spec.get("size", 512)), width, seed)
            source = f"training exemplar of the built-in style {name}"
        styled, plain = (np.repeat(im, channels, axis=0) for im in images)
        return StyleImages(styled, plain, True, info, source)
    if _given(spec.get("font")):
        return _font_grids(spec, channels)
    raise io.InputError(
        "no style exemplar: set exemplar.styled=FILE (+ exemplar.plain=FILE), "
        "exemplar.builtin=<built-in style> or exemplar.font=FONT"
    )
