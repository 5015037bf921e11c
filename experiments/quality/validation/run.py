"""Score ST checkpoints on the held-out *validation* split of a style: the split every choice
is made on (defaults, models, recipes), raw output, with the defect measures.

    .venv/bin/python -m experiments.quality.validation.run --style double \\
        --ckpt baseline=PATH --ckpt self_strips=PATH [--record experiments/quality/validation/NAME]

``PATH#raw`` scores a checkpoint's ``generator_raw.`` weights (with ``model.ema``: the last
iterate, where ``generator.`` holds the average), so one training gives both arms. Every arm
runs the same backend (torch eager, float32), so arms differ by their weights only, or by
the settings ``--arm-setting ARM:NAME=VALUE`` gives one arm (e.g. one checkpoint with and
without ``context``).

Each checkpoint stylizes the 32 validation sketches (BFS, no clean-up: ``clean_paper=0``,
``clean_detached=0``) in this process; every output is scored against
``apply_style(sketch, style)`` with :func:`sketchpatch.evaluation.metrics.score_all`.
Written to ``--record``: ``metrics.json`` (per sketch and mean per checkpoint), ``metrics.md``
(the means, best of each row computed) and ``grid.png`` (every 8th sketch, 1:1).
``experiments.quality.validation.grid_figure --collect`` re-makes the grid's images and keeps
copies beside it, from which ``make figures`` redraws it.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from experiments.common import commit_line, fmt, machine_facts, stamp_png
from experiments.quality.heldout.summary import MEASURES, best_of

from sketchpatch.api import Stylizer
from sketchpatch.data.heldout import load_heldout
from sketchpatch.data.procedural import ALL_STYLE_NAMES, apply_style, paired_exemplar
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.metrics import score_all
from sketchpatch.evaluation.report import mean_metrics
from sketchpatch.evaluation.tables import write_json
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.models.checkpoint import load_st_generator, read_checkpoint

GRID_EVERY = 8


def load_arm(spec: str, backend: str = "eager") -> Stylizer:
    """The engine for ``PATH`` or ``PATH#WEIGHTS`` (the ``generator_WEIGHTS.`` state dict of
    the checkpoint instead of ``generator.``), torch eager float32 on the CPU; another
    ``backend`` (``PATH`` only) as ``Stylizer.from_checkpoint`` loads it."""
    path, _, weights = spec.partition("#")
    if backend != "eager":
        if weights:
            raise ValueError(f"{spec}: #{weights} needs the eager backend")
        return Stylizer.from_checkpoint(path, backend=backend)
    generator, meta, seed = load_st_generator(path)
    if weights:
        prefix = f"generator_{weights}."
        state = read_checkpoint(path)["state_dict"]
        generator.load_state_dict(
            {k[len(prefix) :]: v for k, v in state.items() if k.startswith(prefix)}
        )
    return Stylizer(generator, meta, seed, checkpoint=path, backend="eager", precision="32",
                    device="cpu")  # fmt: skip


def raw_settings(model: Stylizer, settings_kw: dict[str, Any] | None = None) -> QuiltSettings:
    """The model's settings without clean-up (``settings_kw``: other QuiltSettings)."""
    return model.settings(clean_paper=0, clean_detached=0, **(settings_kw or {}))


def truths_of(sketches: dict[str, np.ndarray], style: str) -> dict[str, np.ndarray]:
    """The ground truth of each sketch: ``apply_style`` at the training width and seed."""
    return {n: apply_style(ink, style, 6.0, 0) for n, ink in sketches.items()}


def score_checkpoint(
    ckpt: str,
    style: str,
    sketches: dict[str, np.ndarray],
    truths: dict[str, np.ndarray],
    settings_kw: dict[str, Any] | None = None,
) -> tuple[dict[str, dict[str, float]], dict[str, np.ndarray], float]:
    """Raw outputs of one checkpoint (``settings_kw``: other QuiltSettings), their scores per
    sketch, and the stylize seconds."""
    model = load_arm(ckpt)
    settings = raw_settings(model, settings_kw)
    exemplar, _ = paired_exemplar(style, 384, 6.0, 0)
    outputs, scores, seconds = {}, {}, 0.0
    for name, ink in sketches.items():
        start = time.perf_counter()
        result = model.stylize_ink(ink, settings)
        seconds += time.perf_counter() - start
        outputs[name] = result.styled
        grid = result.grid
        scores[name] = score_all(
            result.styled,
            ink,
            exemplar=exemplar,
            truth=truths[name],
            stride=grid.stride,
            overlap=grid.overlap,
            origin=grid.origin,
        )
    return scores, outputs, seconds


