"""Contact sheet of the built-in procedural styles: ``styles.png`` beside this
script.

One row per style: a 1:1 crop of the plain exemplar, the same crop of the styled exemplar,
a bundled plain sketch and that sketch styled (its ground truth), shrunk to fit. Black on
white. The PNG is stamped with the commit and the command (``experiments.common.stamp_png``).

Usage::

    .venv/bin/python -m experiments.demo.make_style_figure.run [--out PATH] [--stroke-width W]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from experiments.common import command_line, stamp_png
from PIL import Image, ImageDraw, ImageFont

from sketchpatch.data.procedural import STYLE_NAMES, apply_style, paired_exemplar, sample_sketches
from sketchpatch.imaging.ink import to_paper

TILE = 300  # px of every image cell
LABEL_W = 150
HEADER_H = 44
GAP = 10
SKETCH_FOR_STYLE = ("flower", "house", "cat", "word")


def _tile(ink: np.ndarray, size: int = TILE) -> Image.Image:
    """``(1, H, W)`` ink -> black-on-white tile of ``size`` px, aspect kept, centred, framed."""
    img = Image.fromarray(to_paper(ink))
    scale = min(size / img.width, size / img.height)
    if scale < 1:
        img = img.resize(
            (max(1, round(img.width * scale)), max(1, round(img.height * scale))), Image.LANCZOS
        )
    tile = Image.new("L", (size, size), 255)
    tile.paste(img, ((size - img.width) // 2, (size - img.height) // 2))
    ImageDraw.Draw(tile).rectangle((0, 0, size - 1, size - 1), outline=190)
    return tile


def make_figure(stroke_width: float = 6, size: int = 512, seed: int = 0) -> Image.Image:
    """Render the style sheet as a grey Pillow image."""
    sketches = sample_sketches(384, stroke_width)
    names = [SKETCH_FOR_STYLE[i % len(SKETCH_FOR_STYLE)] for i in range(len(STYLE_NAMES))]
    cols = ("plain exemplar", "styled exemplar", "plain sketch", "styled sketch")
    width = LABEL_W + len(cols) * (TILE + GAP)
    height = HEADER_H + len(STYLE_NAMES) * (TILE + GAP)
    sheet = Image.new("L", (width, height), 255)
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(22)
    small = ImageFont.load_default(16)
    for j, title in enumerate(cols):
        draw.text((LABEL_W + j * (TILE + GAP) + 8, 12), title, font=font, fill=0)
    crop = (slice(None), slice(size - TILE, size), slice(0, TILE))  # strokes and glyphs, 1:1
    for i, style in enumerate(STYLE_NAMES):
        t0 = time.perf_counter()
        styled, plain = paired_exemplar(style, size=size, stroke_width=stroke_width, seed=seed)
        sketch = sketches[names[i]]
        styled_sketch = apply_style(sketch, style, stroke_width=stroke_width)
        print(f"{style:8s} exemplar + sketch in {time.perf_counter() - t0:.2f} s")
        y = HEADER_H + i * (TILE + GAP)
        draw.text((10, y + TILE // 2 - 24), style, font=font, fill=0)
        draw.text((10, y + TILE // 2 + 6), f"w = {stroke_width:g} px", font=small, fill=90)
        tiles = (plain[crop], styled[crop], sketch, styled_sketch)
        for j, ink in enumerate(tiles):
            sheet.paste(_tile(ink), (LABEL_W + j * (TILE + GAP), y))
    return sheet


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parent
    parser.add_argument("--out", type=Path, default=here / "styles.png")
    parser.add_argument("--stroke-width", type=float, default=6.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    sheet = make_figure(args.stroke_width, seed=args.seed)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(args.out)
    stamp_png(args.out, command_line("experiments.demo.make_style_figure.run", argv))
    print(f"wrote {args.out} ({sheet.width} x {sheet.height})")


if __name__ == "__main__":
    main()
