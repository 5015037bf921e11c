"""Every method on the held-out test split of one built-in style, raw and cleaned.

    .venv/bin/python -m experiments.quality.heldout.run --style double \\
        [--split test] [--work outputs/heldout/double] [--record experiments/quality/heldout]

The plain sketches are the held-out icons (:mod:`sketchpatch.data.heldout`; the *test* half
is only reported, never tuned on), their ground truths ``apply_style(sketch, style)``. The
methods:

* ``st``: the shipped SketchPatch model of the style (``assets/checkpoints/<style>.ckpt``);
* ``st_recipe``: SketchPatch trained here with exactly the baselines' recipe (same networks,
  batches and exemplar), so that ST and pix2pix differ only by the hybrids;
* ``st_recipe_clean``: the same with the generator's reach gate
  (``compare.CLEAN_RAW``, chosen on the validation split);
* ``pix2pix`` (the same network and recipe without hybrids, independent patches), ``pbcg``
  (patch CycleGAN), ``image_analogies``, ``gpdm`` (no training), ``fscg`` and ``nst`` (see
  :mod:`experiments.quality.compare.run`; listed as not run unless asked for).

Every output is scored raw (no clean-up: ST's paper and detached-ink clean-ups off) and again
after the same clean-up for every method, with :func:`sketchpatch.evaluation.metrics.score_all`
(which includes :mod:`sketchpatch.evaluation.defects`). Written to ``--record/<style>/``:
``metrics.json`` (per sketch and mean, both variants), ``grid.png`` (input, truth and every
method's raw output at 1:1 scale on a fixed subset of the split) and ``commands.sh`` (every
run's commands, appended).
``experiments.quality.heldout.summary`` turns the recorded ``metrics.json`` files into the
headline tables.
``experiments.quality.heldout.grid_figure --collect`` copies the grid's images beside it, from
which ``make figures`` redraws it.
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
from experiments.common import ROOT, commit_line, machine_facts, stamp_png
from experiments.quality.compare import run as compare
from omegaconf import OmegaConf

from sketchpatch.data.heldout import HELDOUT_SPLITS, load_heldout
from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, paired_exemplar
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.tables import write_json
from sketchpatch.inference.sketch import detached_reach

METHODS = (
    "st",
    "st_recipe",
    "st_recipe_clean",
    "pix2pix",
    "pbcg",
    "image_analogies",
    "gpdm",
    "fscg",
    "nst",
)
TITLES = {
    **compare.TITLES,
    "st": "SketchPatch (shipped)",
    "st_recipe": "SketchPatch (recipe)",
    "st_recipe_clean": "SketchPatch (recipe + reach gate)",
}
DEFAULT_METHODS = tuple(m for m in METHODS if m not in ("fscg", "nst"))  # CPU budget
NOT_ASKED = "not run in this record (CPU budget; see the README)"
GRID_EVERY = 5  # the grid shows every 5th sketch of the split (sorted names)


def parse_args(argv: list[str] | None = None) -> tuple[argparse.Namespace, argparse.Namespace]:
    """This script's options, and the comparison options they imply (recipe flags)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--style", default="double", choices=STYLE_NAMES)
    p.add_argument("--split", default="test", choices=HELDOUT_SPLITS)
    p.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS), choices=METHODS)
    p.add_argument("--work", default=None, help="default outputs/heldout/<split>/<style>")
    p.add_argument("--record", default="experiments/quality/heldout")
    p.add_argument("--st-ckpt", default=None, help="default: the shipped model of the style")
    p.add_argument("--reuse", action="store_true", help="keep finished stages in --work")
    p.add_argument("--steps", type=int, default=800, help="ST-recipe / pix2pix batches")
    p.add_argument("--cg-steps", type=int, default=400, help="PBCG batches")
    p.add_argument("--precision", default="32-true", choices=["bf16-mixed", "32-true"])
    p.add_argument("--threads", type=int, default=1)
    a = p.parse_args(argv)
    recipe = compare.parse_args(
        [
            "--style",
            a.style,
            "--steps",
            str(a.steps),
            "--cg-steps",
            str(a.cg_steps),
            "--fscg-steps",
            str(a.cg_steps),
            "--precision",
            a.precision,
            "--threads",
            str(a.threads),
            "--cleanup",
            "none",
        ]
    )
    return a, recipe


