"""Patch mining at the paper's settings: count, time and peak memory for a 1000 px exemplar.

    .venv/bin/python -m experiments.speed.mining_scale.run [--size 1000] [--style hatched]

Mines a built-in paired exemplar of ``--size`` px (rotation every 8 degrees, a patch every
8 px, 64 px patches, plain ink fraction in [0.1, 0.9]) and prints one JSON line with the
patch count, the wall time, the size of the uint8 stack and the process's peak resident
memory. Writes ``experiments/speed/mining_scale/mining_scale.json``.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

from sketchpatch.data.mining import MiningConfig, mine_exemplars
from sketchpatch.data.procedural import paired_exemplar


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1000)
    parser.add_argument("--style", default="hatched")
    parser.add_argument("--out", default="experiments/speed/mining_scale/mining_scale.json")
    args = parser.parse_args()
    styled, plain = paired_exemplar(args.style, size=args.size, stroke_width=6, seed=0)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = time.perf_counter()
    patches = mine_exemplars([[styled, plain]], MiningConfig())
    seconds = time.perf_counter() - start
    report = {
        "exemplar_px": args.size,
        "style": args.style,
        "settings": "rotation 8 deg, stride 8 px, patch 64 px, plain ink in [0.1, 0.9]",
        "patches": int(len(patches)),
        "seconds": round(seconds, 1),
        "stack_mb": round(patches.nbytes / 2**20, 1),
        "peak_rss_mb_before": round(before, 1),
        "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
    }
    Path(args.out).write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report))


if __name__ == "__main__":
    main()
