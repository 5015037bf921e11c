"""Rendering typefaces into glyph exemplars (one ink image per character) and glyph grids.

Glyph images follow the package convention: ``float32`` ``(1, H, W)`` in ``[0, 1]``,
ink = 1 on paper = 0, antialiased.

Fonts are found by :func:`find_font` in, in order: the given path, an explicit folder, every
folder of ``$SKETCHPATCH_FONTS`` (``os.pathsep``-separated),
``~/.local/share/sketchpatch/fonts`` and last the fonts bundled with the package
(:func:`bundled_fonts_dir`: Akronim, SIL Open Font License 1.1). ``.ttf``, ``.otf`` and
``.ttc`` files are read by Pillow's FreeType; ``.woff`` / ``.woff2`` need the optional
``woff`` extra (fontTools, and brotli for woff2).
"""

from __future__ import annotations

import io
import logging
import math
import os
from importlib import resources
from pathlib import Path
from types import ModuleType

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from sketchpatch.data.io import InputError
from sketchpatch.imaging.ink import ink_bbox

logger = logging.getLogger(__name__)

DEFAULT_CHARSET = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
FONTS_ENV = "SKETCHPATCH_FONTS"
FONT_SUFFIXES: tuple[str, ...] = (".ttf", ".otf", ".ttc", ".woff", ".woff2")

# Glyphs whose mean ink-box height sets the scale of every font (the reference implementation
# matches the boxes of these four to a Roboto rendering).
REFERENCE_GLYPHS = "OSGI"
# A code point no font maps: what a font draws for it is its "missing glyph" (.notdef).
_SURELY_MISSING = "\U0010fffd"
# Name shown in messages for Pillow's bundled font.
_BUNDLED_NAME = "Pillow's bundled font (Aileron Regular)"


def default_fonts_dir() -> Path:
    """The user's font folder searched last by :func:`find_font`.

    Returns:
        ``~/.local/share/sketchpatch/fonts`` (``~`` is the current user's home).
    """
    return Path.home() / ".local" / "share" / "sketchpatch" / "fonts"


def bundled_fonts_dir() -> Path:
    """The folder of fonts shipped inside the package, searched after the user's folders.

    Returns:
        ``sketchpatch/assets/fonts`` of the installed package (each font with its licence).
    """
    return Path(str(resources.files("sketchpatch").joinpath("assets", "fonts")))


def _shown(folder: Path) -> str:
    """A folder as shown to the user, with the home folder written as ``~``."""
    try:
        return "~/" + folder.relative_to(Path.home()).as_posix()
    except ValueError:
        return str(folder)


def find_font(name_or_path: str | Path, fonts_dir: str | Path | None = None) -> Path:
    """Locate a font file.

    An existing file path is returned as is. Otherwise its file name is looked for in
    ``fonts_dir``, then in each folder of ``$SKETCHPATCH_FONTS`` (``os.pathsep``-separated),
    then in :func:`default_fonts_dir`, then in :func:`bundled_fonts_dir` (so a font of the
    user's own overrides a bundled one of the same name). A name without a font suffix also
    matches ``NAME.ttf``, ``NAME.otf``, ``NAME.ttc``, ``NAME.woff`` and ``NAME.woff2``.

    Args:
        name_or_path: a path or a bare file name such as ``"Glazkrak.ttf"``.
        fonts_dir: an extra folder searched first.

    Returns:
        Path of the font file.

    Raises:
        InputError: not found; the one-line message says where to put the file.
    """
    given = Path(name_or_path).expanduser()
    if given.is_file():
        return given
    folders: list[Path] = []
    if fonts_dir is not None:
        folders.append(Path(fonts_dir).expanduser())
    env = os.environ.get(FONTS_ENV, "")
    folders.extend(Path(p).expanduser() for p in env.split(os.pathsep) if p)
    folders.extend([default_fonts_dir(), bundled_fonts_dir()])
    names = [given.name]
    if given.suffix.lower() not in FONT_SUFFIXES:
        names.extend(given.name + suffix for suffix in FONT_SUFFIXES)
    for folder in folders:
        for name in names:
            candidate = folder / name
            if candidate.is_file():
                logger.debug("font %r found at %s", str(name_or_path), candidate)
                return candidate
    raise InputError(
        f"font {str(name_or_path)!r} not found: put it in {_shown(default_fonts_dir())} "
        f"(or a folder named by ${FONTS_ENV}), or pass style.font=PATH"
    )


