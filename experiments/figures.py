"""Rebuild every figure and table that can be rebuilt from recorded runs (``make figures``).

Each step of :data:`FIGURES` is one command of an experiment script that redraws from what
is committed (recorded results, procedural styles) and trains nothing; the script stamps
its PNGs with the commit and its command (``experiments.common.stamp_png``). The steps run
in order, each as its own process from the repository root; a step that fails is reported
and the others still run, and the exit status is 1 if any failed.

    .venv/bin/python -m experiments.figures [--list] [--only NAME ...]

Adding a step is one entry in :data:`FIGURES`: its name, its command (the arguments after
``python``) and the files it writes, relative to the repository root. Every step stamps
with the commit of the tree as the run started (``SKETCHPATCH_STAMP_COMMIT``), so that
one step's rewritten outputs do not mark the next step's as made from a changed tree.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from experiments.common import ROOT, commit_line, read_stamp


@dataclass(frozen=True)
class Figure:
    """One rebuild step: ``python <*command>`` from the repository root writes ``outputs``."""

    name: str
    command: tuple[str, ...]
    outputs: tuple[str, ...]


FIGURES: list[Figure] = [
    Figure(
        "learning-curves",
        ("-m", "experiments.quality.learning_curve.run", "--replot"),
        (
            "experiments/quality/learning_curve/curve_barbed.png",
            "experiments/quality/learning_curve/curve_double.png",
            "experiments/quality/learning_curve/curve_hatched.png",
            "experiments/quality/learning_curve/results.md",
        ),
    ),
    Figure(
        "learning-curves-validation",
        (
            "-m",
            "experiments.quality.learning_curve.run",
            "--replot",
            "--results",
            "experiments/quality/learning_curve/heldout_validation.json",
        ),
        (
            "experiments/quality/learning_curve/heldout_validation_double.png",
            "experiments/quality/learning_curve/heldout_validation_hatched.png",
            "experiments/quality/learning_curve/heldout_validation_rope.png",
            "experiments/quality/learning_curve/heldout_validation_ticks.png",
            "experiments/quality/learning_curve/heldout_validation.md",
        ),
    ),
    Figure(
        "learning-curves-test",
        (
            "-m",
            "experiments.quality.learning_curve.run",
            "--replot",
            "--results",
            "experiments/quality/learning_curve/heldout_test.json",
        ),
        (
            "experiments/quality/learning_curve/heldout_test_double.png",
            "experiments/quality/learning_curve/heldout_test_hatched.png",
            "experiments/quality/learning_curve/heldout_test.md",
        ),
    ),
    Figure(
        "heldout-styles",
        ("-m", "experiments.heldout.styles_figure"),
        ("experiments/heldout/styles.png",),
    ),
    Figure(
        "builtin-styles",
        ("-m", "experiments.demo.make_style_figure.run"),
        ("experiments/demo/make_style_figure/styles.png",),
    ),
    Figure(
        "readme",
        ("-m", "experiments.quality.heldout.readme_figure"),
        ("experiments/quality/heldout/readme.png",),
    ),
    Figure(
        "shipped-house",
        ("-m", "experiments.quality.pretrained.run", "--figure"),
        ("experiments/quality/pretrained/house_shipped_vs_truth.png",),
    ),
    Figure(
        "knot-profiles",
        (
            "-m",
            "experiments.quality.knots.run",
            "--replot",
            "double_1000",
            "double_4000",
            "hatched_4000",
        ),
        (
            "experiments/quality/knots/profile_double_1000.png",
            "experiments/quality/knots/profile_double_4000.png",
            "experiments/quality/knots/profile_hatched_4000.png",
        ),
    ),
    Figure(
        "knot-phases",
        ("-m", "experiments.quality.knots.phases_figure"),
        ("experiments/quality/knots/lines_double_shipped_phases.png",),
    ),
    Figure(
        "lost-lines-order",
        ("-m", "experiments.quality.lost_lines.order_figure", "--along", "0"),
        ("experiments/quality/lost_lines/umbrella_bfs_raster.png",),
    ),
    Figure(
        "lost-lines-along",
        (
            "-m",
            "experiments.quality.lost_lines.order_figure",
            "--along",
            "0",
            "8",
            "--out",
            "experiments/quality/lost_lines/umbrella_along.png",
        ),
        ("experiments/quality/lost_lines/umbrella_along.png",),
    ),
    Figure(
        "lost-lines-orders",
        (
            "-m",
            "experiments.quality.lost_lines.order_figure",
            "--orders",
            "bfs",
            "ink_first",
            "stroke_first",
            "raster",
            "--along",
            "0",
            "--out",
            "experiments/quality/lost_lines/umbrella_orders.png",
        ),
        ("experiments/quality/lost_lines/umbrella_orders.png",),
    ),
    Figure(
        "clean-raw-figure",
        ("-m", "experiments.quality.clean_raw.figure"),
        ("experiments/quality/clean_raw/figure.png",),
    ),
    Figure(
        "clean-raw-table",
        ("-m", "experiments.quality.clean_raw.table"),
        ("experiments/quality/clean_raw/results.md",),
    ),
    Figure(
        "heldout-grids",
        ("-m", "experiments.quality.heldout.grid_figure"),
        (
            "experiments/quality/heldout/barbed/grid.png",
            "experiments/quality/heldout/beads/grid.png",
            "experiments/quality/heldout/double/grid.png",
            "experiments/quality/heldout/hatched/grid.png",
        ),
    ),
    Figure(
        "validation-grids",
        ("-m", "experiments.quality.validation.grid_figure"),
        (
            "experiments/quality/validation/along_barbed/grid.png",
            "experiments/quality/validation/along_beads/grid.png",
            "experiments/quality/validation/along_double/grid.png",
            "experiments/quality/validation/along_hatched/grid.png",
            "experiments/quality/validation/context_barbed/grid.png",
            "experiments/quality/validation/context_beads/grid.png",
            "experiments/quality/validation/context_double/grid.png",
            "experiments/quality/validation/context_hatched/grid.png",
            "experiments/quality/validation/defer_double/grid.png",
            "experiments/quality/validation/defer_hatched/grid.png",
            "experiments/quality/validation/ema_constant_lr_no_disc/grid.png",
            "experiments/quality/validation/ema_double/grid.png",
            "experiments/quality/validation/gate_barbed/grid.png",
            "experiments/quality/validation/gate_beads/grid.png",
            "experiments/quality/validation/gate_double/grid.png",
            "experiments/quality/validation/gate_hatched/grid.png",
            "experiments/quality/validation/no_disc_barbed/grid.png",
            "experiments/quality/validation/no_disc_beads/grid.png",
            "experiments/quality/validation/no_disc_hatched/grid.png",
            "experiments/quality/validation/order_barbed/grid.png",
            "experiments/quality/validation/order_beads/grid.png",
            "experiments/quality/validation/order_double/grid.png",
            "experiments/quality/validation/order_hatched/grid.png",
            "experiments/quality/validation/plain_gate_barbed/grid.png",
            "experiments/quality/validation/plain_gate_beads/grid.png",
            "experiments/quality/validation/plain_gate_double/grid.png",
            "experiments/quality/validation/plain_gate_hatched/grid.png",
            "experiments/quality/validation/recipe_double/grid.png",
            "experiments/quality/validation/recipe_hatched/grid.png",
            "experiments/quality/validation/recipe_rope/grid.png",
            "experiments/quality/validation/recipe_ticks/grid.png",
            "experiments/quality/validation/seed_barbed/grid.png",
            "experiments/quality/validation/seed_beads/grid.png",
            "experiments/quality/validation/seed_double/grid.png",
            "experiments/quality/validation/seed_hatched/grid.png",
            "experiments/quality/validation/self_strips_double/grid.png",
            "experiments/quality/validation/spill_double/grid.png",
            "experiments/quality/validation/train_context_barbed/grid.png",
            "experiments/quality/validation/train_context_beads/grid.png",
            "experiments/quality/validation/train_context_hatched/grid.png",
            "experiments/quality/validation/w_disc_barbed/grid.png",
        ),
    ),
    Figure(
        "fragments-where",
        ("-m", "experiments.quality.fragments.where"),
        (
            "experiments/quality/fragments/where.png",
            "experiments/quality/fragments/where.md",
            "experiments/quality/fragments/where.json",
        ),
    ),
    Figure(
        "fragments-where-context",
        (
            "-m",
            "experiments.quality.fragments.where",
            "--context",
            "8",
            "--name",
            "where_context8",
        ),
        (
            "experiments/quality/fragments/where_context8.png",
            "experiments/quality/fragments/where_context8.md",
            "experiments/quality/fragments/where_context8.json",
        ),
    ),
    Figure(
        "typeface-test-split",
        ("-m", "experiments.typefaces.unpaired_typeface.test_split.figure"),
        (
            "experiments/typefaces/unpaired_typeface/test_split/figure.png",
            "experiments/typefaces/unpaired_typeface/test_split/sheet_akronim.png",
            "experiments/typefaces/unpaired_typeface/test_split/sheet_monoton.png",
            "experiments/typefaces/unpaired_typeface/test_split/sheet_trainone.png",
            "experiments/typefaces/unpaired_typeface/test_split/sheet_cabinsketch.png",
        ),
    ),
    Figure(
        "cyclegan-double-grids",
        ("-m", "experiments.typefaces.cyclegan_double.run", "--grids"),
        (
            "experiments/typefaces/cyclegan_double/styled_grid.png",
            "experiments/typefaces/cyclegan_double/plain_grid.png",
        ),
    ),
    Figure(
        "demo-figure",
        ("-m", "experiments.demo.demo.figure"),
        ("experiments/demo/demo/demo_double.png",),
    ),
    Figure(
        "image-analogies-demo",
        ("-m", "experiments.demo.image_analogies_demo.run"),
        ("experiments/demo/image_analogies_demo/image_analogies_demo.png",),
    ),
    Figure(
        "web-screenshot",
        (
            "-m",
            "experiments.demo.web.run",
            "--ckpt",
            "src/sketchpatch/assets/checkpoints/double.ckpt",
            "--sample",
            "house",
            "--order",
            "bfs",
        ),
        ("experiments/demo/web/screenshot.png", "experiments/demo/web/run.json"),
    ),
    Figure(
        "paper-table",
        ("-m", "experiments.quality.paper_table.run", "--sheets"),
        tuple(
            f"experiments/quality/paper_table/contact_{style}_{group}.png"
            for style in ("double", "hatched")
            for group in ("hybrids", "loss", "order", "zoom")
        ),
    ),
    Figure(
        "paper-table-1000",
        (
            "-m",
            "experiments.quality.paper_table.run",
            "--sheets",
            "--out",
            "experiments/quality/paper_table/double_1000",
        ),
        tuple(
            f"experiments/quality/paper_table/double_1000/contact_double_{group}.png"
            for group in ("hybrids", "loss", "order", "zoom")
        ),
    ),
    Figure(
        "int8-house",
        ("-m", "experiments.speed.int8_onnx.run", "--figure"),
        ("experiments/speed/int8_onnx/house.png",),
    ),
    Figure(
        "heldout-tables",
        ("-m", "experiments.quality.heldout.summary"),
        ("experiments/quality/heldout/summary.md",),
    ),
]


CAPTION = re.compile(r"<!-- figure-commit: (\S+) -->")


def caption(path: str, root: Path = ROOT) -> str:
    """The README line under a figure: the commit and command its stamp names."""
    stamp = read_stamp(root / path)
    commit = stamp.get("sketchpatch:commit", "unknown")
    short = commit[:7] + (" with uncommitted changes" if "uncommitted" in commit else "")
    command = stamp.get("sketchpatch:command", "unknown")
    return f"*Made at commit `{short}` by `{command}`.* <!-- figure-commit: {path} -->"


def update_captions(readme: Path, root: Path = ROOT) -> int:
    """Rewrite every caption line of ``readme`` (marked ``<!-- figure-commit: PATH -->``) from
    its figure's stamp; the number of captions."""
    lines = readme.read_text().splitlines(keepends=True)
    count = 0
    for i, line in enumerate(lines):
        match = CAPTION.search(line)
        if match:
            lines[i] = caption(match.group(1), root) + "\n"
            count += 1
    readme.write_text("".join(lines))
    return count


