"""The shipped double model on the test icon ``feather-umbrella``, raw, BFS (top) and raster
(bottom) order, rows 150-230 (the umbrella's rim) at 2x: where the patch below a stroke is
translated first (BFS), the double line breaks into dashes.

    .venv/bin/python -m experiments.quality.lost_lines.order_figure
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from experiments.common import stamp_png
from PIL import Image

from sketchpatch.data.heldout import load_heldout
from sketchpatch.imaging.ink import to_paper
from sketchpatch.inference.stylizer import Stylizer

OUT = Path(__file__).resolve().parent / "umbrella_bfs_raster.png"


def main() -> None:
    """Write :data:`OUT`."""
    engine = Stylizer.from_pretrained("double", backend="eager", precision="32")
    ink = load_heldout("test")["feather-umbrella"]
    rows = []
    for order in ("bfs", "raster"):
        settings = engine.settings(clean_paper=0, clean_detached=0, order=order)
        rows.append(engine.stylize_ink(ink, settings).styled[0][150:230])
    image = np.concatenate([rows[0], np.ones((4, rows[0].shape[1])), rows[1]])
    paper = to_paper(image[None])
    big = Image.fromarray(paper).resize((paper.shape[1] * 2, paper.shape[0] * 2), Image.NEAREST)
    big.save(OUT)
    stamp_png(OUT, "python -m experiments.quality.lost_lines.order_figure")
    print(OUT)


if __name__ == "__main__":
    main()
