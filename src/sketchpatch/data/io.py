"""Image file input and output with one-line, self-explanatory errors.

Everything returned is the package's internal ink image: ``float32`` ``(C, H, W)`` in
``[0, 1]`` with ink = 1 and white paper = 0 (RGB: each channel is ``1 - rgb``). Files on disk
are black strokes on white paper; the conversion happens only here.
"""

from __future__ import annotations

import io
import logging
import os
import re
import secrets
import stat
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from sketchpatch.data.svg_refs import SVGReferenceError, render_svg
from sketchpatch.data.svg_size import svg_pixel_size
from sketchpatch.imaging.ink import ink_mask, to_paper

logger = logging.getLogger(__name__)

IMAGE_SUFFIXES: tuple[str, ...] = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
SKETCH_SUFFIXES: tuple[str, ...] = (*IMAGE_SUFFIXES, ".svg")
DEFAULT_MAX_PIXELS = 40_000_000

# ITU-R BT.601 luma weights, the ones Pillow uses for RGB -> L.
_LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)

_SVG_EXTRA_HINT = "SVG input needs the optional 'svg' extra: pip install 'sketchpatch[svg]'"


class InputError(ValueError):
    """A bad input file or folder; ``str(err)`` is one line naming the file and the problem.

    Command-line tools print the message alone, without a traceback, so it must stand alone.
    Any line breaks in the message are folded into spaces.
    """

    def __init__(self, message: str) -> None:
        super().__init__(_one_line(message))


class OutputError(ValueError):
    """An output path that cannot be written (a file where a folder belongs, no permission);
    one line, like :class:`InputError`."""

    def __init__(self, message: str) -> None:
        super().__init__(_one_line(message))


def _one_line(text: object) -> str:
    """Collapse all whitespace runs (newlines included) of ``str(text)`` into single spaces."""
    return " ".join(str(text).split())


def _suffix_list(suffixes: Iterable[str]) -> str:
    return ", ".join(suffixes)


def list_images(path: str | Path, suffixes: Iterable[str] = IMAGE_SUFFIXES) -> list[Path]:
    """Image files named by ``path``.

    Args:
        path: one image file, or a folder whose image files are listed (not recursively;
            hidden files starting with ``.`` are skipped; a named pipe, device or broken link
            with an image suffix is listed too, so that reading it fails with its reason).
        suffixes: accepted file suffixes, lower case with the dot; matched case-insensitively.

    Returns:
        ``[path]`` for a file, or the folder's matching files sorted by name.

    Raises:
        InputError: the path does not exist, a file has a wrong suffix, or a folder holds no
            matching file.
    """
    path = Path(path)
    suffixes = tuple(s.lower() for s in suffixes)
    if not path.exists():
        raise InputError(f"{path}: no such file or folder")
    if path.is_dir():
        files = sorted(
            p
            for p in path.iterdir()
            if not p.is_dir() and not p.name.startswith(".") and p.suffix.lower() in suffixes
        )
        if not files:
            raise InputError(f"{path}: folder holds no image files ({_suffix_list(suffixes)})")
        return files
    if path.suffix.lower() not in suffixes:
        shown = path.suffix or "(none)"
        raise InputError(
            f"{path}: unsupported file type {shown} (expected one of {_suffix_list(suffixes)})"
        )
    return [path]


_NOT_REGULAR = {stat.S_IFIFO: "a named pipe", stat.S_IFSOCK: "a socket"}


def require_regular_file(path: Path, name: str) -> None:
    """Refuse ``path`` unless it is a regular file, from its ``stat`` alone: a named pipe or a
    device is never opened (reading a pipe would wait for a writer forever).

    Raises:
        InputError: no such file, a folder, or not a regular file (named by its kind).
    """
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except OSError as err:
        raise InputError(f"{name}: cannot read ({err.strerror or err})") from None
    if stat.S_ISDIR(mode):
        raise InputError(f"{name}: is a folder, not an image file")
    if not stat.S_ISREG(mode):
        kind = _NOT_REGULAR.get(stat.S_IFMT(mode), "a device")
        raise InputError(f"{name}: not a regular file ({kind}); refused without reading it")


