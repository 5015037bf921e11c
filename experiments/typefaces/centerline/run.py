"""Centre-line pairing on decorative typefaces: preview sheets, scores and timings.

For each font: render A-Z 0-9 (cap height 200 px, 400 px canvas), recover a plain image per
glyph with ``sketchpatch.data.centerline.pair_glyphs``, and write a sheet of
``styled | overlay`` cells (overlay: styled ink grey, recovered plain red, centre line blue;
each cell's score printed under it) to ``OUT/<font>.png``, and a json of scores and timings.

    OMP_NUM_THREADS=1 PYTHONPATH=src python -m experiments.typefaces.centerline.run \
        --out /work/fonts/centerline_previews FONT.ttf ...
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from sketchpatch.data.centerline import AILERON_WIDTH_AT_CAP_200, centre_line_pair
from sketchpatch.data.stroke_body import auto_close_radius, body_half_width, stroke_body
from sketchpatch.data.typeface import render_glyphs

CELL = 200  # each 400 px glyph canvas is shown at half size


def overlay(styled: np.ndarray, plain: np.ndarray, line: np.ndarray) -> np.ndarray:
    """``(H, W, 3)`` uint8: paper white, styled ink grey, plain red (blended), line blue."""
    s = styled.max(axis=0)
    p = plain.max(axis=0)
    rgb = np.ones(s.shape + (3,), np.float32)
    rgb *= 1.0 - 0.55 * s[..., None]
    red = np.array([0.9, 0.1, 0.1], np.float32)
    rgb = rgb * (1 - 0.6 * p[..., None]) + 0.6 * p[..., None] * red
    rgb[line] = (0.0, 0.2, 1.0)
    return (rgb * 255).astype(np.uint8)


def half(img: np.ndarray) -> Image.Image:
    return Image.fromarray(img).resize((CELL, CELL), Image.Resampling.LANCZOS)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("fonts", nargs="+")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument(
        "--plain-width", default=str(AILERON_WIDTH_AT_CAP_200), help="px, or median_body"
    )
    parser.add_argument("--close-radius", type=int, default=None, help="px; default: per font")
    args = parser.parse_args()
    tag = "" if args.plain_width == str(AILERON_WIDTH_AT_CAP_200) else "_median_body"
    tag += "" if args.close_radius is None else f"_r{args.close_radius}"
    args.out.mkdir(parents=True, exist_ok=True)
    width = args.plain_width if args.plain_width == "body" else 0.0
    if args.plain_width not in ("body", "median_body"):
        width = float(args.plain_width)
    summary = {}
    for font in args.fonts:
        name = Path(font).stem
        glyphs = render_glyphs(font, canvas=400, cap_height=200)
        cols = 6
        rows = -(-len(glyphs) // cols)
        sheet = Image.new("RGB", (cols * 2 * CELL, rows * (CELL + 14)), "white")
        draw = ImageDraw.Draw(sheet)
        per_glyph = {}
        seconds = []
        t0 = time.perf_counter()
        # One closing radius per font, as pair_glyphs(close_radius="font") picks it.
        radius = args.close_radius
        if radius is None:
            radius = int(np.median([auto_close_radius(g[0] > 0.5) for g in glyphs.values()]))
        if args.plain_width == "median_body":
            halves = [body_half_width(stroke_body(g, radius)) for g in glyphs.values()]
            width = 2.0 * float(np.median(halves))
        font_seconds = time.perf_counter() - t0
        for i, (char, styled) in enumerate(glyphs.items()):
            t0 = time.perf_counter()
            pair = centre_line_pair(styled, width, close_radius=radius)
            seconds.append(time.perf_counter() - t0)
            r, c = divmod(i, cols)
            x, y = c * 2 * CELL, r * (CELL + 14)
            paper = (255 - styled[0] * 255).astype(np.uint8)
            sheet.paste(half(np.stack([paper] * 3, -1)), (x, y))
            sheet.paste(half(overlay(styled, pair.plain, pair.line)), (x + CELL, y))
            s = pair.score
            label = (
                f"{char} r{s.close_radius} hw{s.body_half_width:.0f} near{s.ink_near_line:.2f} "
                f"sup{s.line_supported:.2f} str{s.stroke_like:.2f} one{s.one_piece:.2f}"
            )
            draw.text((x + 4, y + CELL), label, fill=(200, 0, 0) if s.score < 0.8 else (0, 0, 0))
            per_glyph[char] = {
                "close_radius": s.close_radius,
                "body_half_width": round(s.body_half_width, 2),
                "ink_near_line": round(s.ink_near_line, 3),
                "line_supported": round(s.line_supported, 3),
                "stroke_like": round(s.stroke_like, 3),
                "one_piece": round(s.one_piece, 3),
                "score": round(s.score, 3),
            }
        sheet.save(args.out / f"{name}{tag}.png")
        scores = [g["score"] for g in per_glyph.values()]
        summary[name] = {
            "plain_width": width,
            "close_radius": radius,
            "seconds_font_radius": round(font_seconds, 2),
            "seconds_per_glyph": round(float(np.mean(seconds)), 3),
            "median_score": round(float(np.median(scores)), 3),
            "glyphs_score_ge_0.8": int(sum(s >= 0.8 for s in scores)),
            "glyphs": per_glyph,
        }
        print(
            f"{name}: r={radius}, {summary[name]['seconds_per_glyph']} s/glyph, median score "
            f"{summary[name]['median_score']}, {summary[name]['glyphs_score_ge_0.8']}/"
            f"{len(scores)} >= 0.8",
            flush=True,
        )
    (args.out / f"scores{tag}.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
