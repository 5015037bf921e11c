"""The shipped double model on the test icon ``feather-umbrella``, raw, BFS (top) and raster
(bottom) order, rows 150-230 (the umbrella's rim) at 2x: where the patch below a stroke is
translated first (BFS), the double line breaks into dashes.

    .venv/bin/python -m experiments.quality.lost_lines.order_figure
    .venv/bin/python -m experiments.quality.lost_lines.order_figure --contexts 0 8 16 24 \
        --out outputs/lost/umbrella_contexts.png

``--contexts``: instead, one BFS row per ``grid.context`` (px of ring) into ``--out``;
``--orders``: one row per traversal order (e.g. ``bfs ink_first raster``) into ``--out``;
``--along``: the orders' rows once per ``grid.strip_along`` (px or ``auto``; default: auto).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np
from experiments.common import stamp_png
from PIL import Image

from sketchpatch.data.heldout import load_heldout
from sketchpatch.imaging.ink import to_paper
from sketchpatch.inference.stylizer import Stylizer
from sketchpatch.quilting.quilt import STRIP_ALONG

OUT = Path(__file__).resolve().parent / "umbrella_bfs_raster.png"


def along_value(text: str) -> int | str:
    """A ``--along`` value: px, or ``auto``."""
    return text if text == "auto" else int(text)


def main(argv: list[str] | None = None) -> None:
    """Write :data:`OUT` (or, with ``--contexts``, the ring sheet into ``--out``)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--contexts", nargs="+", type=int, default=None)
    p.add_argument("--orders", nargs="+", default=["bfs", "raster"])
    p.add_argument("--along", nargs="+", type=along_value, default=[STRIP_ALONG])
    p.add_argument("--out", type=Path, default=OUT)
    a = p.parse_args(argv)
    engine = Stylizer.from_pretrained("double", backend="eager", precision="32")
    ink = load_heldout("test")["feather-umbrella"]
    runs = [{"order": o, "strip_along": v} for v in a.along for o in a.orders]
    if a.contexts:
        runs = [{"order": "bfs", "context": c} for c in a.contexts]
    rows = []
    for run in runs:
        settings = engine.settings(clean_paper=0, clean_detached=0, **run)
        rows.append(engine.stylize_ink(ink, settings).styled[0][150:230])
    gap = np.ones((4, rows[0].shape[1]))
    image = np.concatenate([part for row in rows for part in (row, gap)][:-1])
    paper = to_paper(image[None])
    big = Image.fromarray(paper).resize((paper.shape[1] * 2, paper.shape[0] * 2), Image.NEAREST)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    big.save(a.out)
    command = shlex.join(["python", "-m", "experiments.quality.lost_lines.order_figure",
                          *(sys.argv[1:] if argv is None else argv)])  # fmt: skip
    stamp_png(a.out, command)
    print(a.out)


if __name__ == "__main__":
    main()
