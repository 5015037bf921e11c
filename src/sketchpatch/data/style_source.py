"""Style sources: config nodes turned into the styled (and plain) images a step learns from.

One result type, :class:`StyleSource`, for three config shapes:

* :func:`load_exemplars`: a ``style`` node into the training exemplars. Kinds
  (``style.kind``): ``procedural`` (a built-in paired style drawn by
  :mod:`sketchpatch.data.procedural`), ``paired`` (``style.styled`` and ``style.plain``, two
  files or two folders matched by name), ``unpaired`` (``style.styled`` only; pairs come from
  the patch CycleGAN), ``typeface`` (``style.font`` rendered into glyphs; unpaired as well);
* :func:`whole_images`: a ``style`` (+ ``plain``) node into whole glyphs / images for the
  full-sketch CycleGAN (procedural styles: the 36 glyphs, aligned; unpaired ones: the
  styled images and the plain domain, not aligned);
* :func:`style_images`: an ``exemplar`` node into the one styled image (and its plain
  version) that Image Analogies (A', A) and neural style transfer take (paper Sec. 4.2).

Images are ``float32`` ``(C, H, W)`` in [0, 1], ink = 1.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sketchpatch.data import io, typeface
from sketchpatch.data import plain_domain as pd
from sketchpatch.data.glyph_grids import aligned_grid, procedural_glyphs
from sketchpatch.data.procedural import paired_exemplar
from sketchpatch.imaging.ink import repeat_channels

logger = logging.getLogger(__name__)

STYLE_KINDS = ("procedural", "paired", "unpaired", "typeface")

# (styled glyphs, checkpoint) -> their plain versions (a full-sketch CycleGAN's g_ab)
PlainFn = Callable[[list[np.ndarray], str], list[np.ndarray]]


@dataclass
class StyleSource:
    """Styled images of one style, their plain counterparts when known, and what they are.

    Attributes:
        name: style name.
        styled: ``(C, H, W)`` ink images of the styled domain.
        plain: those of the plain domain, or None (an unpaired style's exemplars).
        aligned: ``plain[i]`` is the plain version of ``styled[i]``.
        style_info: ``{"kind", "pattern"}`` (built-in styles give ground truth).
        source: a short description for the record.
    """

    name: str
    styled: list[np.ndarray]
    plain: list[np.ndarray] | None = None
    aligned: bool = False
    style_info: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    @property
    def paired(self) -> bool:
        """Whether every styled image has its aligned plain version."""
        return self.plain is not None and self.aligned


def _given(value: Any) -> bool:
    return value not in (None, "", "???")


def _require(style: Mapping[str, Any], *keys: str) -> None:
    missing = [k for k in keys if not _given(style.get(k))]
    if missing:
        raise io.InputError(
            f"style '{style.get('name', style.get('kind'))}' needs "
            + ", ".join(f"style.{k}=PATH" for k in missing)
        )


# -- training exemplars -----------------------------------------------------------------------
def load_exemplars(
    style: Mapping[str, Any], channels: int = 1, max_pixels: int = io.DEFAULT_MAX_PIXELS
) -> StyleSource:
    """Load the exemplar images that a ``style`` config node describes.

    Raises:
        io.InputError: for bad files (the message names the file and the problem).
        ValueError: for an unknown ``style.kind``.
    """
    kind = style.get("kind")
    name = str(style.get("name", kind))
    info = {"kind": str(kind), "pattern": style.get("pattern")}
    if kind == "procedural":
        styled, plain = paired_exemplar(
            style["pattern"],
            size=int(style.get("size", 512)),
            stroke_width=float(style.get("stroke_width", 6)),
            seed=int(style.get("seed", 0)),
        )
        styled_list, plain_list = (repeat_channels([im], channels) for im in (styled, plain))
        return StyleSource(name, styled_list, plain_list, True, info)
    if kind == "paired":
        _require(style, "styled", "plain")
        pairs = io.read_pairs(
            style["styled"], style["plain"], channels=channels, max_pixels=max_pixels
        )
        logger.info("style %s: %d paired exemplar(s)", name, len(pairs))
        return StyleSource(name, [s for _, s, _ in pairs], [p for _, _, p in pairs], True, info)
    if kind == "unpaired":
        _require(style, "styled")
        paths = io.list_images(style["styled"])
        styled = [io.read_ink(p, channels=channels, max_pixels=max_pixels) for p in paths]
        return StyleSource(name, styled, None, False, info)
    if kind == "typeface":
        _require(style, "font")
        font = typeface.find_font(style["font"], style.get("fonts_dir"))
        glyphs = typeface.render_glyphs(
            font,
            charset=style.get("charset", typeface.DEFAULT_CHARSET),
            canvas=int(style.get("canvas", 400)),
            cap_height=int(style.get("cap_height", 200)),
        )
        styled = repeat_channels(list(glyphs.values()), channels)
        return StyleSource(name, styled, None, False, info)
    raise ValueError(f"unknown style.kind {kind!r}: choose one of {STYLE_KINDS}")


# -- whole images (full-sketch CycleGAN) ------------------------------------------------------
def whole_images(
    style: Mapping[str, Any],
    plain: Mapping[str, Any] | None = None,
    channels: int = 1,
    max_pixels: int = io.DEFAULT_MAX_PIXELS,
    glyph_canvas: int | None = None,
) -> StyleSource:
    """The whole styled and plain images that a ``style`` (+ ``plain``) config describes.

    Args:
        style: the ``style`` node (``kind`` procedural, paired, unpaired or typeface).
        plain: the ``plain`` node, needed for unpaired and typeface styles.
        channels: channels of the returned images.
        max_pixels: largest image read.
        glyph_canvas: side of a drawn glyph for procedural styles (None: from the stroke width).

    Raises:
        io.InputError: bad files or fonts, or no ``plain`` node where one is needed.
    """
    kind = style.get("kind")
    name = str(style.get("name", kind))
    if kind == "procedural":
        styled, plain_images = procedural_glyphs(
            str(style["pattern"]),
            float(style.get("stroke_width", 6)),
            canvas=glyph_canvas,
            seed=int(style.get("seed", 0)),
        )
        info = {"kind": "procedural", "pattern": str(style["pattern"])}
        return StyleSource(
            name,
            repeat_channels(styled, channels),
            repeat_channels(plain_images, channels),
            True,
            info,
        )
    exemplars = load_exemplars(style, channels, max_pixels)
    info = {"kind": str(kind), "pattern": None}
    if exemplars.plain is not None:
        return StyleSource(name, exemplars.styled, exemplars.plain, True, info)
    if plain is None:
        raise io.InputError(f"style '{name}' is unpaired: it needs a plain domain (plain=...)")
    measure = str(plain.get("width_measure", "body"))
    styled_width = pd.styled_stroke_width(exemplars.styled, measure, pd.close_radius(plain))
    width = pd.target_stroke_width(plain, styled_width)
    domain = pd.build_plain_domain(plain, style, width, channels, max_pixels)
    return StyleSource(name, exemplars.styled, domain.images, False, info)


def _font_grids(spec: Mapping[str, Any], channels: int, fscg_plain: PlainFn | None) -> StyleSource:
    canvas, cap = int(spec.get("canvas", 400)), int(spec.get("cap_height", 200))
    charset = str(spec.get("charset") or typeface.DEFAULT_CHARSET)
    styled = list(typeface.render_glyphs(spec["font"], charset, canvas, cap).values())
    if _given(spec.get("fscg")):
        if fscg_plain is None:
            raise io.InputError("exemplar.fscg: no full-sketch CycleGAN to draw plain glyphs with")
        plain = fscg_plain(styled, str(spec["fscg"]))
        aligned, how = True, f"plain glyphs by FSCG {spec['fscg']}"
    else:
        font = spec.get("plain_font")
        plain = list(typeface.render_glyphs(font or None, charset, canvas, cap).values())
        aligned, how = False, f"plain glyphs of {font or 'the bundled font'} (not aligned)"
    grid_s, grid_p = aligned_grid(styled, plain)
    assert grid_p is not None
    rep = (channels, 1, 1) if channels > 1 else (1, 1, 1)
    return StyleSource(
        str(spec["font"]),
        [np.tile(grid_s, rep)],
        [np.tile(grid_p, rep)],
        aligned,
        {"kind": "typeface", "pattern": None},
        f"glyph grid of {spec['font']}; {how}",
    )


def style_images(
    spec: Mapping[str, Any], channels: int = 1, fscg_plain: PlainFn | None = None
) -> StyleSource:
    """Resolve an ``exemplar`` config node into one styled image (``styled[0]``) and, when
    known, its plain version (``plain[0]``). First source given wins:

    * ``styled`` (+ ``plain``): image files (a paired style);
    * ``builtin``: a built-in style's training exemplar (``size``, ``stroke_width``,
      ``seed``, as ``conf/style/<name>.yaml``), or with ``glyphs: true`` the 6x6 grid of its
      36 glyphs (plain and styled grids aligned);
    * ``font``: a decorative typeface's 6x6 glyph grid; the plain grid from ``fscg_plain``
      applied to every styled glyph when ``fscg`` names a checkpoint (aligned), else of
      ``plain_font`` (default Pillow's bundled font; not aligned).

    Args:
        spec: keys ``styled``, ``plain``, ``builtin``, ``glyphs``, ``size``, ``stroke_width``,
            ``seed``, ``font``, ``plain_font``, ``fscg``, ``canvas``, ``cap_height``.
        channels: channels of the returned images.
        fscg_plain: ``(styled glyphs, exemplar.fscg) -> plain glyphs``, for ``fscg``
            (:func:`sketchpatch.app.methods.fscg_plain`).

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
        return StyleSource(
            str(spec["styled"]),
            [styled],
            None if plain is None else [plain],
            plain is not None,
            {},
            f"files {spec['styled']}",
        )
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
        return StyleSource(name, [styled], [plain], True, info, source)
    if _given(spec.get("font")):
        return _font_grids(spec, channels, fscg_plain)
    raise io.InputError(
        "no style exemplar: set exemplar.styled=FILE (+ exemplar.plain=FILE), "
        "exemplar.builtin=<built-in style> or exemplar.font=FONT"
    )