def _fonttools_ttlib() -> ModuleType | None:
    """``fontTools.ttLib`` when the optional fontTools package is installed, else None."""
    try:
        from fontTools import ttLib
    except ImportError:
        return None
    return ttLib


def _font_name(path: Path | None) -> str:
    return _BUNDLED_NAME if path is None else path.name


def load_font(path: str | Path | None, size: float) -> ImageFont.FreeTypeFont:
    """Load a typeface at a given size.

    ``None`` is the plain sans-serif font bundled inside Pillow (``ImageFont.load_default``,
    a FreeType font since Pillow 10.1): **Aileron Regular**, a regular-weight sans serif.
    Its stroke weight, measured on the glyphs :func:`render_glyphs` gives at
    ``cap_height=200`` as the median of twice the distance transform on the skeleton of the
    glyph binarised at 0.5 (scipy.ndimage + skimage.morphology.skeletonize), is **22.6 px**
    over the 36 default glyphs ('O' 23.3 px, 'I' 24 px), about 0.11 of the cap height. For
    comparison, the same measure gives 24.7 px for DejaVu Sans and 43.8 px for DejaVu Sans
    Bold (measured with Pillow 13.0).

    Args:
        path: a font file or a name for :func:`find_font`; None for Pillow's bundled font.
        size: em size in px (fractional sizes allowed).

    Returns:
        A Pillow FreeType font. WOFF / WOFF2 files are converted in memory to TrueType.

    Raises:
        InputError: the font is missing, of an unsupported type, unreadable, or a WOFF file
            without the optional fontTools (and brotli) packages.
    """
    if path is None:
        font = ImageFont.load_default(size)
        if not isinstance(font, ImageFont.FreeTypeFont):
            raise InputError(
                "Pillow's bundled font needs Pillow built with FreeType; pass style.font=PATH"
            )
        return font
    path = find_font(path)
    suffix = path.suffix.lower()
    if suffix not in FONT_SUFFIXES:
        shown = suffix or "(none)"
        raise InputError(
            f"{path}: unsupported font type {shown} (expected one of {', '.join(FONT_SUFFIXES)})"
        )
    if suffix in (".woff", ".woff2"):
        source: str | io.BytesIO = io.BytesIO(_woff_to_sfnt(path))
    else:
        source = str(path)
    try:
        return ImageFont.truetype(source, size)
    except OSError as err:
        raise InputError(f"{path}: cannot read font ({' '.join(str(err).split())})") from err


def _woff_to_sfnt(path: Path) -> bytes:
    """Decompress a WOFF / WOFF2 font with fontTools into plain TrueType / OpenType bytes."""
    ttlib = _fonttools_ttlib()
    hint = "pip install 'sketchpatch[woff]'"
    if ttlib is None:
        raise InputError(f"{path}: WOFF fonts need the optional 'woff' extra: {hint}")
    try:
        tt = ttlib.TTFont(str(path))
        tt.flavor = None
        out = io.BytesIO()
        tt.save(out)
    except ImportError as err:  # woff2 without brotli
        raise InputError(f"{path}: WOFF2 fonts need brotli, in the 'woff' extra: {hint}") from err
    except Exception as err:  # fontTools raises many kinds of errors on bad data
        raise InputError(f"{path}: cannot read font ({' '.join(str(err).split())})") from err
    return out.getvalue()


def _cmap(font: ImageFont.FreeTypeFont) -> set[int] | None:
    """Code points the font maps to a glyph, or None when fontTools is unavailable or fails."""
    ttlib = _fonttools_ttlib()
    if ttlib is None:
        return None
    data = getattr(font, "font_bytes", None)
    source = io.BytesIO(data) if data else font.path
    try:
        cmap = ttlib.TTFont(source, fontNumber=font.index, lazy=True).getBestCmap()
    except Exception as err:  # an unreadable cmap: fall back to comparing renderings
        logger.debug("cannot read the cmap of %s: %s", font.getname(), err)
        return None
    return None if cmap is None else set(cmap)


