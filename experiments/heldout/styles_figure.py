"""Contact sheet of the validation-only procedural styles (``ticks``, ``rope``):
``styles.png`` beside this script, stamped with the commit and the command
(``experiments.common.stamp_png``).

One row per bundled sketch: the plain sketch, then each validation-only style applied to it
(its ground truth), at the sketches' stroke width. Black on white. These styles are never
trained into a shipped model (:data:`sketchpatch.data.procedural.VALIDATION_STYLE_NAMES`).

Usage::

    .venv/bin/python -m experiments.heldout.styles_figure [--out PATH] [--sketches NAME ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from experiments.common import command_line, stamp_png

from sketchpatch.data.procedural import VALIDATION_STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.evaluation.contact_sheet import contact_sheet

SKETCHES = ("flower", "house", "spiral")
STROKE_WIDTH = 6.0


def make_figure(
    out: Path, sketches: tuple[str, ...] = SKETCHES, seed: int = 0, cell: int = 384
) -> None:
    """Write the sheet: one row per sketch, columns plain and each validation-only style."""
    drawings = sample_sketches(384, STROKE_WIDTH)
    rows, labels = [], []
    for name in sketches:
        plain = drawings[name]
        t0 = time.perf_counter()
        styled = [
            apply_style(plain, s, stroke_width=STROKE_WIDTH, seed=seed)
            for s in VALIDATION_STYLE_NAMES
        ]
        print(f"{name:8s} {len(styled)} styles in {time.perf_counter() - t0:.2f} s")
        rows.append([plain, *styled])
        labels.append(f"{name} (w = {STROKE_WIDTH:g} px, seed {seed})")
    columns = ["plain", *(f"{s} (validation only)" for s in VALIDATION_STYLE_NAMES)]
    contact_sheet(rows, labels, out, columns=columns, cell=cell, font_size=16)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "styles.png")
    parser.add_argument("--sketches", nargs="+", default=list(SKETCHES))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    make_figure(args.out, tuple(args.sketches), args.seed)
    stamp_png(args.out, command_line("experiments.heldout.styles_figure", argv))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
