"""The SVG round trip measured: every built-in style's ground truth of every sample sketch
(as 8-bit PNG values) traced to SVG, rendered back, compared with the raster.

Writes ``results.md`` and ``results.json`` beside this script: per style the worst mean abs
difference, plain ink IoU and 1 px tolerant ink IoU over the samples, the SVG size, and the
stated tolerance (:data:`sketchpatch.inference.svg.SVG_MAX_MEAN_ABS`, ``SVG_MIN_IOU_1PX``).

Usage::

    .venv/bin/python -m experiments.quality.svg_round_trip.run
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from experiments.common import commit_line

from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.inference.svg import (
    SVG_MAX_MEAN_ABS,
    SVG_MIN_IOU_1PX,
    SVG_SUPERSAMPLE,
    ink_to_svg,
    svg_agreement,
    svg_to_ink,
)

HERE = Path(__file__).resolve().parent


def main() -> None:
    """Measure every style x sample; write the tables."""
    rows = []
    for style in STYLE_NAMES:
        worst = {"mean_abs": 0.0, "iou": 1.0, "iou_1px": 1.0}
        kib, seconds = [], []
        for sketch in sample_sketches().values():
            png = np.round(apply_style(sketch[:1], style) * 255) / 255
            start = time.perf_counter()
            svg = ink_to_svg(png)
            seconds.append(time.perf_counter() - start)
            kib.append(len(svg.encode()) / 1024)
            agree = svg_agreement(png, svg_to_ink(svg))
            worst["mean_abs"] = max(worst["mean_abs"], agree["mean_abs"])
            worst["iou"] = min(worst["iou"], agree["iou"])
            worst["iou_1px"] = min(worst["iou_1px"], agree["iou_1px"])
        rows.append(
            {"style": style, **worst, "svg_kib": float(np.mean(kib)), "s": float(np.mean(seconds))}
        )
    table = [
        "| style | worst mean abs diff | worst ink IoU | worst 1 px tolerant IoU | SVG KiB "
        "(mean) | trace s (mean) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        table.append(
            f"| {r['style']} | {r['mean_abs']:.4f} | {r['iou']:.3f} | {r['iou_1px']:.4f} | "
            f"{r['svg_kib']:.0f} | {r['s']:.2f} |"
        )
    head = (
        f"SVG round trip, {len(sample_sketches())} sample sketches per style, supersampling "
        f"{SVG_SUPERSAMPLE}x, polygons; stated tolerance: mean abs diff <= {SVG_MAX_MEAN_ABS}, "
        f"1 px tolerant IoU >= {SVG_MIN_IOU_1PX}. {commit_line()}"
    )
    (HERE / "results.md").write_text(head + "\n\n" + "\n".join(table) + "\n")
    (HERE / "results.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(head, *table, sep="\n")


if __name__ == "__main__":
    main()