def _render(font: ImageFont.FreeTypeFont, char: str) -> np.ndarray:
    """One character as ``(H, W)`` float32 ink (ink = 1), cropped to its non-zero pixels."""
    left, top, right, bottom = font.getbbox(char)
    margin = 2
    width, height = right - left + 2 * margin, bottom - top + 2 * margin
    if width <= 2 * margin or height <= 2 * margin:
        return np.zeros((0, 0), dtype=np.float32)
    image = Image.new("L", (width, height), 0)
    ImageDraw.Draw(image).text((margin - left, margin - top), char, font=font, fill=255)
    ink = np.asarray(image, dtype=np.float32) / 255.0
    box = ink_bbox(ink, threshold=0.0)
    if box is None:
        return np.zeros((0, 0), dtype=np.float32)
    t, lft, b, r = box
    return np.ascontiguousarray(ink[t:b, lft:r])


def _box_height(glyph: np.ndarray) -> int:
    """Height of the ink bounding box (ink threshold of ``sketchpatch.imaging.ink``), 0 when
    empty."""
    box = ink_bbox(glyph) if glyph.size else None
    return 0 if box is None else box[2] - box[0]


def _missing(font: ImageFont.FreeTypeFont, charset: str) -> list[str]:
    """Characters of ``charset`` the font lacks or renders as nothing, in charset order."""
    cmap = _cmap(font)
    notdef = None if cmap is not None else _render(font, _SURELY_MISSING)
    missing = []
    for char in dict.fromkeys(charset):
        if cmap is not None and ord(char) not in cmap:
            missing.append(char)
            continue
        glyph = _render(font, char)
        empty = _box_height(glyph) == 0
        is_notdef = (
            notdef is not None and glyph.shape == notdef.shape and np.allclose(glyph, notdef)
        )
        if empty or is_notdef:
            missing.append(char)
    return missing


def _mean_reference_height(font: ImageFont.FreeTypeFont, refs: str) -> float:
    return float(np.mean([_box_height(_render(font, c)) for c in refs]))


