"""SVG output: the traced SVG, rendered again, matches the PNG within the stated tolerance."""

from __future__ import annotations

import base64
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sketchpatch.data import io
from sketchpatch.data.procedural import ALL_STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.data.svg_refs import confine_svg
from sketchpatch.data.svg_size import svg_pixel_size
from sketchpatch.inference.predict import StylizeMethod
from sketchpatch.inference.run import stylize_files
from sketchpatch.inference.sketch import StylizeResult
from sketchpatch.inference.svg import (
    SVG_MAX_MEAN_ABS,
    SVG_MIN_IOU_1PX,
    SVGUnavailable,
    ink_to_svg,
    svg_agreement,
    svg_to_ink,
)
from sketchpatch.inference.writer import StylizedWriter

pytest.importorskip("vtracer", reason="SVG output needs the 'svg-out' extra (vtracer)")
pytest.importorskip("resvg_py", reason="rendering SVG back needs the 'svg' extra (resvg-py)")


def procedural_method(style: str) -> StylizeMethod:
    """A stand-in method: the built-in style's procedural drawing (no network to train)."""

    def apply(ink: np.ndarray, device: object) -> StylizeResult:
        return StylizeResult(styled=apply_style(ink[:1], style))

    return StylizeMethod("procedural", apply, manifest={"method": "procedural"})


@pytest.mark.parametrize("style", ALL_STYLE_NAMES)  # validation-only styles too
def test_round_trip_within_tolerance(style):
    for name, sketch in sample_sketches().items():
        styled = apply_style(sketch[:1], style)
        # the PNG as written: 8-bit
        png = np.round(styled * 255) / 255
        svg = ink_to_svg(png)
        back = svg_to_ink(svg)
        assert back.shape == png.shape
        agree = svg_agreement(png, back)
        assert agree["mean_abs"] <= SVG_MAX_MEAN_ABS, (name, agree)
        assert agree["iou_1px"] >= SVG_MIN_IOU_1PX, (name, agree)


def test_writer_puts_svg_beside_png(tmp_path):
    sketches = sample_sketches()
    inputs = []
    for name in ("house", "word"):
        inputs.append(tmp_path / "in" / f"{name}.png")
        io.write_ink(inputs[-1], sketches[name])
    out = tmp_path / "out"
    manifest = stylize_files(
        procedural_method("hatched"), inputs, out, precision="32", progress=False, svg=True
    )
    assert not manifest["failures"]
    for item in json.loads((out / "manifest.json").read_text())["items"]:
        png = io.read_ink(out / item["output"], require_ink=False, auto_invert=False)
        text = (out / item["svg"]).read_text()
        h, w = png.shape[1:]
        assert re.search(rf'<svg[^>]* width="{w}" height="{h}"', text)
        agree = svg_agreement(png, svg_to_ink(text))
        assert agree["mean_abs"] <= SVG_MAX_MEAN_ABS and agree["iou_1px"] >= SVG_MIN_IOU_1PX


def test_no_ink_and_colour():
    blank = svg_to_ink(ink_to_svg(np.zeros((1, 40, 30), np.float32)))
    assert blank.shape == (1, 40, 30) and blank.max() == 0
    square = np.zeros((3, 40, 40), np.float32)
    square[:, 10:30, 10:30] = 1
    agree = svg_agreement(square, svg_to_ink(ink_to_svg(square)))
    assert agree["iou"] > 0.95 and agree["mean_abs"] < 0.01


def test_missing_vtracer_is_one_clear_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "vtracer", None)
    with pytest.raises(SVGUnavailable, match="svg-out"):
        ink_to_svg(np.zeros((1, 8, 8), np.float32))
    with pytest.raises(SVGUnavailable, match="svg-out"):
        StylizedWriter(tmp_path, svg=True)


def _image_svg(href: str) -> str:
    """A 20x20 SVG drawing ``href`` over its whole area."""
    return (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
        f' width="20" height="20"><image xlink:href="{href}" width="20" height="20"/></svg>'
    )


@pytest.fixture()
def art(tmp_path) -> Path:
    """``art/`` holds ``inside.png``; ``secret.png`` lies beside it, outside (both a black
    square on white)."""
    (tmp_path / "art").mkdir()
    square = np.full((20, 20), 255, np.uint8)
    square[5:15, 5:15] = 0
    for path in (tmp_path / "secret.png", tmp_path / "art" / "inside.png"):
        Image.fromarray(square).save(path)
    return tmp_path / "art"


def test_svg_renders_images_of_its_own_folder(art):
    (art / "sub").mkdir()
    (art / "sub" / "nested.svg").write_text(_image_svg("../inside.png"))
    secret = (art.parent / "secret.png").read_bytes()
    embedded = "data:image/png;base64," + base64.b64encode(secret).decode()
    for href in ("inside.png", "sub/../inside.png", "sub/nested.svg", embedded):
        (art / "s.svg").write_text(_image_svg(href))
        ink = io.read_sketch(art / "s.svg")[0]
        assert ink[5:15, 5:15].min() > 0.9 and ink.sum() < 120, href  # the square
    text = confine_svg(_image_svg("inside.png"), art)
    assert "inside.png" not in text and "data:image/png;base64," in text


@pytest.mark.parametrize(
    "href",
    [
        "../secret.png",
        "sub/../../secret.png",
        "{secret}",
        "file://{secret}",
        "http://127.0.0.1:9/secret.png",
        "link.png",  # a symbolic link inside the folder to the file outside
        "escape.svg",  # an SVG inside the folder that references the file outside
        "data:image/svg+xml;base64,{escape}",
    ],
)
def test_svg_references_outside_its_folder_are_refused(art, href):
    secret = art.parent / "secret.png"
    (art / "link.png").symlink_to(secret)
    (art / "escape.svg").write_text(_image_svg(str(secret)))
    escape = base64.b64encode(_image_svg("../secret.png").encode()).decode()
    (art / "s.svg").write_text(_image_svg(href.format(secret=secret, escape=escape)))
    with pytest.raises(io.InputError, match="only files in its own folder"):
        io.read_sketch(art / "s.svg")


@pytest.mark.parametrize(
    "svg",
    [
        _image_svg("inside.png"),
        _image_svg("data:text/plain;base64,aGk="),
        '<svg xmlns="http://www.w3.org/2000/svg"><rect style="fill:url(x.svg#p)"/></svg>',
        '<svg xmlns="http://www.w3.org/2000/svg"><style>@import "x.css";</style></svg>',
    ],
)
def test_svg_without_a_folder_references_nothing(art, svg):
    (art / "s.svg").write_text(svg)
    with pytest.raises(io.InputError, match=r"s\.svg: the SVG (references|embeds|imports)"):
        io.read_sketch(art / "s.svg", svg_files=False)


def test_svg_keeps_references_within_the_document():
    svg = '<svg xmlns="http://www.w3.org/2000/svg"><rect id="r" fill="url(#g)"/><use href="#r"/>'
    kept = confine_svg(svg + "</svg>", None)
    assert 'fill="url(#g)"' in kept and 'href="#r"' in kept


@pytest.mark.parametrize(
    "root", ['width="40" height="1e400"', 'viewBox="0 0 1e999 5"', 'width="1e400" height="1"']
)
def test_svg_of_infinite_size_has_no_size(root):
    """Lengths too large for a float are no size (they once raised OverflowError)."""
    assert svg_pixel_size(f'<svg xmlns="http://www.w3.org/2000/svg" {root}></svg>') is None
