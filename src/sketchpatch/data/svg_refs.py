"""An SVG's references to other files, confined before it is rendered.

:func:`confine_svg` is the gate every SVG passes on its way to the renderer (``resvg``, via
:func:`render_svg`): it parses the document and returns it re-serialised with nothing the
renderer could open. Fragment references (``#id``, ``url(#id)``) stay; PNG, JPEG, GIF and WebP
images given as ``data:`` URLs stay (re-encoded); a relative file reference is read and
embedded as a ``data:`` URL when it resolves (links followed) inside the allowed folder, and
a nested SVG, file or ``data:`` URL, is confined in turn. Anything else is refused: absolute
paths, ``..`` out of the folder, ``file:``, ``http:`` and other URLs, CSS ``@import``, and
every file when no folder is allowed (uploads). The renderer gets no resources folder.
"""

from __future__ import annotations

import base64
import binascii
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from urllib.parse import unquote_to_bytes

from PIL import Image

RASTER_MEDIA = {"PNG": "image/png", "JPEG": "image/jpeg", "GIF": "image/gif", "WEBP": "image/webp"}
MAX_NESTING = 4  # SVG images inside SVG images, deeper than this is refused
_URL = re.compile(r"""url\(\s*['"]?\s*([^'")\s]*)""", re.I)
_SCHEME = re.compile(r"[a-z][a-z0-9+.-]*:", re.I)
_DATA = re.compile(r"data:([^,]*),(.*)", re.I | re.S)


class SVGReferenceError(ValueError):
    """An SVG that references what it may not; the message says which."""


def confine_svg(text: str, folder: Path | None, max_pixels: int | None = None) -> str:
    """``text`` with every reference embedded or refused (see the module docstring).

    Args:
        text: the SVG document.
        folder: the folder its relative file references may resolve in (its own folder);
            None: no file references at all.
        max_pixels: largest ``width * height`` of an embedded raster image (None: any).

    Raises:
        SVGReferenceError: a reference outside what is allowed.
        ValueError: not XML.
    """
    root = None if folder is None else Path(folder).resolve()
    return _confine(text, root, root, max_pixels, 0)


def render_svg(text: str, folder: Path | None, max_pixels: int | None = None) -> bytes:
    """PNG bytes of ``text`` (confined by :func:`confine_svg`) rendered on white at its size.

    Raises:
        ImportError: ``resvg-py`` is not installed.
        SVGReferenceError: a reference outside what is allowed (:func:`confine_svg`).
        ValueError: not XML, or the renderer refused the document.
    """
    import resvg_py

    confined = confine_svg(text, folder, max_pixels)
    return bytes(resvg_py.svg_to_bytes(svg_string=confined, background="white"))


def _confine(
    text: str, root: Path | None, here: Path | None, max_pixels: int | None, depth: int
) -> str:
    try:
        tree = ET.fromstring(text)  # drops comments, processing instructions and the DTD
    except ET.ParseError as err:
        raise ValueError(f"not valid XML: {err}") from None
    for element in tree.iter():
        for key, value in element.attrib.items():
            if key.rpartition("}")[2] == "href":
                element.set(key, _embed(value, root, here, max_pixels, depth))
            else:
                _check_css(value)
        if element.tag.rpartition("}")[2] == "style":
            _check_css(element.text or "")
    return ET.tostring(tree, encoding="unicode")


def _check_css(value: str) -> None:
    """Refuse CSS (an attribute or a ``<style>``) that imports or points outside the document."""
    if re.search("@import", value, re.I):
        raise SVGReferenceError("the SVG imports a style sheet (CSS @import)")
    for match in _URL.finditer(value):
        if not match.group(1).startswith("#"):
            raise SVGReferenceError(f"the SVG references {match.group(1)!r} (only url(#id))")


def _embed(
    ref: str, root: Path | None, here: Path | None, max_pixels: int | None, depth: int
) -> str:
    """An ``href`` as the renderer may get it: a fragment or a ``data:`` URL."""
    stripped = ref.strip()
    if not stripped or stripped.startswith("#"):
        return stripped
    data = _DATA.match(stripped)
    if data is not None:
        return _data_url(_data_bytes(data), root, here, max_pixels, depth)
    if root is None or here is None:
        raise SVGReferenceError(f"the SVG references {ref!r}; it may reference no files or URLs")
    try:
        path = (here / ref).resolve()
        if _SCHEME.match(ref) or not path.is_relative_to(root):
            raise OSError
        content = path.read_bytes()
    except (OSError, RuntimeError):  # RuntimeError: a symbolic link loop
        raise SVGReferenceError(
            f"the SVG references {ref!r}; only files in its own folder can be referenced"
        ) from None
    return _data_url(content, root, path.parent, max_pixels, depth)


def _data_bytes(match: re.Match[str]) -> bytes:
    """The bytes of a matched ``data:`` URL (base64 or percent-encoded)."""
    if "base64" not in (p.strip().lower() for p in match.group(1).split(";")):
        return unquote_to_bytes(match.group(2))
    try:
        return base64.b64decode(re.sub(r"\s+", "", match.group(2)), validate=True)
    except (binascii.Error, ValueError):
        raise SVGReferenceError("the SVG embeds an image that is not valid base64") from None


def _data_url(
    data: bytes, root: Path | None, here: Path | None, max_pixels: int | None, depth: int
) -> str:
    """``data`` (a raster image or an SVG, confined in turn) as a ``data:`` URL."""
    try:
        with Image.open(io.BytesIO(data)) as im:
            fmt, (w, h) = im.format, im.size
    except Exception:  # not an image Pillow reads (also its decompression-bomb refusal)
        fmt, w, h = None, 0, 0
    if fmt in RASTER_MEDIA:
        if max_pixels is not None and w * h > max_pixels:
            raise SVGReferenceError(f"the SVG embeds a {w}x{h} image (at most {max_pixels} px)")
        return f"data:{RASTER_MEDIA[fmt]};base64,{base64.b64encode(data).decode('ascii')}"
    if depth >= MAX_NESTING:
        raise SVGReferenceError(f"the SVG nests SVG images more than {MAX_NESTING} deep")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = ""
    if "<svg" not in text:
        raise SVGReferenceError("the SVG embeds a file that is no PNG, JPEG, GIF, WebP or SVG")
    nested = _confine(text, root, here, max_pixels, depth + 1).encode()
    return f"data:image/svg+xml;base64,{base64.b64encode(nested).decode('ascii')}"