def render_glyphs(
    font: str | Path | None,
    charset: str = DEFAULT_CHARSET,
    canvas: int = 400,
    cap_height: int = 200,
) -> dict[str, np.ndarray]:
    """Render each character of a typeface centred on its own square ink canvas.

    Scale rule, the same for every font so that all fonts share one cap height: render
    O, S, G and I (those of them the font has; all of ``charset`` if it has none) at a probe
    size, measure the mean height of their ink bounding boxes (pixels above the ink threshold
    of ``sketchpatch.imaging.ink``), and choose the font size so that this mean equals
    ``cap_height`` px (refined over a few renderings, to within half a pixel where hinting
    allows). Each glyph's ink bounding box is centred on the canvas.

    Args:
        font: font file or name (see :func:`find_font`), or None for Pillow's bundled font.
        charset: the characters to render (duplicates are rendered once).
        canvas: side of each square output canvas, px.
        cap_height: target mean ink-box height of O, S, G, I, px.

    Returns:
        ``{char: (1, canvas, canvas) float32 ink}`` in charset order, ink = 1, antialiased.

    Raises:
        InputError: the font cannot be loaded; it lacks or renders empty some characters (all
            are listed in one message); or a glyph does not fit on the canvas.
    """
    if canvas < 1 or cap_height < 1:
        raise ValueError(f"canvas and cap_height must be positive, not {canvas}, {cap_height}")
    path = None if font is None else find_font(font)
    name = _font_name(path)
    probe_size = cap_height / 0.7  # cap height is about 0.7 em in most Latin typefaces
    probe = load_font(path, probe_size)
    missing = _missing(probe, charset)
    if missing:
        listed = ", ".join(_quote(c) for c in missing)
        raise InputError(f"{name}: missing or empty glyphs: {listed}")
    chars = list(dict.fromkeys(charset))
    if not chars:
        raise ValueError("charset is empty")
    refs = "".join(c for c in REFERENCE_GLYPHS if c not in _missing(probe, REFERENCE_GLYPHS))
    if not refs:
        logger.warning("%s: has none of %s; scaling by all its glyphs", name, REFERENCE_GLYPHS)
        refs = "".join(chars)
    size = probe_size * cap_height / _mean_reference_height(probe, refs)
    best_size, best_err = size, math.inf
    for _ in range(4):
        measured = _mean_reference_height(probe.font_variant(size=size), refs)
        err = abs(measured - cap_height)
        if err < best_err:
            best_size, best_err = size, err
        if err <= 0.5:
            break
        size *= cap_height / measured
    logger.debug(
        "%s: size %.2f px gives cap height %d +- %.2f", name, best_size, cap_height, best_err
    )
    sized = probe.font_variant(size=best_size)
    glyphs: dict[str, np.ndarray] = {}
    too_big = []
    for char in chars:
        glyph = _render(sized, char)
        h, w = glyph.shape
        if h > canvas or w > canvas:
            too_big.append(f"{_quote(char)} is {w}x{h}")
            continue
        out = np.zeros((1, canvas, canvas), dtype=np.float32)
        top, left = (canvas - h) // 2, (canvas - w) // 2
        out[0, top : top + h, left : left + w] = glyph
        glyphs[char] = out
    if too_big:
        raise InputError(
            f"{name}: glyphs larger than the {canvas}x{canvas} canvas at cap height "
            f"{cap_height}: {', '.join(too_big)} (raise canvas or lower cap_height)"
        )
    return glyphs


def _quote(char: str) -> str:
    """A character in single quotes, escaped when it is not printable."""
    text = repr(char)
    return text if text.startswith("'") else f"'{char}'"


def glyph_grid(
    glyphs: dict[str, np.ndarray], cols: int = 6, cell: int | None = None
) -> np.ndarray:
    """Tile glyphs, each cropped to its ink and centred in an equal square cell.

    With the 36 default glyphs and ``cols=6`` this is the 6x6 grid the paper gives neural
    style transfer as its style image.

    Args:
        glyphs: ``{char: (1, H, W) ink}``, ink = 1, in the order to tile (row-major).
        cols: cells per row.
        cell: side of each cell in px; None for the largest cropped glyph side plus a margin
            of an eighth of it on each side.

    Returns:
        ``(1, rows * cell, cols * cell)`` float32 ink in [0, 1], rows = ceil(n / cols);
        glyphs without ink leave their cell empty.

    Raises:
        ValueError: no glyphs, ``cols < 1``, or a glyph larger than ``cell``.
    """
    if not glyphs:
        raise ValueError("glyph_grid needs at least one glyph")
    if cols < 1:
        raise ValueError(f"cols must be at least 1, not {cols}")
    crops = []
    for char, glyph in glyphs.items():
        plane = np.asarray(glyph, dtype=np.float32)
        plane = plane.max(axis=0) if plane.ndim == 3 else plane
        box = ink_bbox(plane, threshold=0.0)
        crops.append((char, None if box is None else plane[box[0] : box[2], box[1] : box[3]]))
    largest = max((max(c.shape) for _, c in crops if c is not None), default=1)
    if cell is None:
        cell = largest + 2 * max(1, math.ceil(largest / 8))
    rows = math.ceil(len(crops) / cols)
    grid = np.zeros((1, rows * cell, cols * cell), dtype=np.float32)
    for i, (char, crop) in enumerate(crops):
        if crop is None:
            continue
        h, w = crop.shape
        if h > cell or w > cell:
            raise ValueError(f"glyph {_quote(char)} is {w}x{h}, larger than the {cell} px cell")
        r, c = divmod(i, cols)
        top, left = r * cell + (cell - h) // 2, c * cell + (cell - w) // 2
        grid[0, top : top + h, left : left + w] = crop
    return grid
