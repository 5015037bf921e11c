"""``demo_double.png`` (input | BFS | raster | ground truth of the demo's trained model),
redrawn from committed copies of the run's outputs (``make figures`` step).

    python -m experiments.demo.demo.figure            # redraw demo_double.png
    python -m experiments.demo.demo.figure --collect  # copy the run's outputs first

``--collect`` copies the files :func:`run.demo_figure` reads for :data:`run.FIGURE_SKETCHES`
(``sketches/``, ``trained_bfs/`` with its ``_truth`` files, ``trained_raster/``) from the
demo run of the README (``--figure experiments/demo/demo/demo_double.png``, written to
:data:`RUN`) into ``outputs/`` beside this file; the figure is drawn from those copies alone,
by the same function.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from experiments.common import ROOT, redraw_main
from experiments.demo.demo.run import FIGURE_SKETCHES, demo_figure

HERE = Path(__file__).resolve().parent
MODULE = "experiments.demo.demo.figure"
RUN = "outputs/demo"  # the run folder the figure was drawn from
FILES = (
    "sketches/{}.png",
    "trained_bfs/{}.png",
    "trained_bfs/{}_truth.png",
    "trained_raster/{}.png",
)


def collect(root: Path = ROOT) -> None:
    """Copy the run's files that the figure shows beside this file."""
    for name in FIGURE_SKETCHES:
        for pattern in FILES:
            dest = HERE / "outputs" / pattern.format(name)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / RUN / pattern.format(name), dest)


def draw(command: str) -> Path:
    """``demo_double.png`` from the committed copies, stamped with ``command``; its path."""
    return demo_figure(HERE / "outputs", HERE / "demo_double.png", command)


def main(argv: list[str] | None = None) -> None:
    """Copy the run's outputs if asked (``--collect``), redraw and print the figure's path."""
    redraw_main(MODULE, __doc__.splitlines()[0], collect, draw, argv)


if __name__ == "__main__":
    main()
