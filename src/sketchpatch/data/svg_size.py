"""The pixel size an SVG document asks for, read from its root tag alone (no rendering)."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

# CSS absolute length units in px (96 px per inch), used to size an SVG before rendering it.
CSS_UNITS = {
    "": 1.0,
    "px": 1.0,
    "in": 96.0,
    "cm": 96.0 / 2.54,
    "mm": 96.0 / 25.4,
    "pt": 96.0 / 72.0,
    "pc": 16.0,
    "q": 96.0 / 101.6,
}


def _css_length(value: str | None) -> float | None:
    if value is None:
        return None
    match = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*([a-zA-Z]*)\s*", value)
    if match is None or match.group(2).lower() not in CSS_UNITS:
        return None
    length = float(match.group(1)) * CSS_UNITS[match.group(2).lower()]
    return length if math.isfinite(length) else None  # 1e400: no size


def svg_pixel_size(text: str) -> tuple[int, int] | None:
    """Pixel size an SVG's root element asks for (width/height, else viewBox), or None.

    Only the root start tag is parsed, so a huge document is not read into a tree.
    """
    try:
        parser = ET.XMLPullParser(events=("start",))
        for start in range(0, len(text), 65536):
            parser.feed(text[start : start + 65536])
            for _, element in parser.read_events():
                return _root_pixel_size(element.attrib)
    except ET.ParseError:
        return None
    return None


def _root_pixel_size(attrib: dict[str, str]) -> tuple[int, int] | None:
    width, height = _css_length(attrib.get("width")), _css_length(attrib.get("height"))
    try:
        box = [float(v) for v in re.split(r"[\s,]+", attrib.get("viewBox", "").strip()) if v]
    except ValueError:
        box = []
    if len(box) == 4 and all(math.isfinite(v) for v in box) and box[2] > 0 and box[3] > 0:
        if width is None and height is None:
            width, height = box[2], box[3]
        elif width is None:
            width = height * box[2] / box[3]
        elif height is None:
            height = width * box[3] / box[2]
    if width is None or height is None:
        return None
    return max(1, round(width)), max(1, round(height))
