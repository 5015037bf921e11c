"""What the context ring costs: one 1024 px sketch stylized with ``grid.context`` 0, 8, 16.

    .venv/bin/python -m experiments.speed.context.run [--styles double beads]
        [--backends onnx eager] [--threads 2] [--out experiments/speed/context/results.json]

Each shipped model, each backend (ONNX float32, eager torch float32) and each context run
side by side in one process on ``experiments.speed.bench_stylize.run.sketch_of_size(1024)``:
one untimed call (ONNX session and buffers warm), then the best and median of 3 timed
``Stylizer.stylize_ink`` calls (quilting, seams and clean-up included). A window with a ring
of ``m`` px has ``((64 + 2m) / 64)^2`` times the pixels: 1.56x at 8 px, 2.25x at 16 px.
Prints a Markdown table; ``--out`` writes the rows and the machine. Run it alone.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import torch
from experiments.common import git_commit, machine_facts, markdown_table
from experiments.speed.bench_stylize.run import sketch_of_size

from sketchpatch.api import Stylizer

CONTEXTS = (0, 8, 16)


def time_calls(model: Stylizer, ink, context: int, repeats: int = 3) -> dict:
    """``{"best_s", "median_s", "patches"}`` of ``repeats`` timed calls after one untimed."""
    settings = model.settings(context=context)
    result = model.stylize_ink(ink, settings)
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        model.stylize_ink(ink, settings)
        seconds.append(time.perf_counter() - start)
    return {
        "best_s": min(seconds),
        "median_s": statistics.median(seconds),
        "patches": result.info.translated,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--styles", nargs="+", default=["double", "beads"])
    p.add_argument("--backends", nargs="+", default=["onnx", "eager"])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    torch.set_num_threads(a.threads)
    ink = sketch_of_size(1024)
    rows = []
    for style in a.styles:
        for backend in a.backends:
            model = Stylizer.from_pretrained(style, backend=backend, precision="32")
            base = None
            for context in CONTEXTS:
                r = {"style": style, "backend": backend, "context": context}
                r.update(time_calls(model, ink, context))
                base = base or r["best_s"]
                r["vs_no_context"] = r["best_s"] / base
                rows.append(r)
                print(r, flush=True)
    headers = ["style", "backend", "context (px)", "patches", "best (s)", "median (s)", "x"]
    table = markdown_table(
        headers,
        [
            [r["style"], r["backend"], str(r["context"]), str(r["patches"]),
             f"{r['best_s']:.2f}", f"{r['median_s']:.2f}", f"{r['vs_no_context']:.2f}"]
            for r in rows
        ],
    )  # fmt: skip
    print(f"{ink.shape[2]} x {ink.shape[1]} px sketch, {a.threads} thread(s)\n\n{table}")
    if a.out:
        a.out.write_text(
            json.dumps({"machine": machine_facts(), **git_commit(), "rows": rows}, indent=2)
        )


if __name__ == "__main__":
    main()
