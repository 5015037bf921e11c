"""Raw outputs of the clean-raw-output variants side by side, at 1:1 scale, from committed
copies (``make figures`` step).

    python -m experiments.quality.clean_raw.figure            # redraw figure.png
    python -m experiments.quality.clean_raw.figure --collect  # copy the runs' outputs first

``--collect`` copies the raw 2000-batch outputs of :data:`SKETCHES` for every run of
:data:`RUNS` that exists under ``outputs/`` (written by the commands in the README) into
``outputs/<style>/<variant>/`` beside this file, with the ground truths; the figure is drawn
from those copies alone. Rows: one per style and sketch; columns: truth, then each variant
(the columns of the first style; a style without a variant leaves that cell empty).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from experiments.common import ROOT, redraw_main, stamp_png

from sketchpatch.data.io import read_ink
from sketchpatch.evaluation.contact_sheet import contact_sheet

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.clean_raw.figure"
SKETCHES = ("feather-headphones", "heroicons-fire", "tabler-bike")
# style -> variant -> run folder under outputs/ (as the README's commands write them); the
# first run's folder also holds the style's validation truths
RUNS = {
    "hatched": {
        "baseline": "outputs/snap_base/hatched/small",
        "snap010": "outputs/snap_snap/hatched/small-snap010",
        "reach": "outputs/snap_reach/hatched/small-reach",
        "ink001": "outputs/snap_ink/hatched/small-ink001",
        "reach_ink001": "outputs/snap_combo/hatched/small-reach_ink001",
    },
    "ticks": {
        "baseline": "outputs/lc/ticks/small",
        "ink001": "outputs/snap_ink/ticks/small-ink001",
        "reach_ink001": "outputs/snap_combo/ticks/small-reach_ink001",
    },
}


def collect(root: Path = ROOT) -> None:
    """Copy the runs' raw outputs and truths of :data:`SKETCHES` beside this file."""
    for style, runs in RUNS.items():
        first = root / next(iter(runs.values()))
        sources = {"truth": first.parent / "validation" / "truth"}
        sources.update({v: root / f / "validation" / "batch002000_raw" for v, f in runs.items()})
        for variant, src in sources.items():
            if src.is_dir():
                dest = HERE / "outputs" / style / variant
                dest.mkdir(parents=True, exist_ok=True)
                for stem in SKETCHES:
                    shutil.copyfile(src / f"{stem}.png", dest / f"{stem}.png")


def draw(command: str) -> Path:
    """``figure.png`` from the committed copies; its path."""
    rows, labels, columns = [], [], []
    for style, runs in RUNS.items():
        base = HERE / "outputs" / style
        columns = columns or ["truth", *(v for v in runs if (base / v).is_dir())]
        for stem in SKETCHES:
            cells = [base / n / f"{stem}.png" for n in columns]
            rows.append([read_ink(c) if c.is_file() else None for c in cells])
            labels.append(f"{style}: {stem} (validation), raw output at 2000 batches")
    out = HERE / "figure.png"
    contact_sheet(rows, labels, out, columns=columns, cell=384)
    stamp_png(out, command)
    return out


def main(argv: list[str] | None = None) -> None:
    redraw_main(MODULE, __doc__.splitlines()[0], collect, draw, argv)


if __name__ == "__main__":
    main()
