"""Validation scores of the clean-raw-output variants (paper snap, reach gate), raw output.

    python -m experiments.quality.clean_raw.table

Reads every ``*.json`` beside this file (records of ``experiments.quality.learning_curve.run
--split validation --raw``, one per style and variant) and writes ``results.md``: one row per
style, variant and budget, the measures that the fixes aim at (GT SSIM, fragments, small
pieces, ink recall and precision at 2 px, the knot peak, style distance), the best of each
style and budget in bold (computed). Trains and scores nothing (a ``make figures`` step).
"""

from __future__ import annotations

import json
from pathlib import Path

from experiments.common import command_line, fmt

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.clean_raw.table"
# (measure, title, higher is better)
COLUMNS = (
    ("gt_ssim", "GT SSIM", True),
    ("fragments", "fragments per sketch", False),
    ("fragment_largest_w2", "largest fragment (w²)", False),
    ("small_pieces", "small pieces per sketch", False),
    ("recall_2px", "ink recall @ 2 px", True),
    ("precision_2px", "ink precision @ 2 px", True),
    ("knot_peak", "knot peak", False),
    ("style_distance", "style distance", False),
)


def rows(folder: Path = HERE) -> list[dict]:
    """Every recorded row of the runs beside this file, with its file's name."""
    out = []
    for path in sorted(folder.glob("*.json")):
        for row in json.loads(path.read_text())["rows"]:
            out.append({**row, "record": path.name})
    return out


def table(records: list[dict]) -> str:
    """The markdown table of ``records``, best per style and budget in bold."""
    head = "| style | variant | batches | CPU min | " + " | ".join(c[1] for c in COLUMNS) + " |"
    lines = [head, "|---|---|---:|---:|" + "---:|" * len(COLUMNS)]
    for r in sorted(records, key=lambda r: (r["style"], r["batches"], r.get("variant", ""))):
        group = [o for o in records if (o["style"], o["batches"]) == (r["style"], r["batches"])]
        cells = []
        for name, _, higher in COLUMNS:
            values = [o["mean"][name] for o in group]
            best = max(values) if higher else min(values)
            text = fmt(r["mean"][name], 3)
            cells.append(f"**{text}**" if len(group) > 1 and r["mean"][name] == best else text)
        variant = r.get("variant") or "baseline"
        cpu = r["cpu_s"] / 60
        first = f"| {r['style']} | {variant} | {r['batches']} | {cpu:.1f} | "
        lines.append(first + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Write ``results.md`` from the records beside this file."""
    records = rows()
    command = command_line(MODULE, argv)
    note = (
        f"Written by `{command}` from the records beside it (validation split, raw output: "
        "clean-up off). Bold: the best of the style and budget.\n\n"
    )
    (HERE / "results.md").write_text(note + table(records))
    print(table(records))


if __name__ == "__main__":
    main()