def prepare(split: str, recipe: argparse.Namespace, work: Path) -> tuple[Path, Path, Path]:
    """Held-out sketches, their truths and the exemplar pair under ``work``.

    Returns:
        ``(sketch folder, truth folder, styled exemplar file)``.
    """
    sketches, truth = work / "sketches", work / "truth"
    for stem, ink in load_heldout(split).items():
        write_ink(sketches / f"{stem}.png", ink)
        truth_ink = apply_style(ink, recipe.style, recipe.stroke_width, recipe.seed)
        write_ink(truth / f"{stem}.png", truth_ink)
    styled, plain = paired_exemplar(recipe.style, recipe.size, recipe.stroke_width, recipe.seed)
    write_ink(work / "exemplar" / "styled.png", styled)
    write_ink(work / "exemplar" / "plain.png", plain)
    return sketches, truth, work / "exemplar" / "styled.png"


def checkpoints(
    a: argparse.Namespace, recipe: argparse.Namespace, work: Path, run: compare.Runner
) -> dict[str, Path | None]:
    """Train what the asked methods need; the checkpoint of each method (None: no training)."""
    shipped = ROOT / "src" / "sketchpatch" / "assets" / "checkpoints" / f"{a.style}.ckpt"
    ckpts: dict[str, Path | None] = {"st": Path(a.st_ckpt) if a.st_ckpt else shipped}
    ckpts.update(image_analogies=None, gpdm=None, nst=None)
    trained = {
        "st_recipe": "st",
        "st_recipe_clean": "st_clean",
        "pix2pix": "pix2pix",
        "pbcg": "pbcg",
        "fscg": "fscg",
    }
    commands = compare.train_commands(recipe, work)
    for method, stage in trained.items():
        if method not in a.methods:
            continue
        args, ckpt = commands[stage]
        if not (a.reuse and ckpt.exists()):
            run(f"train {method}", args)
        ckpts[method] = Path(ckpt.read_text().strip()) if method == "pbcg" else ckpt
    return ckpts


def stylize_all(
    a: argparse.Namespace,
    recipe: argparse.Namespace,
    work: Path,
    run: compare.Runner,
    ckpts: dict[str, Path | None],
    sketches: Path,
    exemplar: Path,
) -> tuple[dict[str, Path], dict[str, str]]:
    """Every asked method's run folder, and why any method was not run."""
    runs: dict[str, Path] = {}
    unavailable = {m: NOT_ASKED for m in METHODS if m not in a.methods}
    for method in a.methods:
        out = work / "stylized" / method
        as_method = "st" if method.startswith("st_recipe") else method
        ckpt = ckpts.get(method)
        args = compare.stylize_command(as_method, ckpt, recipe, sketches, out, exemplar)
        if a.reuse and (out / "manifest.json").exists():
            runs[method] = out
            continue
        proc = run(f"stylize {method}", args, check=method != "nst")
        if proc.returncode != 0:
            errors = [ln for ln in (proc.stderr or "").splitlines() if ln.startswith("error: ")]
            unavailable[method] = errors[-1][len("error: ") :] if errors else "failed"
            continue
        runs[method] = out
    return runs, unavailable


def append_commands(path: Path, command: str, commands: list[str]) -> None:
    """Add this run's ``commands`` to the record's ``commands.sh`` under a header naming
    ``command``, the commit and the date; earlier runs' commands stay above it (a ``--reuse``
    run repeats only the stages it ran)."""
    previous = path.read_text() if path.is_file() else ""
    header = f"# {time.strftime('%Y-%m-%d')}, commit {commit_line()}: {command}"
    body = "\n\n".join(commands) if commands else "# (every stage reused)"
    path.write_text(previous + ("\n" if previous else "") + header + "\n" + body + "\n")


