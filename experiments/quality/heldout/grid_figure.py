"""The held-out records' grids (``<style>/grid.png``) redrawn from committed copies of the
images they show (``make figures`` step).

    python -m experiments.quality.heldout.grid_figure            # redraw the four grids
    python -m experiments.quality.heldout.grid_figure --collect  # copy the runs' images first

``--collect`` reads each style's run folders under ``outputs/heldout/<split>/<style>/`` (as
:mod:`experiments.quality.heldout.run` left them; the methods are those its committed
``metrics.json`` scored) the way the run read them, and writes the cells of its grid (input,
truth and every method's raw output of every ``GRID_EVERY``-th sketch) as one-channel ink
PNGs into ``<style>/outputs/<column>/<sketch>.png`` beside this file. The grids are drawn
from those copies alone, by the run's own drawing code
(:func:`experiments.quality.heldout.run.draw_grid`).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
from experiments.common import ROOT, command_line, stamp_png
from experiments.quality.heldout.run import METHODS, draw_grid, grid_cells

from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES
from sketchpatch.evaluation.report import load_run, read_ink_as_is

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.heldout.grid_figure"
FIXED = ("input", "truth")  # the copies' folders before the methods'


def collect(style: str, root: Path = ROOT) -> Path:
    """Copy the cells of ``style``'s grid from its run folders; the copies' folder."""
    record = json.loads((HERE / style / "metrics.json").read_text())
    work = root / "outputs" / "heldout" / record["split"] / style
    methods = [m for m in METHODS if m in record["raw"]]
    exemplar, truth = work / "exemplar" / "styled.png", work / "truth"
    loaded = {m: load_run(work / "stylized" / m, exemplar=exemplar, truth=truth) for m in methods}
    dest = HERE / style / "outputs"
    shutil.rmtree(dest, ignore_errors=True)
    for stem, images in grid_cells(loaded, methods).items():
        for name, ink in zip((*FIXED, *methods), images, strict=True):
            write_ink(dest / name / f"{stem}.png", ink)
    return dest


def copied_cells(style: str) -> tuple[dict[str, list[np.ndarray]], list[str]]:
    """The committed copies of ``style``'s grid: its cells per sketch, and the methods."""
    base = HERE / style / "outputs"
    methods = [m for m in METHODS if (base / m).is_dir()]
    stems = sorted(p.stem for p in (base / FIXED[0]).glob("*.png"))
    if not stems:
        raise FileNotFoundError(f"{base}: no copies (run {MODULE} --collect)")
    names = (*FIXED, *methods)
    cells = {s: [read_ink_as_is(base / n / f"{s}.png") for n in names] for s in stems}
    return cells, methods


def draw(style: str, command: str) -> Path:
    """``<style>/grid.png`` redrawn from the copies and stamped with ``command``; its path."""
    cells, methods = copied_cells(style)
    size = int(next(iter(cells.values()))[0].shape[-1])
    out = draw_grid(cells, methods, HERE / style / "grid.png", size)
    stamp_png(out, command)
    return out


def main(argv: list[str] | None = None) -> None:
    """Redraw (after ``--collect``: copy first) the grids of the styles asked for."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--styles", nargs="+", default=list(STYLE_NAMES), choices=STYLE_NAMES)
    p.add_argument("--collect", action="store_true", help="copy the runs' images first")
    a = p.parse_args(argv)
    command = command_line(MODULE, argv)
    for style in a.styles:
        if a.collect:
            print(collect(style))
        print(draw(style, command))


if __name__ == "__main__":
    main()
