"""Stylization speed at the paper's model size: one patch at a time vs wavefront, fp32 vs bf16.

    .venv/bin/python -m experiments.speed.bench_stylize.run [--sizes 512 1024] [--repeats 2]
        [--modes sequential:fp32 wavefront:bf16:compiled]

Each configuration runs in a fresh child process (so its peak memory is its own) on the same
sketches: a built-in sample sketch drawn at ~512 px and a ~1024 px one. Timings exclude
start-up (imports, model build) and are the best of ``--repeats`` runs of the whole quilting.
The reference (the authors' code, one fp32 forward per patch, on this CPU): 512 px, ~90
patches, 38.7 ms/patch; 1024 px, ~272 patches, 36.3 ms/patch (about 12 s of translation);
whole runs of 5.4 s and 13.6 s. Writes ``bench_stylize.json`` beside this script and prints a
markdown table. :func:`benchmark` is the importable entry point (``experiments/speed/bench``).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import platform
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

REFERENCE_MS_PER_PATCH = {512: 38.7, 1024: 36.3}
# The reference's whole stylization run (s) and its patch count at each size.
REFERENCE_RUN = {512: {"seconds": 5.4, "patches": 90}, 1024: {"seconds": 13.6, "patches": 272}}
# (mode, precision[, compile]): torch.compile'd bf16 is timed after one untimed warm-up run
# that builds its graphs (reported as warmup_s).
MODES = [
    ("sequential", "fp32"),
    ("wavefront", "fp32"),
    ("sequential", "bf16"),
    ("wavefront", "bf16"),
    ("wavefront", "bf16", True),
]
# The paper's generator (the reference implementation's networks).
PAPER_NGF, PAPER_BLOCKS = 64, 9


def sketch_of_size(size: int) -> np.ndarray:
    """A plain test sketch about ``size`` px on its long side (house + flower side by side).

    Returns:
        ``(1, H, W)`` float32 ink in [0, 1], ink = 1.
    """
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


def _reset_peak_rss() -> bool:
    """Reset this process's peak RSS (Linux ``clear_refs`` 5); False where not possible."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def _peak_rss_mb() -> float:
    """Peak resident memory of this process in MB (``VmHWM``, else ``ru_maxrss``)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def measure(
    size: int,
    mode: str,
    precision: str,
    repeats: int,
    threads: int,
    ngf: int = PAPER_NGF,
    n_blocks: int = PAPER_BLOCKS,
    compile: bool = False,
    margins: bool = False,
    device: str = "cpu",
) -> dict[str, Any]:
    """Best-of-``repeats`` wall time of one whole stylization, in this process.

    Args:
        size: nominal sketch size (px), see :func:`sketch_of_size`.
        mode: ``"sequential"`` (one patch per forward) or ``"wavefront"``.
        precision: ``"fp32"`` or ``"bf16"`` (autocast + channels-last).
        repeats: runs of the whole quilting; the fastest counts.
        threads: torch intra-op threads.
        ngf, n_blocks: generator size (random weights: speed does not depend on them).
        compile: ``torch.compile`` the generator (bf16); one untimed run builds the graphs.
        margins: also translate margin patches. Off by default: the reference translates
            the non-empty patches only, and with random weights every patch's output is
            noise that would send margin completion all over the paper.
        device: where the generator runs (``"cuda"`` for a GPU; each translated batch comes
            back to the host, so the wall time includes every transfer and synchronisation).
    """
    import torch

    from sketchpatch.inference.sketch import QuiltSettings
    from sketchpatch.inference.stylizer import Stylizer
    from sketchpatch.inference.translator import torch_translator
    from sketchpatch.nn import ResnetGenerator

    torch.set_num_threads(threads)
    torch.manual_seed(0)
    sketch = sketch_of_size(size)
    generator = ResnetGenerator(1, 1, ngf=ngf, n_blocks=n_blocks)
    bf16 = precision == "bf16"
    # the stray-fragment clean-up is post-processing the reference does not do
    settings = QuiltSettings(
        order="bfs", wavefront=mode == "wavefront", margins=margins, clean_detached=0
    )
    translate = torch_translator(
        generator,
        device,
        autocast_dtype=torch.bfloat16 if bf16 else None,
        channels_last=bf16,
        compile=compile,
        max_batch=settings.max_batch,
    )
    engine = Stylizer(None, {"channels": sketch.shape[0]}, translator=translate)
    reset = _reset_peak_rss()
    warmup = 0.0
    if compile:
        t = time.perf_counter()
        engine.stylize_ink(sketch, settings)
        warmup = time.perf_counter() - t
    times, result = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        result = engine.stylize_ink(sketch, settings)
        times.append(time.perf_counter() - t)
    best = min(times)
    return {
        "size": size,
        "shape": list(sketch.shape[1:]),
        "mode": mode,
        "precision": precision,
        "compile": compile,
        "margins": margins,
        "device": device,
        "levels": result.info.levels,
        "warmup_s": warmup,
        "patches": result.info.translated,
        "forward_calls": result.info.calls,
        "seconds": best,
        "all_seconds": times,
        "ms_per_patch": 1000 * best / result.info.translated,
        "patches_per_s": result.info.translated / best,
        "peak_rss_mb": _peak_rss_mb(),
        "peak_rss_scope": "since model build" if reset else "whole process",
        "styled_sum": float(result.styled.sum()),
    }


def _child(queue: Any, *args: Any) -> None:
    # the measurement's own VmHWM: ru_maxrss would carry the parent's peak across exec
    queue.put(measure(*args))


def benchmark(
    sizes: list[int] | tuple[int, ...] = (512, 1024),
    repeats: int = 2,
    threads: int | None = None,
    isolate: bool = True,
    ngf: int = PAPER_NGF,
    n_blocks: int = PAPER_BLOCKS,
    modes: list[tuple] | None = None,
    verbose: bool = True,
    margins: bool = False,
    device: str = "cpu",
) -> dict[str, Any]:
    """Time every (mode, precision) at every size.

    Args:
        sizes: nominal sketch sizes in px.
        repeats: whole runs per configuration, the fastest counts.
        threads: torch threads (default: all CPUs).
        isolate: one spawned child process per configuration (own peak memory); False runs
            them in this process (faster start, peak memory since the model build).
        ngf, n_blocks: generator size; the paper's by default.
        modes: ``(mode, precision[, compile])`` tuples, default :data:`MODES`.
        verbose: print one line per configuration.
        margins: translate margin patches too (see :func:`measure`).
        device: where the generator runs (see :func:`measure`).

    Returns:
        ``{"reference": {...}, "model": {...}, "threads", "results": [per-config dicts]}``;
        each result has ``speedup_vs_reference`` (reference ms/patch over ours, or None).
    """
    threads = threads or mp.cpu_count()
    ctx = mp.get_context("spawn")
    rows = []
    for size in sizes:
        for mode, precision, *rest in modes or MODES:
            compiled = bool(rest and rest[0])
            args = (
                size, mode, precision, repeats, threads, ngf, n_blocks, compiled, margins, device
            )  # fmt: skip
            if isolate:
                queue = ctx.Queue()
                proc = ctx.Process(target=_child, args=(queue, *args))
                proc.start()
                row = queue.get()
                proc.join()
            else:
                row = measure(*args)
            ref = REFERENCE_MS_PER_PATCH.get(size)
            row["speedup_vs_reference"] = ref / row["ms_per_patch"] if ref else None
            rows.append(row)
            if verbose:
                print(
                    f"{size:5d} px {mode:>10} {precision}{' compiled' if compiled else ''}: "
                    f"{row['patches']} patches "
                    f"{row['seconds']:.2f} s  {row['ms_per_patch']:.1f} ms/patch  "
                    f"peak {row['peak_rss_mb']:.0f} MB",
                    flush=True,
                )
    return {
        "reference": {
            "ms_per_patch": {str(k): v for k, v in REFERENCE_MS_PER_PATCH.items()},
            "run": {str(k): v for k, v in REFERENCE_RUN.items()},
        },
        "model": {"ngf": ngf, "n_blocks": n_blocks},
        "paper_size": (ngf, n_blocks) == (PAPER_NGF, PAPER_BLOCKS),
        "threads": threads,
        "isolated": isolate,
        "margins": margins,
        "results": rows,
    }


def parse_mode(text: str) -> tuple:
    """``"wavefront:bf16:compiled"`` -> ``("wavefront", "bf16", True)`` (see :data:`MODES`)."""
    parts = text.split(":")
    ok = (
        len(parts) in (2, 3)
        and parts[0] in ("sequential", "wavefront")
        and parts[1] in ("fp32", "bf16")
        and parts[2:] in ([], ["compiled"])
    )
    if not ok:
        raise argparse.ArgumentTypeError(f"bad mode {text!r}: MODE:PRECISION[:compiled]")
    return (parts[0], parts[1], len(parts) == 3)


def main() -> None:
    """CLI: see the module docstring."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--threads", type=int, default=mp.cpu_count())
    parser.add_argument(
        "--modes",
        nargs="+",
        type=parse_mode,
        default=None,
        help="MODE:PRECISION[:compiled], e.g. sequential:fp32 wavefront:bf16:compiled "
        "(default: all of MODES)",
    )
    parser.add_argument("--out", default="experiments/speed/bench_stylize/bench_stylize.json")
    args = parser.parse_args()
    modes = args.modes or None
    bench = benchmark(args.sizes, args.repeats, args.threads, modes=modes)
    rows = bench["results"]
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
            f"| {r['size']} | {r['mode']} | "
            f"{r['precision']}{' compiled' if r['compile'] else ''} | {r['patches']} | "
            f"{r['seconds']:.2f} | {r['ms_per_patch']:.1f} | "
            f"{r['speedup_vs_reference'] or 0:.1f} | {r['peak_rss_mb']:.0f} |"
        )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