def _too_large(name: str, size: str, pixels: int, max_pixels: int) -> InputError:
    """The size error: names ``max_pixels`` and the value that would let the image in."""
    return InputError(
        f"{name}: image is {size}{pixels} pixels ({pixels / 1e6:.1f} megapixels), more than "
        f"max_pixels={max_pixels}; to allow it, raise the limit: max_pixels={pixels} for "
        f"sketchpatch.stylize, data.max_pixels={pixels} for training"
    )


def check_pixels(name: str, width: int, height: int, max_pixels: int) -> None:
    """Refuse an image ``name`` of ``width x height`` px above ``max_pixels``.

    Raises:
        InputError: the image is too large (the message names the limit that would fit it).
    """
    if width * height > max_pixels:
        raise _too_large(name, f"{width}x{height} = ", width * height, max_pixels)


def _open_image(source: Path | bytes, name: str, max_pixels: int) -> Image.Image:
    """Open and decode an image, checking its size before the pixels are decoded."""
    stream = io.BytesIO(source) if isinstance(source, bytes) else source
    try:
        with warnings.catch_warnings():
            # The size is checked below against max_pixels; Pillow's own warning is noise.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(stream)
    except UnidentifiedImageError as err:
        raise InputError(f"{name}: not an image file (cannot identify image format)") from err
    except Image.DecompressionBombError as err:
        # Pillow's own guard (2x Image.MAX_IMAGE_PIXELS) fired first: report our limit
        found = re.search(r"\((\d+) pixels\)", str(err))
        pixels = int(found.group(1)) if found else max_pixels + 1
        if pixels > max_pixels:
            raise _too_large(name, "", pixels, max_pixels) from err
        raise InputError(
            f"{name}: image is {pixels / 1e6:.1f} megapixels, within max_pixels={max_pixels} but "
            f"over Pillow's decompression-bomb guard (2 x PIL.Image.MAX_IMAGE_PIXELS="
            f"{Image.MAX_IMAGE_PIXELS}); raise PIL.Image.MAX_IMAGE_PIXELS to allow it"
        ) from err
    except Exception as err:  # noqa: BLE001 - OSError, SyntaxError, ValueError, a plugin's own
        raise InputError(f"{name}: cannot read image file ({_one_line(err)})") from err
    try:
        check_pixels(name, im.width, im.height, max_pixels)
        im.load()
    except InputError:
        im.close()
        raise
    except Exception as err:  # Pillow raises OSError, SyntaxError, ValueError, struct.error...
        im.close()
        raise InputError(
            f"{name}: cannot decode image, the file is corrupt or truncated ({_one_line(err)})"
        ) from err
    return im


def _scale_to_unit(arr: np.ndarray) -> np.ndarray:
    """Integer or float pixel values of unknown depth -> float32 in [0, 1]."""
    arr = arr.astype(np.float32)
    top = float(arr.max()) if arr.size else 0.0
    if top <= 1.0 and arr.dtype.kind == "f":
        scale = 1.0
    elif top <= 255.0:
        scale = 255.0
    else:
        scale = 65535.0
    return np.clip(arr / scale, 0.0, 1.0)


def _paper_array(im: Image.Image, channels: int) -> np.ndarray:
    """Decoded image -> ``(channels, H, W)`` float32 paper values (white = 1), alpha on white."""
    mode = im.mode
    if mode in ("1", "L"):
        planes = np.asarray(im.convert("L"), dtype=np.float32)[None] / 255.0
    elif mode.startswith("I;16"):
        planes = np.asarray(im, dtype=np.float32)[None] / 65535.0
    elif mode in ("I", "F"):
        planes = _scale_to_unit(np.asarray(im))[None]
    else:
        if mode in ("LA", "La"):
            target = "LA"
        elif "A" in mode or "a" in mode or "transparency" in im.info:
            target = "RGBA"
        else:
            target = "RGB"
        arr = np.moveaxis(np.asarray(im.convert(target), dtype=np.float32) / 255.0, -1, 0)
        if target == "RGB":
            planes = arr
        else:
            colour, alpha = arr[:-1], arr[-1:]
            planes = colour * alpha + (1.0 - alpha)
    return _to_channels(planes, channels)


