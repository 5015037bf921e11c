"""One-shot GPU check and measurement: stylization (one patch at a time vs wavefront) and a
training step, fp32 and bf16, at the paper's model size, on the first CUDA device.

    .venv/bin/python -m experiments.speed.bench_gpu.run [--out PATH]   # default: beside it
    .venv/bin/python -m experiments.speed.bench_gpu.run --device cpu --quick   # checks it here

Meant for a short loan of a GPU machine: one run of a few minutes, everything in-process,
every number written to one JSON file (and printed as a table). The goal it reports on:
wavefront batching at least 10x faster than one patch per forward pass. It first checks
that the GPU output equals the CPU output of the same generator (fp32, max abs difference).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from experiments.speed.bench import run as bench
from experiments.speed.bench_stylize import run as bench_stylize
from experiments.speed.bench_train import run as bench_train

from sketchpatch.inference.translator import torch_translator
from sketchpatch.nn import ResnetGenerator

# stylization and training configs: (mode, precision) and (precision, channels_last)
STYLIZE_MODES = [(m, p) for m in ("sequential", "wavefront") for p in ("fp32", "bf16")]
TRAIN_CONFIGS = (("32-true", False), ("bf16-mixed", True))


def gpu_matches_cpu(device: str, ngf: int, n_blocks: int) -> float:
    """Max abs difference of one fp32 batch translated on ``device`` and on the CPU."""
    torch.manual_seed(0)
    generator = ResnetGenerator(1, 1, ngf=ngf, n_blocks=n_blocks)
    batch = np.random.default_rng(0).random((8, 1, 64, 64)).astype(np.float32)
    on_cpu = torch_translator(generator)(batch)
    on_device = torch_translator(generator, device)(batch)
    return float(np.abs(on_cpu - on_device).max())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cuda")
    parser.add_argument("--quick", action="store_true", help="tiny sizes: a script check")
    parser.add_argument("--out", default="experiments/speed/bench_gpu/bench_gpu.json")
    args = parser.parse_args()
    if args.device == "cuda" and not torch.cuda.is_available():
        sys.exit("error: no CUDA device here (use --device cpu --quick to check the script)")
    ngf, blocks = (8, 1) if args.quick else (64, 9)
    sizes = [128] if args.quick else [512, 1024]
    start = time.perf_counter()
    report: dict[str, Any] = {
        "device": torch.cuda.get_device_name(0) if args.device == "cuda" else args.device,
        "torch": torch.__version__,
        "model": {"ngf": ngf, "n_blocks": blocks},
        "max_abs_diff_vs_cpu_fp32": gpu_matches_cpu(args.device, ngf, blocks),
    }
    print(f"{report['device']}: output vs CPU max abs diff {report['max_abs_diff_vs_cpu_fp32']}")
    stylize = bench_stylize.benchmark(
        sizes, repeats=2, isolate=False, ngf=ngf, n_blocks=blocks, modes=STYLIZE_MODES,
        device=args.device,
    )  # fmt: skip
    report["stylize"] = stylize["results"]
    for size in sizes:
        rows = {(r["mode"], r["precision"]): r for r in report["stylize"] if r["size"] == size}
        for precision in ("fp32", "bf16"):
            seq, wave = rows["sequential", precision], rows["wavefront", precision]
            ratio = seq["seconds"] / wave["seconds"]
            report[f"wavefront_speedup_{size}_{precision}"] = ratio
            print(f"{size} px {precision}: wavefront {ratio:.1f}x one patch at a time")
    batch = 8 if args.quick else 64
    train = bench_train.benchmark(
        steps=2 if args.quick else 8,
        batch=batch,
        model=bench.QUICK_MODEL if args.quick else None,
        n_pairs=4 * batch,
        configs=TRAIN_CONFIGS,
        accelerator="gpu" if args.device == "cuda" else "cpu",
    )
    report["train"] = train["results"]
    report["seconds"] = time.perf_counter() - start
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=2))
    print(f"wrote {args.out} ({report['seconds']:.0f} s)")


if __name__ == "__main__":
    main()
