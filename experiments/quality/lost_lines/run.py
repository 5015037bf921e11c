"""Where strokes lose their decoration: the truth's ink missing from the raw output, profiled
by position modulo the patch grid, under grid shifts and strip widths; and one patch at a
time, a horizontal stroke at every row of a hybrid with a true styled top strip.

    .venv/bin/python -m experiments.quality.lost_lines.run --style double \\
        [--ckpt NAME=PATH ...] [--record experiments/quality/lost_lines/double]

Validation split, raw output (BFS, ``clean_paper=0``, ``clean_detached=0``), torch eager
float32. Missing ink: truth ink with no output ink within 2 px. Writes ``metrics.json`` and
``README`` numbers are read from it.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

import numpy as np
import torch
from experiments.common import commit_line, machine_facts
from experiments.quality.validation.run import load_arm
from scipy import ndimage

from sketchpatch.assets import shipped_checkpoint
from sketchpatch.data.heldout import load_heldout
from sketchpatch.data.procedural import ALL_STYLE_NAMES, apply_style
from sketchpatch.evaluation.tables import write_json
from sketchpatch.inference.stylizer import Stylizer

REACH = 2.0  # px: truth ink with output ink this close is drawn
VARIANTS = {  # whole strips (the paper) under grid shifts and strip widths; notched strips
    "whole": {"strip_notch": 0},
    "whole_pad_52": {"strip_notch": 0, "pad": 52},
    "whole_pad_64": {"strip_notch": 0, "pad": 64},
    "whole_strip_8": {"strip_notch": 0, "strip": 8},
    "whole_strip_12": {"strip_notch": 0, "strip": 12},
    "whole_overlap_24": {"strip_notch": 0, "overlap": 24},
    "notch_3": {"strip_notch": 3},  # the default
    "notch_6": {"strip_notch": 6},
}


def missing_by_phase(
    engine: Stylizer, sketches: dict[str, np.ndarray], truths: dict[str, np.ndarray], **kw: Any
) -> dict[str, Any]:
    """Share of the truth's ink missing from the output, overall and per grid phase (rows and
    columns pooled: ``(y - origin) mod stride`` and ``(x - origin) mod stride``)."""
    settings = engine.settings(clean_paper=0, clean_detached=0, **kw)
    missed = drawn = None
    total_missing = total = 0
    for name, ink in sketches.items():
        result = engine.stylize_ink(ink, settings)
        truth = truths[name][0] > 0.5
        out = result.styled[0] > 0.5
        miss = truth & (ndimage.distance_transform_edt(~out) > REACH)
        grid = result.grid
        if missed is None:
            missed, drawn = np.zeros(grid.stride), np.zeros(grid.stride)
        ys, xs = np.nonzero(truth)
        my, mx = np.nonzero(miss)
        for pos, origin, counts in (
            (ys, grid.origin[0], drawn),
            (xs, grid.origin[1], drawn),
            (my, grid.origin[0], missed),
            (mx, grid.origin[1], missed),
        ):
            np.add.at(counts, (pos - origin) % grid.stride, 1)
        total_missing += int(miss.sum())
        total += int(truth.sum())
    rate = missed / np.maximum(drawn, 1)
    worst = np.argsort(rate)[::-1][:4]
    return {
        "missing": total_missing / total,
        "worst_phases": [int(p) for p in worst],
        "worst_rates": [float(rate[p]) for p in worst],
        "rate_by_phase": [float(r) for r in rate],
    }


def stroke_row_recall(generator: torch.nn.Module, style: str, border: int) -> dict[int, float]:
    """Recall (2 px) of the truth inside the plain interior of hybrids of a long horizontal
    6 px stroke centred at patch row ``k`` (4..59), the top ``border`` rows taken from the
    true style (0: a fully plain patch); 14 patches along the stroke per row."""
    recall = {}
    for k in range(4, 60):
        sketch = np.zeros((1, 256, 256), np.float32)
        sketch[0, 96 + k - 3 : 96 + k + 3, 20:236] = 1.0
        truth = apply_style(sketch, style, 6.0, 0)
        xs = range(40, 180, 10)
        plain = np.stack([sketch[:, 96:160, x : x + 64] for x in xs])
        target = np.stack([truth[:, 96:160, x : x + 64] for x in xs])
        hybrid = plain.copy()
        hybrid[:, :, :border] = target[:, :, :border]
        with torch.no_grad():
            out = generator(torch.from_numpy(hybrid) * 2 - 1).numpy() * 0.5 + 0.5
        got, want = out[:, 0, border:] > 0.5, target[:, 0, border:] > 0.5
        if not want.any():
            continue
        near = np.stack(
            [ndimage.distance_transform_edt(~g) if g.any() else np.full(g.shape, 1e9) for g in got]
        )
        recall[k] = float(((near <= REACH) & want).sum() / want.sum())
    return recall


def main(argv: list[str] | None = None) -> None:
    """Profile the checkpoints (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--style", required=True, choices=ALL_STYLE_NAMES)
    p.add_argument(
        "--ckpt", action="append", default=[], help="NAME=PATH or PATH#raw (default: shipped)"
    )
    p.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated")
    p.add_argument("--record", required=True)
    a = p.parse_args(argv)
    arms = dict(item.split("=", 1) for item in a.ckpt) or {
        "shipped": str(shipped_checkpoint(a.style))
    }
    sketches = load_heldout("validation")
    truths = {n: apply_style(ink, a.style, 6.0, 0) for n, ink in sketches.items()}
    results: dict[str, Any] = {}
    for name, path in arms.items():
        engine = load_arm(path)
        generator = engine.generator
        phases = {}
        for variant in a.variants.split(","):
            phases[variant] = missing_by_phase(engine, sketches, truths, **VARIANTS[variant])
            row = phases[variant]
            print(
                f"{name} {variant}: missing {row['missing']:.4f}, worst phases "
                f"{row['worst_phases']} at {np.round(row['worst_rates'], 3).tolist()}",
                flush=True,
            )
        rows = {b: stroke_row_recall(generator, a.style, b) for b in (0, 16)}
        for b, rec in rows.items():
            low = {k: round(v, 2) for k, v in rec.items() if v < 0.9}
            print(f"{name} border {b}: rows with recall < 0.9: {low}", flush=True)
        results[name] = {"path": path, "phases": phases, "stroke_row_recall": rows}
    command = shlex.join(
        ["python", "-m", "experiments.quality.lost_lines.run", *(argv or sys.argv[1:])]
    )
    about = {"style": a.style, "split": "validation", "command": command,
             "git commit": commit_line(), "machine": machine_facts()}  # fmt: skip
    record = Path(a.record)
    record.mkdir(parents=True, exist_ok=True)
    write_json({**about, "checkpoints": results}, record / "metrics.json")


if __name__ == "__main__":
    main()