def table(means: dict[str, dict[str, float]]) -> list[str]:
    """Measures in rows, checkpoints in columns, the best of each row bold."""
    names = list(means)
    lines = ["| measure | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for key, (label, higher) in MEASURES.items():
        values = {n: means[n].get(key) for n in names}
        best = best_of(values, higher)
        cells = [f"**{fmt(values[n])}**" if n in best else fmt(values[n]) for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def draw_grid(rows: dict[str, list[np.ndarray]], arms: list[str], path: Path) -> Path:
    """The grid at ``path``: per sketch (its row's label) the input, the truth and each arm's
    raw output, 1:1 in 384 px cells; its path."""
    columns = ["input", "truth", *arms]
    contact_sheet(list(rows.values()), list(rows), path, columns=columns, cell=384)
    return path


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The options (see the module docstring); ``settings``: the ``--setting`` values."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--style", required=True, choices=ALL_STYLE_NAMES)
    p.add_argument("--ckpt", action="append", required=True, help="NAME=PATH, repeatable")
    p.add_argument("--record", required=True)
    p.add_argument("--setting", action="append", default=[], help="NAME=VALUE (QuiltSettings)")
    p.add_argument("--arm-setting", action="append", default=[],
                   help="ARM:NAME=VALUE, a QuiltSettings value of one arm only")  # fmt: skip
    a = p.parse_args(argv)
    a.settings = {k: json.loads(v) for k, v in (item.split("=", 1) for item in a.setting)}
    a.arm_settings = {}
    for item in a.arm_setting:
        arm, _, pair = item.partition(":")
        key, _, value = pair.partition("=")
        a.arm_settings.setdefault(arm, {})[key] = json.loads(value)
    return a


def arm_settings(a: argparse.Namespace, arm: str) -> dict[str, Any]:
    """The QuiltSettings values of ``arm``: ``--setting`` ones, then its ``--arm-setting`` ones."""
    return {**a.settings, **a.arm_settings.get(arm, {})}


def main(argv: list[str] | None = None) -> None:
    """Score the checkpoints (see the module docstring)."""
    a = parse_args(argv)
    arms = dict(item.split("=", 1) for item in a.ckpt)
    record = Path(a.record)
    record.mkdir(parents=True, exist_ok=True)
    sketches = load_heldout("validation")
    truths = truths_of(sketches, a.style)
    results, means, outputs, seconds = {}, {}, {}, {}
    for name, path in arms.items():
        results[name], outputs[name], seconds[name] = score_checkpoint(
            path, a.style, sketches, truths, arm_settings(a, name)
        )
        means[name] = mean_metrics(list(results[name].values()))
        print(f"{name}: GT SSIM {means[name]['gt_ssim']:.3f}, {seconds[name]:.1f} s", flush=True)
    command = shlex.join(
        ["python", "-m", "experiments.quality.validation.run", *(argv or sys.argv[1:])]
    )
    about = {
        "style": a.style,
        "split": "validation",
        "command": command,
        "git commit": commit_line(),
        "machine": machine_facts(),
        "checkpoints": arms,
        "stylize seconds": seconds,
    }
    write_json({**about, "mean": means, "items": results}, record / "metrics.json")
    lines = [f"# Validation split, `{a.style}`, raw output", "", f"Command: `{command}`", ""]
    lines += [f"Commit `{about['git commit']}`.", ""] + table(means)
    (record / "metrics.md").write_text("\n".join(lines) + "\n")
    stems = sorted(sketches)[::GRID_EVERY]
    rows = {s: [sketches[s], truths[s], *[outputs[n][s] for n in arms]] for s in stems}
    stamp_png(draw_grid(rows, list(arms), record / "grid.png"), command)
    print("\n".join(table(means)))


if __name__ == "__main__":
    main()
