"""The README's top figure: shipped models on held-out test sketches, raw, beside Image
Analogies and the truth, at 1:1 scale.

    .venv/bin/python -m experiments.quality.heldout.readme_figure [--out PATH]

Rows: two test sketches per built-in style (fixed names, not picked by score); columns: the
plain sketch, SketchPatch's raw output (no clean-up), SketchPatch with its default clean-ups,
Image Analogies (A / A' = the style's exemplar pair) and the ground truth. The PNG carries
the commit and this command (:func:`experiments.common.stamp_png`). About a minute on 2 cores.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np
from experiments.common import ROOT, stamp_png

from sketchpatch.api import Stylizer
from sketchpatch.baselines.image_analogies import image_analogies
from sketchpatch.data.heldout import load_heldout
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, paired_exemplar
from sketchpatch.evaluation.contact_sheet import contact_sheet

FIGURE = ROOT / "experiments" / "quality" / "heldout" / "readme.png"
# two test sketches per style, fixed by name before any output was seen
SKETCHES = {
    "double": ("feather-umbrella", "tabler-sailboat"),
    "beads": ("iconoir-bonfire", "feather-camera"),
    "barbed": ("heroicons-scale", "tabler-windmill"),
    "hatched": ("heroicons-rocket-launch", "iconoir-home"),
}
COLUMNS = ["sketch", "SketchPatch, raw", "SketchPatch, cleaned", "Image Analogies", "truth"]


def style_rows(style: str, sketches: dict[str, np.ndarray]) -> list[list[np.ndarray]]:
    """The figure's rows of one style: ``(1, H, W)`` ink images, ink = 1."""
    model = Stylizer.from_pretrained(style)
    styled, plain = paired_exemplar(style, 384, 6.0, 0)
    rows = []
    for name in SKETCHES[style]:
        ink = sketches[name]
        raw = model.stylize_ink(ink, model.settings(clean_paper=0, clean_detached=0)).styled
        cleaned = model.stylize_ink(ink, model.settings()).styled
        analogy = image_analogies(plain, styled, ink, levels=3)
        rows.append([ink, raw, cleaned, analogy, apply_style(ink, style, 6.0, 0)])
    return rows


def main(argv: list[str] | None = None) -> None:
    """Draw and stamp the figure (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(FIGURE))
    a = p.parse_args(argv)
    sketches = load_heldout("test")
    rows, labels = [], []
    for style in STYLE_NAMES:
        rows += style_rows(style, sketches)
        labels += [f"{style}: {name}" for name in SKETCHES[style]]
    out = Path(a.out)
    contact_sheet(rows, labels, out, columns=COLUMNS, cell=384)
    module = "experiments.quality.heldout.readme_figure"
    stamp_png(out, shlex.join(["python", "-m", module, *(argv or sys.argv[1:])]))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