def _to_channels(planes: np.ndarray, channels: int) -> np.ndarray:
    """``(1 or 3, H, W)`` values -> ``(channels, H, W)`` float32 (grey by luminance)."""
    if channels == 1 and planes.shape[0] == 3:
        planes = np.tensordot(_LUMA, planes, axes=1)[None]
    elif channels == 3 and planes.shape[0] == 1:
        planes = np.repeat(planes, 3, axis=0)
    return np.ascontiguousarray(planes, dtype=np.float32)


def _looks_inverted(ink: np.ndarray) -> bool:
    """True for white-on-black input: dark border (median) and more than half the pixels dark.

    Requiring both keeps black-on-white sketches with a drawn frame or a dark scan margin
    (dark border, mostly white inside) from being flipped.
    """
    lum = ink.mean(axis=0)
    if min(lum.shape) < 3:
        border = lum.ravel()
    else:
        border = np.concatenate([lum[0], lum[-1], lum[1:-1, 0], lum[1:-1, -1]])
    return bool(np.median(border) > 0.5 and np.mean(lum > 0.5) > 0.5)


def _finish(paper: np.ndarray, name: str, auto_invert: bool, require_ink: bool) -> np.ndarray:
    if not np.isfinite(paper).all():  # a float image (TIFF mode F) with NaN pixels
        raise InputError(f"{name}: image holds NaN pixel values")
    ink = 1.0 - paper
    if auto_invert and _looks_inverted(ink):
        logger.info("%s: looks like white strokes on black; inverting it", name)
        ink = 1.0 - ink
    if require_ink and not ink_mask(ink).any():
        raise InputError(f"{name}: image has no ink (all background)")
    return np.ascontiguousarray(ink, dtype=np.float32)


def _check_channels(channels: int) -> None:
    if channels not in (1, 3):
        raise ValueError(f"channels must be 1 or 3, not {channels}")


def read_ink(
    path: str | Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    require_ink: bool = True,
    auto_invert: bool = True,
) -> np.ndarray:
    """Read a black-on-white image file as an ink image.

    Accepts what Pillow decodes (1-bit, L, LA, P, RGB, RGBA, 16-bit grey, ...); the first
    frame of a multi-frame file is used. Transparent pixels are composited on white paper.
    The pixel count is checked before the pixels are decoded.

    Args:
        path: the image file.
        channels: 1 for luminance, 3 to keep colour (grey input is replicated).
        max_pixels: largest allowed ``width * height``.
        require_ink: raise when no pixel is above the ink threshold (``sketchpatch.imaging.ink``).
        auto_invert: flip white-on-black input (dark border and more than half the pixels
            dark), logging it at INFO level.

    Returns:
        ``(channels, H, W)`` float32 in [0, 1], ink = 1, paper = 0.

    Raises:
        InputError: missing, non-image, corrupt, truncated or too large file, not a regular
            file, or no ink.
    """
    _check_channels(channels)
    path = Path(path)
    name = str(path)
    require_regular_file(path, name)
    im = _open_image(path, name, max_pixels)
    try:
        paper = _paper_array(im, channels)
    finally:
        im.close()
    return _finish(paper, name, auto_invert, require_ink)


def ink_from_image(im: Image.Image, channels: int = 1, name: str = "image") -> np.ndarray:
    """A decoded black-on-white image (any Pillow mode) as ink, exactly as :func:`read_sketch`
    reads the same pixels from a file (alpha on white, white-on-black flipped).

    Returns:
        ``(channels, H, W)`` float32 in [0, 1], ink = 1, paper = 0.
    """
    _check_channels(channels)
    return _finish(_paper_array(im, channels), name, auto_invert=True, require_ink=False)


def ink_from_paper(paper: np.ndarray, channels: int = 1, name: str = "image") -> np.ndarray:
    """``(1 or 3, H, W)`` float paper values in [0, 1] (white = 1) as ink, read like a file's
    pixels (grey by luminance, white-on-black flipped).

    Returns:
        ``(channels, H, W)`` float32 in [0, 1], ink = 1, paper = 0.
    """
    _check_channels(channels)
    return _finish(_to_channels(paper, channels), name, auto_invert=True, require_ink=False)


