"""SVG output: the traced SVG, rendered again, matches the PNG within the stated tolerance."""

from __future__ import annotations

import json
import re
import sys

import numpy as np
import pytest

from sketchpatch.data import io
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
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


@pytest.mark.parametrize("style", STYLE_NAMES)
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