def slim(scored: dict[str, Any]) -> dict[str, Any]:
    """Per method: the mean metrics and the metrics of each sketch."""
    return {
        m: {"mean": r["mean"], "items": {i["stem"]: i["metrics"] for i in r["items"]}}
        for m, r in scored["methods"].items()
    }


def grid_cells(loaded: dict[str, Any], methods: list[str]) -> dict[str, list[np.ndarray]]:
    """Every ``GRID_EVERY``-th sketch of the loaded runs (sorted names) -> its input, truth
    and each of ``methods``' raw outputs, the cells of its grid row."""
    first = next(iter(loaded.values()))
    stems = sorted(item.stem for item in first.items)[::GRID_EVERY]
    by_method = {m: {item.stem: item for item in run.items} for m, run in loaded.items()}
    cells = {}
    for stem in stems:
        ref = by_method[methods[0]][stem]
        cells[stem] = [ref.sketch, ref.truth, *[by_method[m][stem].output for m in methods]]
    return cells


def draw_grid(
    cells: dict[str, list[np.ndarray]], methods: list[str], path: Path, size: int
) -> Path:
    """The grid of :func:`grid_cells` (one row per sketch, ``size`` px cells, 1:1) at
    ``path``; its path."""
    columns = ["input", "ground truth", *[TITLES[m] for m in methods]]
    contact_sheet(list(cells.values()), list(cells), path, columns=columns, cell=size)
    return path


def grid(loaded: dict[str, Any], methods: list[str], path: Path) -> Path:
    """Input, truth and each method's output at 1:1 scale for every ``GRID_EVERY``-th sketch."""
    size = int(next(iter(loaded.values())).items[0].sketch.shape[-1])
    return draw_grid(grid_cells(loaded, methods), methods, path, size)


def main(argv: list[str] | None = None) -> None:
    """Run the held-out comparison of one style (see the module docstring)."""
    a, recipe = parse_args(argv)
    work = Path(a.work or f"outputs/heldout/{a.split}/{a.style}").resolve()
    record = (Path(a.record) / a.style).resolve()
    record.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    run = compare.Runner(a.threads)
    sketches, truth, exemplar = prepare(a.split, recipe, work)
    ckpts = checkpoints(a, recipe, work, run)
    runs, unavailable = stylize_all(a, recipe, work, run, ckpts, sketches, exemplar)

    metrics_cfg = OmegaConf.load(ROOT / "conf" / "evaluate.yaml").metrics
    raw = compare.score(runs, exemplar, truth, metrics_cfg)
    reach = detached_reach("auto", recipe.stroke_width)
    cleaned = compare.score(runs, exemplar, truth, metrics_cfg, reach)
    module = "experiments.quality.heldout.run"
    command = shlex.join(["python", "-m", module, *(argv or sys.argv[1:])])
    figure = grid(raw["loaded"], [m for m in METHODS if m in runs], record / "grid.png")
    record_json = {
        "style": a.style,
        "split": a.split,
        "command": command,
        "git commit": commit_line(),
        "machine": machine_facts(),
        "checkpoints": {m: str(p) if p else None for m, p in ckpts.items()},
        "recipe": {"steps": a.steps, "cg_steps": a.cg_steps, "precision": a.precision},
        "cleanup_reach_px": reach,
        "wall seconds": run.seconds,
        "CPU seconds": run.cpu_seconds,
        "total wall seconds": round(time.perf_counter() - start, 1),
        "unavailable": unavailable,
        "raw": slim(raw),
        "cleaned": slim(cleaned),
    }
    write_json(record_json, record / "metrics.json")
    append_commands(record / "commands.sh", command, run.commands)
    stamp_png(figure, command)
    print(json.dumps({m: r["mean"].get("gt_ssim") for m, r in raw["methods"].items()}))
    print(f"record: {record}")


if __name__ == "__main__":
    main()