def read_pairs(
    styled: str | Path,
    plain: str | Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Read aligned styled / plain exemplar pairs.

    Args:
        styled: a styled exemplar image, or a folder of them.
        plain: the matching plain image, or a folder; folders are matched by file stem.
        channels: channels of the returned ink images (1 or 3).
        max_pixels: largest allowed ``width * height`` of any file.

    Returns:
        ``(name, styled_ink, plain_ink)`` sorted by name (the file stem), each ink image
        ``(channels, H, W)`` float32 in [0, 1] with ink = 1; both images of a pair share H, W.

    Raises:
        InputError: one side is a file and the other a folder, names do not match (all
            unmatched names of both sides are listed), a pair differs in size, or any file is
            unreadable or has no ink.
    """
    styled, plain = Path(styled), Path(plain)
    for side in (styled, plain):
        if not side.exists():
            raise InputError(f"{side}: no such file or folder")
    if styled.is_dir() != plain.is_dir():
        kinds = {True: "a folder", False: "a file"}
        raise InputError(
            f"{styled} is {kinds[styled.is_dir()]} but {plain} is {kinds[plain.is_dir()]}: "
            "styled and plain exemplars must both be files or both be folders"
        )
    if styled.is_dir():
        styled_by_stem = _by_stem(list_images(styled), styled)
        plain_by_stem = _by_stem(list_images(plain), plain)
        only_styled = sorted(set(styled_by_stem) - set(plain_by_stem))
        only_plain = sorted(set(plain_by_stem) - set(styled_by_stem))
        if only_styled or only_plain:
            parts = []
            if only_styled:
                parts.append(f"only in {styled}: {', '.join(map(repr, only_styled))}")
            if only_plain:
                parts.append(f"only in {plain}: {', '.join(map(repr, only_plain))}")
            raise InputError("styled and plain exemplar names do not match: " + "; ".join(parts))
        jobs = [
            (stem, styled_by_stem[stem], plain_by_stem[stem]) for stem in sorted(styled_by_stem)
        ]
    else:
        list_images(styled)
        list_images(plain)
        jobs = [(styled.stem, styled, plain)]
    pairs = []
    for stem, styled_path, plain_path in jobs:
        s = read_ink(styled_path, channels=channels, max_pixels=max_pixels)
        p = read_ink(plain_path, channels=channels, max_pixels=max_pixels)
        if s.shape[1:] != p.shape[1:]:
            raise InputError(
                f"{styled_path.name}: styled is {s.shape[2]}x{s.shape[1]} but plain is "
                f"{p.shape[2]}x{p.shape[1]} ({plain_path})"
            )
        pairs.append((stem, s, p))
    return pairs


def _by_stem(files: list[Path], folder: Path) -> dict[str, Path]:
    by_stem: dict[str, Path] = {}
    for f in files:
        if f.stem in by_stem:
            raise InputError(
                f"{folder}: two files share the name {f.stem!r} ({by_stem[f.stem].name}, "
                f"{f.name}); keep one"
            )
        by_stem[f.stem] = f
    return by_stem


def write_ink(path: str | Path, ink: np.ndarray) -> None:
    """Write an ink image as an 8-bit black-on-white PNG, atomically.

    The image is written to a temporary file in the target folder and moved into place with
    ``os.replace``, so readers never see a half-written file. Parent folders are created.

    Args:
        path: the output file (PNG data is written whatever its suffix).
        ink: ``(1, H, W)`` (grayscale PNG) or ``(3, H, W)`` (RGB PNG), values in [0, 1],
            ink = 1; values outside [0, 1] are clipped.

    Raises:
        ValueError: wrong shape or non-finite values.
    """
    ink = np.asarray(ink)
    if ink.ndim != 3 or ink.shape[0] not in (1, 3) or min(ink.shape[1:]) < 1:
        raise ValueError(f"ink must have shape (1, H, W) or (3, H, W), not {ink.shape}")
    if not np.isfinite(ink).all():
        raise ValueError("ink holds NaN or infinite values")
    image = Image.fromarray(to_paper(ink.astype(np.float32)))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
    try:
        with open(tmp, "xb") as f:
            image.save(f, format="PNG")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_sketch(
    path: str | Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    *,
    svg_files: bool = True,
) -> np.ndarray:
    """Read an input sketch (raster or ``.svg``) as an ink image; an empty sketch is allowed.

    Raster files are read like :func:`read_ink` with ``require_ink=False``. SVG files are
    rendered on white at their own size (CSS px, 96 per inch) with the optional ``resvg-py``
    package (extra ``svg``); relative references resolve against the SVG's folder and may
    not leave it (:func:`sketchpatch.data.svg_refs.confine_svg`).

    Args:
        path: the sketch file (one of ``SKETCH_SUFFIXES``).
        channels: 1 for luminance, 3 to keep colour.
        max_pixels: largest allowed ``width * height`` (for SVG, of the rendering).
        svg_files: let an SVG reference files in its folder; False: no file references at
            all (an uploaded SVG).

    Returns:
        ``(channels, H, W)`` float32 in [0, 1], ink = 1, paper = 0.

    Raises:
        InputError: unreadable file, too many pixels, or SVG input without ``resvg-py``.
    """
    path = Path(path)
    if path.suffix.lower() != ".svg":
        return read_ink(path, channels=channels, max_pixels=max_pixels, require_ink=False)
    _check_channels(channels)
    name = str(path)
    require_regular_file(path, name)
    try:
        import resvg_py  # noqa: F401  (checked before reading the file)
    except ImportError as err:
        raise InputError(f"{name}: {_SVG_EXTRA_HINT}") from err
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{name}: cannot read SVG file ({_one_line(err)})") from err
    size = svg_pixel_size(text)
    if size is not None:
        check_pixels(name, size[0], size[1], max_pixels)
    try:
        png = render_svg(text, path.parent if svg_files else None, max_pixels)
    except SVGReferenceError as err:
        raise InputError(f"{name}: {err}") from None
    except Exception as err:  # resvg reports parse errors as ValueError, others as RuntimeError
        raise InputError(f"{name}: cannot render SVG ({_one_line(err)})") from err
    im = _open_image(bytes(png), name, max_pixels)
    try:
        paper = _paper_array(im, channels)
    finally:
        im.close()
    return _finish(paper, name, auto_invert=True, require_ink=False)


ImageInput = str | os.PathLike[str] | Image.Image | np.ndarray


def read_image(
    image: ImageInput, channels: int = 1, max_pixels: int = DEFAULT_MAX_PIXELS
) -> np.ndarray:
    """A black-on-white sketch (file, PIL image or array) as ``(channels, H, W)`` float32 ink.

    Files are read by :func:`sketchpatch.data.read_sketch`, PIL images and uint8 arrays
    through the same decoding (so an array and its PNG give the same ink); float arrays in
    [0, 1] are taken as they are (paper = 1). White-on-black input is flipped. No image may
    have more than ``max_pixels`` pixels.

    Raises:
        InputError: an unreadable file, or an image of an unusable type, shape, range or size.
    """
    if isinstance(image, str | os.PathLike):
        return read_sketch(image, channels, max_pixels)
    if isinstance(image, Image.Image):
        check_pixels("image", image.width, image.height, max_pixels)
        return ink_from_image(image, channels)
    if not isinstance(image, np.ndarray):
        raise InputError(
            f"image must be a file path, a PIL image or a numpy array, not {type(image).__name__}"
        )
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (3, 4)):
        raise InputError(f"image array must be (H, W), (H, W, 3) or (H, W, 4), not {image.shape}")
    if min(image.shape[:2]) < 1:
        raise InputError(f"image array is empty: {image.shape}")
    check_pixels("image", image.shape[1], image.shape[0], max_pixels)
    if image.dtype == np.uint8:
        return ink_from_image(Image.fromarray(image), channels)
    if image.dtype.kind != "f":
        raise InputError(f"image array must be uint8 or float in [0, 1], not {image.dtype}")
    if not np.isfinite(image).all() or image.min() < 0 or image.max() > 1:
        raise InputError("a float image array must hold values in [0, 1] (white = 1)")
    paper = image.astype(np.float32)
    if paper.ndim == 3:
        colour = np.moveaxis(paper[..., :3], -1, 0)
        paper = colour * paper[..., 3] + (1 - paper[..., 3]) if paper.shape[2] == 4 else colour
    else:
        paper = paper[None]
    return ink_from_paper(paper, channels)
