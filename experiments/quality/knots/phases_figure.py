"""Where the knots sit on the patch grid: the shipped ``double`` model on the sheet of long
straight strokes (:func:`experiments.quality.learning_curve.run.lines_sketch`), raw, default
settings, the top horizontal stroke at 3x, with the grid phases drawn as dotted lines (red:
phase 0, a patch's own edge; blue: 8, the reference cut; green: 16, where the overlap ends);
the ground truth below, on the same lines.

    .venv/bin/python -m experiments.quality.knots.phases_figure
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from experiments.common import stamp_png
from experiments.quality.learning_curve.run import lines_sketch
from PIL import Image, ImageDraw

from sketchpatch.data.procedural import apply_style
from sketchpatch.imaging.ink import to_paper
from sketchpatch.inference.stylizer import Stylizer

OUT = Path(__file__).resolve().parent / "lines_double_shipped_phases.png"
PHASES = {0: (220, 0, 0), 8: (0, 0, 220), 16: (0, 150, 0)}  # phase -> colour
ZOOM = 3


def paper(ink: np.ndarray) -> Image.Image:
    """``(H, W)`` ink in [0, 1] -> an RGB black-on-white picture at :data:`ZOOM`."""
    im = Image.fromarray(to_paper(ink[None])).convert("RGB")
    return im.resize((im.width * ZOOM, im.height * ZOOM), Image.NEAREST)


def draw_phases(im: Image.Image, x0: int, origin: int, stride: int) -> None:
    """Dotted vertical lines at every column ``x`` (crop starts at ``x0``) whose grid phase
    ``(x - origin) mod stride`` is a key of :data:`PHASES`."""
    draw = ImageDraw.Draw(im)
    for x in range(x0, x0 + im.width // ZOOM):
        colour = PHASES.get((x - origin) % stride)
        if colour is None:
            continue
        px = (x - x0) * ZOOM + ZOOM // 2
        for y in range(0, im.height, 6):
            draw.line([(px, y), (px, y + 2)], fill=colour)


def main() -> None:
    """Write :data:`OUT`."""
    engine = Stylizer.from_pretrained("double", backend="eager", precision="32")
    sketch = lines_sketch()
    result = engine.stylize_ink(sketch, engine.settings(clean_paper=0, clean_detached=0))
    truth = apply_style(sketch, "double", 6.0, 0)
    grid = result.grid
    size = sketch.shape[-1]
    top = size // 10 + 1  # the top horizontal stroke of the sheet
    rows, cols = slice(top - 20, top + 40), slice(top - 20, size - top + 20)
    pictures = [paper(result.styled[0][rows, cols]), paper(truth[0][rows, cols])]
    for im in pictures:
        draw_phases(im, cols.start, grid.origin[1], grid.stride)
    sheet = Image.new("RGB", (pictures[0].width, 2 * pictures[0].height + 8), (128, 128, 128))
    sheet.paste(pictures[0], (0, 0))
    sheet.paste(pictures[1], (0, pictures[0].height + 8))
    sheet.save(OUT)
    stamp_png(OUT, "python -m experiments.quality.knots.phases_figure")
    print(OUT)


if __name__ == "__main__":
    main()
