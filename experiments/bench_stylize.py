"""Stylization speed at the paper's model size: one patch at a time vs wavefront, fp32 vs bf16.

    .venv/bin/python experiments/bench_stylize.py [--sizes 512 1024] [--repeats 2]

Each configuration runs in a fresh child process (so its peak memory is its own) on the same
sketches: a built-in sample sketch drawn at ~512 px and a ~1024 px one. Timings exclude
start-up (imports, model build) and are the best of ``--repeats`` runs of the whole quilting.
The reference (the authors' code, one fp32 forward per patch, on this CPU): 512 px, ~90
patches, 38.7 ms/patch; 1024 px, ~272 patches, 36.3 ms/patch (about 12 s of translation).
Writes ``experiments/results/bench_stylize.json`` and prints a markdown table.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import platform
import resource
import time
from pathlib import Path

REFERENCE_MS_PER_PATCH = {512: 38.7, 1024: 36.3}
MODES = [
    ("sequential", "fp32"),
    ("wavefront", "fp32"),
    ("sequential", "bf16"),
    ("wavefront", "bf16"),
]


def sketch_of_size(size: int):
    """A plain test sketch about ``size`` px on its long side (house + flower side by side)."""
    import numpy as np

    from sketchpatch.data.procedural import sample_sketches

    parts = sample_sketches(size=size // 2 if size > 600 else size, stroke_width=6)
    if size <= 600:
        return parts["house"]
    row = [parts["house"], parts["flower"]]
    h = max(p.shape[1] for p in row)
    row = [np.pad(p, ((0, 0), (0, h - p.shape[1]), (0, 0))) for p in row]
    top = np.concatenate(row, axis=2)
    bottom = np.concatenate([parts["cat"], parts["spiral"]], axis=2)
    w = max(top.shape[2], bottom.shape[2])
    top = np.pad(top, ((0, 0), (0, 0), (0, w - top.shape[2])))
    bottom = np.pad(bottom, ((0, 0), (0, 0), (0, w - bottom.shape[2])))
    return np.concatenate([top, bottom], axis=1)


def _child(size: int, mode: str, precision: str, repeats: int, threads: int, queue) -> None:
    import torch

    from sketchpatch.nn import ResnetGenerator
    from sketchpatch.stylization import QuiltSettings, stylize_array, torch_translator

    torch.set_num_threads(threads)
    torch.manual_seed(0)
    sketch = sketch_of_size(size)
    generator = ResnetGenerator(1, 1, ngf=64, n_blocks=9)
    bf16 = precision == "bf16"
    translate = torch_translator(
        generator, autocast_dtype=torch.bfloat16 if bf16 else None, channels_last=bf16
    )
    settings = QuiltSettings(order="bfs", wavefront=mode == "wavefront")
    best, result = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        result = stylize_array(sketch, translate, settings)
        best = min(best, time.perf_counter() - t)
    queue.put(
        {
            "size": size,
            "shape": list(sketch.shape[1:]),
            "mode": mode,
            "precision": precision,
            "patches": result.info.translated,
            "forward_calls": result.info.calls,
            "seconds": best,
            "ms_per_patch": 1000 * best / result.info.translated,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "styled_sum": float(result.styled.sum()),
        }
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--threads", type=int, default=mp.cpu_count())
    parser.add_argument("--out", default="experiments/results/bench_stylize.json")
    args = parser.parse_args()
    ctx = mp.get_context("spawn")
    rows = []
    for size in args.sizes:
        for mode, precision in MODES:
            queue = ctx.Queue()
            proc = ctx.Process(
                target=_child, args=(size, mode, precision, args.repeats, args.threads, queue)
            )
            proc.start()
            row = queue.get()
            proc.join()
            ref = REFERENCE_MS_PER_PATCH.get(size)
            row["speedup_vs_reference"] = ref / row["ms_per_patch"] if ref else None
            rows.append(row)
            print(
                f"{size:5d} px {mode:>10} {precision}: {row['patches']} patches "
                f"{row['seconds']:.2f} s  {row['ms_per_patch']:.1f} ms/patch  "
                f"peak {row['peak_rss_mb']:.0f} MB",
                flush=True,
            )
    import torch

    report = {
        "machine": {
            "cpus": mp.cpu_count(),
            "threads": args.threads,
            "torch": torch.__version__,
            "device": "cpu",
            "processor": platform.processor() or platform.machine(),
        },
        "reference_ms_per_patch": REFERENCE_MS_PER_PATCH,
        "results": rows,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=2))
    print("\n| size | mode | precision | patches | s | ms/patch | x reference | peak MB |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['size']} | {r['mode']} | {r['precision']} | {r['patches']} | "
            f"{r['seconds']:.2f} | {r['ms_per_patch']:.1f} | "
            f"{r['speedup_vs_reference'] or 0:.1f} | {r['peak_rss_mb']:.0f} |"
        )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
