"""The reach gate's window maximum: ``F.max_pool2d`` against ``nn.generators.running_max``.

    .venv/bin/python -m experiments.speed.reach_gate.run [--threads 1 2] [--reach 8 11]

The gate takes the maximum of the sketch's ink over a ``2 reach + 1`` px square around every
pixel. Timed side by side in one process on a demo training batch (32 one-channel 64 px
patches) and on an inference wavefront batch (256 patches): a max-pool with that window (what
the gate ran first), and the separable pairwise maxima of shifted slices it runs now. Prints
a Markdown table (milliseconds per call, median of 7 rounds of 10 calls, after 3 untimed);
``--out`` writes the rows and the machine as JSON. Run it alone on the machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import torch
import torch.nn.functional as F
from experiments.common import git_commit, machine_facts, markdown_table

from sketchpatch.nn.generators import running_max

BATCHES = {"demo training batch": 32, "inference wavefront": 256}


def ms_per_call(fn: Callable[[], torch.Tensor], rounds: int = 7, calls: int = 10) -> float:
    """Median over ``rounds`` of the mean milliseconds of ``calls`` calls of ``fn``."""
    for _ in range(3):
        fn()
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - start) / calls * 1e3)
    return statistics.median(times)


def time_gate(batch: int, reach: int, side: int = 64) -> dict[str, float]:
    """ms per call of both window maxima on ``batch`` sparse one-channel ``side`` px inks."""
    ink = torch.rand(batch, 1, side, side, generator=torch.Generator().manual_seed(0)) > 0.9
    ink = ink.float()
    width = 2 * reach + 1

    def pooled() -> torch.Tensor:
        return F.max_pool2d(ink, width, stride=1, padding=reach)

    def shifted() -> torch.Tensor:
        return running_max(running_max(ink, reach, dim=2), reach, dim=3)

    if not torch.equal(pooled(), shifted()):
        raise AssertionError("the two window maxima differ")
    return {"max_pool2d_ms": ms_per_call(pooled), "running_max_ms": ms_per_call(shifted)}


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, nargs="+", default=[1, torch.get_num_threads()])
    p.add_argument("--reach", type=int, nargs="+", default=[8, 11])
    p.add_argument("--out", type=Path, default=None)
    a = p.parse_args(argv)
    rows = []
    for threads in a.threads:
        torch.set_num_threads(threads)
        for label, batch in BATCHES.items():
            for reach in a.reach:
                t = time_gate(batch, reach)
                rows.append({"threads": threads, "batch": label, "n": batch, "reach": reach, **t})
    table = [
        [
            str(r["threads"]),
            f"{r['batch']} ({r['n']} x 64 px)",
            str(r["reach"]),
            f"{r['max_pool2d_ms']:.2f}",
            f"{r['running_max_ms']:.2f}",
            f"{r['max_pool2d_ms'] / r['running_max_ms']:.0f}x",
        ]
        for r in rows
    ]
    head = ["threads", "batch", "reach px", "max_pool2d ms", "running_max ms", "speed-up"]
    print(markdown_table(head, table))
    if a.out:
        record = {"machine": machine_facts(), "commit": git_commit(), "rows": rows}
        a.out.write_text(json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    main()
