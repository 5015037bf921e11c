"""Stamp the committed figures of recorded runs with the command and commit that made them.

Most committed PNGs come from long runs (trainings, comparisons) that cannot be redone in a
``make figures``; :data:`RECORDED` holds, for each, the command its README (or its script,
or the results file written beside it) gives, and the commit: the one its README or record
names where it names one, else the commit that recorded the file, marked as such. A figure
whose producing command is not recorded anywhere gets what its README says about how it was
made, quoted (:data:`UNCLEAR` lists them). The PNGs that ``experiments.figures`` rebuilds are
stamped by their own scripts and are not in the table.

    .venv/bin/python -m experiments.stamp_recorded [--check] [--force]

Stamps every table entry that carries no stamp yet (``--force``: every one whose stamp
differs from the table), pixels unchanged. ``--check`` writes nothing and exits 1 if a
tracked figure (a PNG outside the package's data, :data:`NOT_FIGURES`) carries no stamp, if a
table entry names no command (:data:`UNCLEAR`), or if a figure is unstamped and neither in
the table nor rebuilt by a figure step (a run's script stamps its own figures as it runs).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from dataclasses import dataclass

from experiments.common import ROOT, read_stamp, stamp_png
from experiments.figures import FIGURES

RECORDED_NOTE = "recorded; made by the run its README describes"
# tracked PNGs that are data, not figures: the package's assets (sketches), test fixtures,
# and the copies of runs' outputs that ``make figures`` redraws from (``<folder>/outputs/``)
NOT_FIGURES = ("src/", "tests/")
COPIES = "/outputs/"


def is_figure(path: str) -> bool:
    """Whether a tracked PNG's repository path names a figure, not data or a run's copy."""
    return not path.startswith(NOT_FIGURES) and COPIES not in path


@dataclass(frozen=True)
class Recorded:
    """The stamp of one recorded figure."""

    command: str
    commit: str
    unclear: bool = False  # no producing command recorded: ``command`` quotes the README


def recorded(commit: str) -> str:
    """A commit that recorded the file, not one its README names as the producing one."""
    return f"{commit} ({RECORDED_NOTE})"


def readme_says(quote: str) -> str:
    """The stamp command of a figure whose command is not recorded: its README, quoted."""
    return f'not recorded; its README says: "{quote}"'


# --- commands, as their READMEs give them -----------------------------------------------
PAPER_TABLE = "nice -n 10 .venv/bin/python -m experiments.quality.paper_table.run --steps 250"
PAPER_TABLE_1000 = (
    "nice -n 19 env OMP_NUM_THREADS=1 python -m experiments.quality.paper_table.run"
    " --styles double --steps 1000 --no-timing --out outputs/paper_table_1000"
    "   # copied to double_1000/"
)


RECORDED: dict[str, Recorded] = {
    # quality/paper_table
    **{
        f"experiments/quality/paper_table/contact_{style}_{group}.png": Recorded(
            PAPER_TABLE,
            "db639990f8db6ca29cb2abf9381a1d8a46d0d362 (its README names it: run from a clean"
            " export of it)",
        )
        for style in ("double", "hatched")
        for group in ("hybrids", "loss", "order", "zoom")
    },
    **{
        f"experiments/quality/paper_table/double_1000/contact_double_{group}.png": Recorded(
            PAPER_TABLE_1000,
            "65b069f7a08fb7c287a00fe76081f6535c57792d (its results.json names it; the run"
            " ended on e929296cbb51e2ab8290fe7e4700d85bf86fa453)",
        )
        for group in ("hybrids", "loss", "order", "zoom")
    },
    # speed
    "experiments/speed/int8_onnx/house.png": Recorded(
        "OMP_NUM_THREADS=1 .venv/bin/python -m experiments.speed.int8_onnx.run",
        "a2880c6148b7a5dcb11b473b50548486288d4c13 (its README and results.json name it)",
    ),
}
UNCLEAR = sorted(path for path, entry in RECORDED.items() if entry.unclear)


def tracked_figures() -> list[str] | None:
    """The figures git tracks: ``git ls-files "*.png"`` that :func:`is_figure` keeps; None
    without git or outside a checkout."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "*.png"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=30,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return sorted(p for p in out.stdout.split() if is_figure(p))


def rebuilt() -> set[str]:
    """The PNGs that ``experiments.figures`` steps rebuild and stamp themselves."""
    return {o for step in FIGURES for o in step.outputs if o.endswith(".png")}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="report only, write nothing")
    parser.add_argument("--force", action="store_true", help="restamp where the stamp differs")
    args = parser.parse_args(argv)
    problems = []
    for path, entry in RECORDED.items():
        file = ROOT / path
        if not file.exists():
            problems.append(f"{path}: in the table, not in the tree")
            continue
        stamp = read_stamp(file)
        want = {"sketchpatch:commit": entry.commit, "sketchpatch:command": entry.command}
        if stamp == want or (stamp and not args.force):
            continue
        if args.check:
            if not stamp:
                problems.append(f"{path}: no stamp")
            continue
        stamp_png(file, entry.command, entry.commit)
        print(f"stamped {path}" + (" (command unclear)" if entry.unclear else ""))
    tracked = tracked_figures()
    if tracked is None:
        print("git unavailable: the tracked PNGs were not checked")
    else:
        for path in sorted(set(tracked) - set(RECORDED)):
            stamp = read_stamp(ROOT / path)
            if path in rebuilt() and not stamp:
                problems.append(f"{path}: no stamp (python -m experiments.figures rebuilds it)")
            elif path not in rebuilt() and "sketchpatch:command" not in stamp:
                # a run's own figure, stamped by its script as it ran, needs no table entry
                problems.append(f"{path}: tracked, unstamped, neither in the table nor rebuilt")
    if args.check:
        problems += [f"{path}: its stamp names no command (quotes its README)" for path in UNCLEAR]
    for line in problems:
        print(line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
