"""Headline tables of the held-out comparison, from the recorded ``<style>/metrics.json``.

    .venv/bin/python -m experiments.quality.heldout.summary [--record experiments/quality/heldout]

Writes ``summary.md`` next to the records: per style one table on raw output (every method's
column, ``not run`` where a method has no record, the best of each row computed and bolded,
never chosen) with ST's cleaned output as its own column, and one table of every method after
the same clean-up; then the wins of the shipped ST model per measure. Nothing is trained or
stylized: it reads the records only.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from experiments.common import ROOT, fmt
from experiments.quality.heldout.run import DEFAULT_METHODS, METHODS, TITLES

# measure -> (label, True when higher is better)
MEASURES: dict[str, tuple[str, bool]] = {
    "gt_ssim": ("GT SSIM", True),
    "style_distance": ("style distance", False),
    "knot_peak": ("knot peak (error at the worst grid phase / median phase)", False),
    "seam_excess": ("seam excess over the truth's (oriented steps, worst phase)", False),
    "recall_1px": ("ink recall @ 1 px", True),
    "recall_2px": ("ink recall @ 2 px", True),
    "precision_2px": ("ink precision @ 2 px", True),
    "fragments": ("fragments (pieces touching no truth ink), per sketch", False),
    "fragment_largest_w2": ("largest fragment (stroke widths squared)", False),
    "small_pieces": ("small pieces per sketch (truth: see note)", False),
    "element_error": ("element count error (out / truth - 1, absolute)", False),
    "joint_recall": ("ink recall @ 2 px around joints", True),
    "joints_broken": ("broken joints per sketch (local recall < 0.9)", False),
}


def _value(record: dict[str, Any], variant: str, method: str, key: str) -> float | None:
    entry = record.get(variant, {}).get(method)
    if entry is None:
        return None
    value = entry["mean"].get(key)
    return None if value is None or (isinstance(value, float) and math.isnan(value)) else value


def best_of(values: dict[str, float | None], higher: bool) -> set[str]:
    """The methods whose value is the best of a row (ties included); none without values."""
    have = {m: v for m, v in values.items() if v is not None}
    if not have:
        return set()
    target = max(have.values()) if higher else min(have.values())
    return {m for m, v in have.items() if math.isclose(v, target, rel_tol=1e-9, abs_tol=1e-12)}


def style_table(record: dict[str, Any], variant: str, extra: tuple[str, str] | None) -> list[str]:
    """One Markdown table: measures in rows, every method in columns, best of a row bold.
    ``extra``: ``(variant, method)`` shown as a last column, outside the best-of choice."""
    heads = [TITLES[m] for m in METHODS]
    if extra:
        heads.append(f"{TITLES[extra[1]]}, cleaned")
    lines = ["| measure | " + " | ".join(heads) + " |", "|---|" + "---:|" * len(heads)]
    for key, (label, higher) in MEASURES.items():
        values = {m: _value(record, variant, m, key) for m in METHODS}
        best = best_of(values, higher)
        cells = []
        for m in METHODS:
            if m not in record.get(variant, {}):
                cells.append("not run")
            elif m in best:
                cells.append(f"**{fmt(values[m])}**")
            else:
                cells.append(fmt(values[m]))
        if extra:
            cells.append(fmt(_value(record, extra[0], extra[1], key)))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def wins(records: dict[str, dict[str, Any]], method: str = "st") -> list[str]:
    """Per style and measure: is ``method`` (raw) better than every other method's raw
    output (the other SketchPatch variants left out), and by how much."""
    lines = [
        f"| style | measure | {TITLES[method]} | best other method | it wins? |",
        "|---|---|---:|---|---|",
    ]
    for style, record in records.items():
        for key, (label, higher) in MEASURES.items():
            others = [m for m in METHODS if not m.startswith("st")]
            values = {m: _value(record, "raw", m, key) for m in others}
            mine = _value(record, "raw", method, key)
            best = best_of(values, higher)
            if mine is None or not best:
                continue
            other = sorted(best)[0]
            theirs = values[other]
            win = (mine >= theirs) if higher else (mine <= theirs)
            lines.append(
                f"| {style} | {label} | {fmt(mine)} | {TITLES[other]} {fmt(theirs)} | "
                f"{'yes' if win else '**no**'} |"
            )
    return lines


README_MEASURES = ("gt_ssim", "recall_2px", "fragments", "knot_peak", "element_error")
README_METHODS = DEFAULT_METHODS
START, END = "<!-- heldout-table:start -->", "<!-- heldout-table:end -->"


def readme_block(records: dict[str, dict[str, Any]]) -> list[str]:
    """The README's table: a few measures per style, the raw methods (best bold) and ST's
    cleaned output, from the same records as ``summary.md``."""
    heads = [TITLES[m] for m in README_METHODS] + ["SketchPatch (shipped), cleaned"]
    lines = [
        "| style | measure | " + " | ".join(heads) + " |",
        "|---|---|" + "---:|" * len(heads),
    ]
    for style, record in records.items():
        for key in README_MEASURES:
            label, higher = MEASURES[key]
            values = {m: _value(record, "raw", m, key) for m in METHODS}
            best = best_of(values, higher)
            cells = []
            for m in README_METHODS:
                if m not in record.get("raw", {}):
                    cells.append("not run")
                else:
                    cells.append(f"**{fmt(values[m])}**" if m in best else fmt(values[m]))
            cells.append(fmt(_value(record, "cleaned", "st", key)))
            lines.append(f"| {style} | {label.split(' (')[0]} | " + " | ".join(cells) + " |")
    commits = sorted({r["git commit"].split()[0][:7] for r in records.values()})
    lines += [
        "",
        f"Test split, 32 sketches per style, means; records of commit(s) {', '.join(commits)}; "
        "bold: best raw method of the row (computed over every method, including those left "
        "out here: [summary](experiments/quality/heldout/summary.md)).",
    ]
    return lines


def update_readme(readme: Path, block: list[str]) -> bool:
    """Replace the text between the README's table markers; False when it has none."""
    text = readme.read_text()
    if START not in text or END not in text:
        return False
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + START + "\n" + "\n".join(block) + "\n" + END + tail)
    return True