def caption_pages(root: Path = ROOT) -> list[Path]:
    """The markdown pages that carry figure captions: the README, and every other tracked
    ``.md`` file with a ``<!-- figure-commit: -->`` marker."""
    listed = subprocess.run(
        ["git", "ls-files", "*.md"], cwd=root, capture_output=True, text=True, check=False
    ).stdout.split()
    pages = [root / "README.md"]
    for name in listed:
        path = root / name
        if path != pages[0] and path.is_file() and CAPTION.search(path.read_text()):
            pages.append(path)
    return pages


def command_text(step: Figure) -> str:
    """The step's command as one would type it."""
    return shlex.join(["python", *step.command])


def run_step(step: Figure, commit: str, root: Path = ROOT) -> tuple[bool, float, str]:
    """Run one step, its stamps naming ``commit``; ``(ok, seconds, what went wrong)``. A step
    that exits 0 but leaves an output unwritten fails too."""
    start = time.time()
    print(f"== {step.name}: {command_text(step)}", flush=True)
    env = {**os.environ, "SKETCHPATCH_STAMP_COMMIT": commit}
    try:
        code = subprocess.run([sys.executable, *step.command], cwd=root, env=env).returncode
    except OSError as err:
        return False, time.time() - start, str(err)
    seconds = time.time() - start
    if code != 0:
        return False, seconds, f"exit status {code}"
    stale = [o for o in step.outputs if not (root / o).exists()]
    stale += [o for o in step.outputs if o not in stale and (root / o).stat().st_mtime < start - 1]
    if stale:
        return False, seconds, "did not write " + ", ".join(stale)
    return True, seconds, ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="list the steps and their outputs")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these steps")
    args = parser.parse_args(argv)
    names = [s.name for s in FIGURES]
    unknown = sorted(set(args.only or ()) - set(names))
    if unknown:
        parser.error(f"unknown step(s) {', '.join(unknown)}; the steps: {', '.join(names)}")
    steps = [s for s in FIGURES if not args.only or s.name in args.only]
    if args.list:
        for step in steps:
            print(f"{step.name}: {command_text(step)}")
            for output in step.outputs:
                print(f"    {output}")
        return 0
    commit = os.environ.get("SKETCHPATCH_STAMP_COMMIT") or commit_line()
    print(f"commit: {commit}")
    report = []
    for step in steps:
        ok, seconds, why = run_step(step, commit)
        report.append((step, ok, seconds, why))
    captions = sum(update_captions(page) for page in caption_pages())
    print(f"\nREADMEs: {captions} figure caption(s) rewritten from the stamps")
    print("figures:")
    for step, ok, seconds, why in report:
        status = "rebuilt" if ok else f"FAILED ({why})"
        print(f"  {step.name:18s} {status} in {seconds:.1f} s")
        if ok:
            for output in step.outputs:
                print(f"      {output}")
    failed = [step.name for step, ok, _, _ in report if not ok]
    if failed:
        print(f"{len(failed)} of {len(report)} step(s) failed: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
