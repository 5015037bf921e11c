"""Training step time of the ST GAN in channels-last against NCHW layout, per model size.

    OMP_NUM_THREADS=2 .venv/bin/python -m experiments.speed.bench_train.layouts medium small

Two interleaved rounds of :func:`experiments.speed.bench_train.run.run` (the real Lightning
step, ``loss=full``, batch 64, 8 timed steps after 2) per size, precision and layout, on
synthetic pairs; prints one line per run and the s/step of every round as JSON.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from experiments.speed.bench_train.run import PAPER_MODEL, run, synthetic_pairs

# name -> (ngf, n_blocks, ndf): the sizes of the shipped models
SIZES = {"small": (16, 3, 16), "medium": (32, 6, 32)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="+", choices=list(SIZES))
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    out: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        pairs = synthetic_pairs(Path(tmp) / "pairs.npy", 2048)
        for _ in range(args.rounds):
            for name in args.sizes:
                ngf, n_blocks, ndf = SIZES[name]
                model = {
                    **PAPER_MODEL,
                    "generator": {"ngf": ngf, "n_blocks": n_blocks, "norm": "instance"},
                    "discriminator": {"ndf": ndf, "n_layers": 3, "norm": "instance"},
                }
                for precision in ("bf16-mixed", "32-true"):
                    for channels_last in (True, False):
                        r = run(precision, channels_last, 8, 2, 64, pairs, model)
                        key = f"{name} {precision} channels_last={channels_last}"
                        out.setdefault(key, []).append(r["s_per_step"])
                        print(key, round(r["s_per_step"], 4), flush=True)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