def main(argv: list[str] | None = None) -> None:
    """Write ``summary.md`` from the recorded styles (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--record", default="experiments/quality/heldout")
    p.add_argument("--readme", default=str(ROOT / "README.md"), help="table markers to fill")
    a = p.parse_args(argv)
    root = Path(a.record)
    records = {
        f.parent.name: json.loads(f.read_text()) for f in sorted(root.glob("*/metrics.json"))
    }
    if not records:
        raise SystemExit(f"no <style>/metrics.json under {root}")
    out = ["# Held-out comparison: headline tables", ""]
    out.append(
        "Written by `python -m experiments.quality.heldout.summary` from the records of "
        "`python -m experiments.quality.heldout.run --style STYLE` (one per style). Means over "
        "the sketches of the split; bold = best of the row among the raw methods, computed."
    )
    for style, record in records.items():
        n = len(next(iter(record["raw"].values()))["items"])
        out += ["", f"## `{style}`: {record['split']} split, {n} sketches, raw output", ""]
        out.append(f"Commit `{record['git commit']}`; command `{record['command']}`.")
        out.append("")
        out += style_table(record, "raw", ("cleaned", "st"))
        out += ["", f"### `{style}`: every method after the same clean-up", ""]
        out += style_table(record, "cleaned", None)
        missing = {m: why for m, why in record.get("unavailable", {}).items()}
        if missing:
            out += [""] + [f"- `{m}` not run: {why}" for m, why in missing.items()]
    out += ["", "## Where the shipped ST model wins and loses (raw output)", ""]
    out += wins(records)
    if any("st_recipe_clean" in r.get("raw", {}) for r in records.values()):
        out += ["", f"## Where {TITLES['st_recipe_clean']} wins and loses (raw output)", ""]
        out += wins(records, "st_recipe_clean")
    out += [
        "",
        "Notes: `knot peak` is `evaluation.defects.periodic_error` (1 when errors ignore the "
        "grid); `small pieces` counts ink pieces under 4 stroke widths squared (the truths "
        "have about none except where a style draws separate dots); `element count error` "
        "compares the pieces off the stroke core (beads' caps, barb arms, the two lines of "
        "a double stroke) with the truth's: broken lines raise the count, merged beads lower "
        "it. Whole-image methods are measured on ST's grid of the same sketch.",
    ]
    (root / "summary.md").write_text("\n".join(out) + "\n")
    print(f"wrote {root / 'summary.md'}")
    if update_readme(Path(a.readme), readme_block(records)):
        print(f"updated the table in {a.readme}")


if __name__ == "__main__":
    main()
