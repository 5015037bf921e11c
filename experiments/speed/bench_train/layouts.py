"""Training step time of the ST GAN in channels-last against NCHW layout, per model size.

    OMP_NUM_THREADS=2 .venv/bin/python -m experiments.speed.bench_train.layouts medium small

Per size, :func:`experiments.speed.bench_train.run.benchmark` (the real Lightning step,
``loss=full``, batch 64, 8 timed steps after 2, interleaved rounds) over both precisions and
both layouts, on synthetic pairs; prints one line per run and every round's s/step as JSON.
"""

from __future__ import annotations

import argparse
import json

from experiments.speed.bench_train.run import PAPER_MODEL, benchmark

# name -> (ngf, n_blocks, ndf): the sizes of the shipped models
SIZES = {"small": (16, 3, 16), "medium": (32, 6, 32)}
CONFIGS = tuple((p, cl) for p in ("bf16-mixed", "32-true") for cl in (True, False))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="+", choices=list(SIZES))
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    out: dict[str, list[float]] = {}
    for name in args.sizes:
        ngf, n_blocks, ndf = SIZES[name]
        model = {
            **PAPER_MODEL,
            "generator": {"ngf": ngf, "n_blocks": n_blocks, "norm": "instance"},
            "discriminator": {"ndf": ndf, "n_layers": 3, "norm": "instance"},
        }
        bench = benchmark(8, 2, 64, model, n_pairs=2048, configs=CONFIGS, rounds=args.rounds)
        for r in bench["results"]:
            key = f"{name} {r['precision']} channels_last={r['channels_last']}"
            out[key] = r["round_s_per_step"]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
