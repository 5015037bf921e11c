"""The held-out test split's figure and per-font sheets, redrawn from committed copies of the
runs' outputs (``make figures`` step).

    python -m experiments.typefaces.unpaired_typeface.test_split.figure            # redraw
    python -m experiments.typefaces.unpaired_typeface.test_split.figure --collect  # copy first

``--collect`` copies, per font of :data:`RUNS`, the stylized test sketches and the glyph grid
(``STEM.png``, ``glyphs.png``) that the README's scoring commands wrote under ``outputs/``
into ``outputs/<font>/`` beside this file (``outputs/tf_record_test_all`` holds byte-identical
copies, the folder ``figure.png`` was first drawn from). The pictures are then drawn from
those copies alone, with the run script's own drawing code: ``sheet_<font>.png`` (input |
output, every copied sketch in the split's order; :func:`run.sheet`) and ``figure.png`` (glyph
grids, then input | each font for :data:`STEMS`; :func:`run.figure`).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from experiments.common import ROOT, redraw_main, stamp_png
from experiments.typefaces.unpaired_typeface.run import figure, load_sketches, sheet

from sketchpatch.data.io import read_ink

HERE = Path(__file__).resolve().parent
MODULE = "experiments.typefaces.unpaired_typeface.test_split.figure"
SPLIT = "test"
# font -> the folder its scoring run wrote (outputs/<folder>/<font>/), in the figure's order
RUNS = {
    "akronim": "outputs/tf_record_test",
    "monoton": "outputs/tf_record_test_monoton",
    "trainone": "outputs/tf_record_test_trainone",
    "cabinsketch": "outputs/tf_record_test_cabinsketch",
}
STEMS = ("feather-anchor", "heroicons-home-modern", "tabler-sailboat")  # the figure's rows


def collect(root: Path = ROOT) -> None:
    """Copy each font's stylized test sketches and glyph grid beside this file."""
    stems = set(load_sketches(SPLIT))
    for font, folder in RUNS.items():
        src, dest = root / folder / font, HERE / "outputs" / font
        dest.mkdir(parents=True, exist_ok=True)
        for path in sorted(src.glob("*.png")):
            if path.stem in stems or path.stem == "glyphs":
                shutil.copyfile(path, dest / path.name)


def draw(command: str) -> list[Path]:
    """The sheets and ``figure.png`` from the committed copies, stamped with ``command``;
    their paths."""
    sketches = load_sketches(SPLIT)
    copies = HERE / "outputs"
    paths = []
    for font in RUNS:
        rows = [
            (ink, read_ink(copies / font / f"{stem}.png"))
            for stem, ink in sketches.items()
            if (copies / font / f"{stem}.png").is_file()
        ]
        paths.append(HERE / f"sheet_{font}.png")
        sheet(rows, paths[-1])
    paths.append(figure(copies, list(RUNS), list(STEMS), split=SPLIT, path=HERE / "figure.png"))
    for path in paths:
        stamp_png(path, command)
    return paths


def main(argv: list[str] | None = None) -> None:
    """Copy the runs' outputs if asked (``--collect``), redraw and print the paths."""
    redraw_main(MODULE, __doc__.splitlines()[0], collect, draw, argv)


if __name__ == "__main__":
    main()
