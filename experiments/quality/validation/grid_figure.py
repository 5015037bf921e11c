"""The validation records' grids (``<record>/grid.png``) redrawn from committed copies of the
images they show (``make figures`` step).

    python -m experiments.quality.validation.grid_figure            # redraw every grid
    python -m experiments.quality.validation.grid_figure --collect  # re-make the copies first

:mod:`experiments.quality.validation.run` keeps its outputs in memory (it writes only the
scores and the grid), so ``--collect`` re-makes the images of each record's grid as the run
made them: the grid's sketches (every ``GRID_EVERY``-th validation sketch) stylized again,
raw, with each arm of the record's ``metrics.json`` (its checkpoints under ``outputs/``, or
the shipped ones) and the settings of its command; no training, seconds per record. A record
made before a default changed is re-made with the defaults of its time (:data:`THEN`). The
inputs, truths and outputs are written as one-channel ink PNGs into
``<record>/outputs/<column>/<sketch>.png``; the grids are drawn from those copies alone, by
the run's own drawing code (:func:`experiments.quality.validation.run.draw_grid`).
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from experiments.common import ROOT, command_line, stamp_png
from experiments.quality.validation import run

from sketchpatch.data.heldout import load_heldout
from sketchpatch.data.io import write_ink
from sketchpatch.evaluation.report import read_ink_as_is

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.validation.grid_figure"
FIXED = ("input", "truth")  # the copies' folders before the arms'
# records made before a default changed: the settings (and backend) of their time. Whole
# strips before 28a05cd (grid.strip_notch, default 3); margins on before acdaf9a; the runner
# took Stylizer.from_checkpoint's backend (the ONNX export) before 3bfe704 (eager torch); no
# context ring (grid.context, default 8) for every record up to the context_* ones
WHOLE_STRIPS = {"strip_notch": 0}
NO_CONTEXT = {"context": 0}
BEFORE_CONTEXT = (
    "context_barbed", "context_beads", "context_double", "context_hatched", "defer_double",
    "defer_hatched", "ema_constant_lr_no_disc", "ema_double", "gate_barbed", "gate_beads",
    "gate_double", "gate_hatched", "no_disc_barbed", "no_disc_beads", "no_disc_hatched",
    "self_strips_double", "spill_double", "w_disc_barbed",
)  # fmt: skip
THEN: dict[str, tuple[dict[str, Any], str]] = {
    **{name: (NO_CONTEXT, "eager") for name in BEFORE_CONTEXT},
    "ema_double": ({**WHOLE_STRIPS, **NO_CONTEXT}, "eager"),
    "ema_constant_lr_no_disc": ({**WHOLE_STRIPS, **NO_CONTEXT}, "eager"),
    "spill_double": ({**WHOLE_STRIPS, **NO_CONTEXT}, "eager"),
    "no_disc_hatched": ({**WHOLE_STRIPS, **NO_CONTEXT}, "eager"),
    "self_strips_double": ({**WHOLE_STRIPS, "margins": True, **NO_CONTEXT}, "onnx"),
}
# strips whole where a stroke runs along their edge (grid.strip_along, default 8 px) for
# every record up to the along_* ones, whose arms name their own
NO_ALONG = {"strip_along": 0}
BEFORE_ALONG = (
    *BEFORE_CONTEXT, "along_barbed", "along_beads", "along_double", "along_hatched",
    "order_barbed", "order_beads", "order_double", "order_hatched", "plain_gate_barbed",
    "plain_gate_beads", "plain_gate_double", "plain_gate_hatched", "train_context_barbed",
    "train_context_beads", "train_context_hatched",
)  # fmt: skip


def settings_then(name: str) -> tuple[dict[str, Any], str]:
    """The settings (over the defaults) and backend that record ``name`` was made with."""
    then, backend = THEN.get(name, ({}, "eager"))
    return ({**NO_ALONG, **then} if name in BEFORE_ALONG else then), backend


def records() -> list[str]:
    """The names of the validation records (folders beside this file with a ``metrics.json``)."""
    return sorted(p.parent.name for p in HERE.glob("*/metrics.json"))


def arms_of(name: str) -> dict[str, str]:
    """Record ``name``'s arms, in its grid's column order: name -> checkpoint ``PATH[#W]``."""
    return json.loads((HERE / name / "metrics.json").read_text())["checkpoints"]


def collect(name: str, root: Path = ROOT) -> Path:
    """Re-make the images of record ``name``'s grid beside it; the copies' folder."""
    record = json.loads((HERE / name / "metrics.json").read_text())
    a = run.parse_args(shlex.split(record["command"])[3:])  # after "python -m MODULE"
    then, backend = settings_then(name)
    sketches = load_heldout("validation")
    sketches = {s: sketches[s] for s in sorted(sketches)[:: run.GRID_EVERY]}
    truths = run.truths_of(sketches, a.style)
    columns: dict[str, dict[str, np.ndarray]] = {FIXED[0]: sketches, FIXED[1]: truths}
    for arm, spec in arms_of(name).items():
        model = run.load_arm(spec if Path(spec).is_absolute() else str(root / spec), backend)
        settings = run.raw_settings(model, {**then, **run.arm_settings(a, arm)})
        columns[arm] = {s: model.stylize_ink(ink, settings).styled for s, ink in sketches.items()}
    dest = HERE / name / "outputs"
    shutil.rmtree(dest, ignore_errors=True)
    for column, images in columns.items():
        for stem, ink in images.items():
            write_ink(dest / column / f"{stem}.png", ink)
    return dest


def copied_rows(name: str) -> dict[str, list[np.ndarray]]:
    """The committed copies of record ``name``'s grid: per sketch, its row's images."""
    base = HERE / name / "outputs"
    stems = sorted(p.stem for p in (base / FIXED[0]).glob("*.png"))
    if not stems:
        raise FileNotFoundError(f"{base}: no copies (run {MODULE} --collect)")
    names = (*FIXED, *arms_of(name))
    return {s: [read_ink_as_is(base / n / f"{s}.png") for n in names] for s in stems}


def draw(name: str, command: str) -> Path:
    """``<name>/grid.png`` redrawn from the copies and stamped with ``command``; its path."""
    out = run.draw_grid(copied_rows(name), list(arms_of(name)), HERE / name / "grid.png")
    stamp_png(out, command)
    return out


def main(argv: list[str] | None = None) -> None:
    """Redraw (after ``--collect``: re-make the copies first) the grids asked for."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--records", nargs="+", default=records(), choices=records())
    p.add_argument("--collect", action="store_true", help="re-make the copies first")
    a = p.parse_args(argv)
    command = command_line(MODULE, argv)
    for name in a.records:
        if a.collect:
            print(collect(name))
        print(draw(name, command))


if __name__ == "__main__":
    main()
