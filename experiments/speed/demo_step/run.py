"""The `make demo` training step on this CPU: time per layout, compile and thread setting,
against this CPU's fp32 convolution peak, and where an eager step spends its time.

    .venv/bin/python -m experiments.speed.demo_step.run [--steps 8] [--rounds 2] [--no-compile]

The demo's networks (``net=demo``: ngf 16 x 3 blocks with the reach gate at 8 px, ndf 16,
``loss=full``), batch 32, on synthetic pairs (:func:`experiments.speed.bench_train.run.
benchmark`: the real Lightning step, interleaved rounds, the lowest round median counts), in
fp32 (what ``precision=auto`` trains in on a CPU without native bf16): NCHW, channels-last,
and both compiled. Each row's GFLOP/s (FLOPs counted around the real step) and its fraction
of the conv peak measured in the same run (``sketchpatch.runtime.perf.measure_peak("conv")``,
all threads). Then one eager NCHW run under
``torch.profiler``: the operators by self CPU time. Writes ``results.json`` beside this file
(``--out`` elsewhere) and prints Markdown tables; run it alone on the machine.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path
from typing import Any

import torch
from experiments.common import git_commit, machine_facts, markdown_table
from experiments.speed.bench_train import run as bench_train
from experiments.speed.peak import run as peak

from sketchpatch.runtime import perf

HERE = Path(__file__).resolve().parent
BATCH = 32  # conf/experiment/demo.yaml
DEMO_MODEL = {
    **bench_train.PAPER_MODEL,
    # conf/net/demo.yaml; reach: what net.generator.reach=auto measures on the demo's double
    "generator": {"ngf": 16, "n_blocks": 3, "norm": "instance", "reach": 8},
    "discriminator": {"ndf": 16, "n_layers": 3, "norm": "instance"},
}
EAGER = (("32-true", False), ("32-true", True))
COMPILED = (("32-true", False, True), ("32-true", True, True))


def profile_step(steps: int, top: int = 15) -> dict[str, list[dict[str, Any]]]:
    """Operators of ``steps`` eager NCHW demo batches by self CPU time (after 2 untimed):
    ``{"ops": by operator, "convs": convolutions by input shape, with their GFLOP/s}``."""
    from torch.profiler import ProfilerActivity, profile

    with tempfile.TemporaryDirectory(prefix="demo_step_") as tmp:
        pairs = bench_train.synthetic_pairs(Path(tmp) / "pairs.npy", 4 * BATCH)
        bench_train.run("32-true", False, 2, 0, BATCH, pairs, DEMO_MODEL)  # warm
        with profile(activities=[ProfilerActivity.CPU], record_shapes=True) as prof:
            bench_train.run("32-true", False, steps, 0, BATCH, pairs, DEMO_MODEL)
    events = sorted(prof.key_averages(), key=lambda e: e.self_cpu_time_total, reverse=True)
    total = sum(e.self_cpu_time_total for e in events) or 1.0
    ops = [
        {
            "op": e.key,
            "calls": e.count,
            "self_ms_per_step": e.self_cpu_time_total / 1e3 / steps,
            "share": e.self_cpu_time_total / total,
        }
        for e in events[:top]
    ]
    kinds = ("aten::mkldnn_convolution", "aten::convolution_backward")
    shaped = [e for e in prof.key_averages(group_by_input_shape=True) if e.key in kinds]
    shaped.sort(key=lambda e: e.self_cpu_time_total, reverse=True)
    convs = []
    for e in shaped[:top]:
        weight = e.input_shapes[1] if e.key == kinds[0] else e.input_shapes[2]
        out = e.input_shapes[0] if e.key == kinds[1] else None
        flops = None
        if out:  # backward: grad_output (N, O, H, W) x weight (O, I, kh, kw), ~2x the forward
            n, o, h, w = out
            flops = 2 * 2 * n * o * h * w * weight[1] * weight[2] * weight[3]
        ms = e.self_cpu_time_total / 1e3 / steps
        convs.append(
            {
                "op": e.key,
                "input_shapes": [list(x) for x in e.input_shapes[:3]],
                "calls_per_step": e.count / steps,
                "self_ms_per_step": ms,
                "share": e.self_cpu_time_total / total,
                "gflops": None if flops is None or ms == 0 else flops * e.count / steps / ms / 1e6,
            }
        )
    return {"ops": ops, "convs": convs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--threads", type=int, nargs="+", default=None, help="default: all")
    parser.add_argument("--no-compile", action="store_true")
    parser.add_argument("--out", type=Path, default=HERE / "results.json")
    args = parser.parse_args()
    machine = machine_facts()
    conv_peak = perf.measure_peak("conv", seconds=3.0)["gflops"]
    flops = peak.train_step_flops(DEMO_MODEL, BATCH)
    configs = EAGER if args.no_compile else EAGER + COMPILED
    rows = []
    for threads in args.threads or [torch.get_num_threads()]:
        torch.set_num_threads(threads)
        bench = bench_train.benchmark(
            args.steps, 2, BATCH, DEMO_MODEL, n_pairs=1024, configs=configs, rounds=args.rounds
        )
        for r in bench["results"]:
            rate = perf.gflops(flops, r["s_per_step"])
            rows.append(
                {
                    "threads": threads,
                    "channels_last": r["channels_last"],
                    "compile": r["compile"],
                    "s_per_step": r["s_per_step"],
                    "round_s_per_step": r["round_s_per_step"],
                    "warmup_s": r["warmup_s"],
                    "gflops": rate,
                    "fraction_of_conv_peak": perf.fraction_of_peak(rate, conv_peak),
                    "batches_in_5_min": int(300 / r["s_per_step"]),
                }
            )
    torch.set_num_threads(machine["torch_threads"])
    profiled = profile_step(max(2, args.steps // 2))
    record = {
        "machine": machine,
        "commit": git_commit(),
        "batch": BATCH,
        "model": DEMO_MODEL,
        "flops_per_step": flops,
        "conv_peak_gflops": conv_peak,
        "rows": rows,
        "profile": profiled,
    }
    args.out.write_text(json.dumps(record, indent=1))
    print(f"{machine['cpu_model']}: conv fp32 peak {conv_peak:.1f} GFLOP/s, "
          f"{flops / 1e9:.1f} GFLOP per batch")  # fmt: skip
    print(
        markdown_table(
            ["threads", "layout", "compiled", "s/batch", "GFLOP/s", "of peak", "batches/5 min"],
            [
                [
                    str(r["threads"]),
                    "channels-last" if r["channels_last"] else "NCHW",
                    str(r["compile"]),
                    f"{r['s_per_step']:.3f}",
                    f"{r['gflops']:.1f}",
                    f"{100 * r['fraction_of_conv_peak']:.0f} %",
                    str(r["batches_in_5_min"]),
                ]
                for r in rows
            ],
        )
    )
    print(
        markdown_table(
            ["operator", "calls", "self ms / batch", "share"],
            [
                [o["op"], str(o["calls"]), f"{o['self_ms_per_step']:.1f}", f"{o['share']:.1%}"]
                for o in profiled["ops"]
            ],
        )
    )
    print(
        markdown_table(
            ["convolution", "shapes (input, weight / grad out, input, weight)", "ms / batch",
             "share", "GFLOP/s"],
            [
                [
                    c["op"].removeprefix("aten::"),
                    " ".join("x".join(map(str, s)) for s in c["input_shapes"] if s),
                    f"{c['self_ms_per_step']:.1f}",
                    f"{c['share']:.1%}",
                    "-" if c["gflops"] is None else f"{c['gflops']:.1f}",
                ]
                for c in profiled["convs"]
            ],
        )
    )  # fmt: skip


if __name__ == "__main__":
    main()
