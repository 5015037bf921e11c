"""``make bench``: training and stylization speed, one JSON and one Markdown report.

    .venv/bin/python -m experiments.speed.bench.run [--quick] [--out-dir DIR]

Runs :func:`bench_train.benchmark` (the ST GAN training step, fp32 / bf16 autocast x contiguous
/ channels-last, paper-sized networks, batch 64) and :func:`bench_stylize.benchmark` (one whole
sketch at ~512 and ~1024 px, one patch per forward vs wavefront batches, fp32 vs bf16, one
child process per configuration) after measuring this machine's peak GFLOP/s
(``experiments.speed.peak.run``), and writes ``bench.json`` and ``bench.md`` with the machine's
facts next to the numbers, each row's GFLOP/s and fraction of the peak, and the reference's
(the authors' code on this CPU: 7.29 s/step, 8.8 patches/s; 5.4 s for 90 patches at 512 px,
13.6 s for 272 at 1024 px).

The full run takes tens of minutes and wants a quiet machine (other jobs skew every number).
``--quick`` runs tiny networks on tiny sketches for a few steps in-process on one thread
(seconds: a check that the pipeline works, not a measurement) and writes to
``outputs/bench_quick`` unless ``--out-dir`` is given. Every run also updates this machine's
row of ``machines.md`` in the output folder.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import torch
from experiments.common import HERE, fmt, machine_facts
from experiments.speed.bench_stylize import run as bench_stylize
from experiments.speed.bench_train import run as bench_train
from experiments.speed.peak import run as peak

OUT_DIR = HERE / "speed" / "bench"

# --quick: networks, sizes and step counts that finish in seconds on two cores.
QUICK_MODEL = {
    "generator": {"ngf": 8, "n_blocks": 1, "norm": "instance"},
    "discriminator": {"ndf": 8, "n_layers": 2, "norm": "instance"},
    "loss": {"w_recon": 1.0, "w_disc": 1.0, "w_blur": 1.0},
    "optim": {"lr": 2e-4, "beta1": 0.5, "beta2": 0.999},
    "schedule": {"n_constant": 100, "n_decay": 100},
}
# --quick times both layouts of both precisions, eager only: a compiled training step takes
# Inductor over a minute to build on a cold cache (tests/test_train.py traces one with a
# cheaper backend), longer still in bf16 on CPUs without native bf16
QUICK_TRAIN_CONFIGS = [c for c in bench_train.CONFIGS if len(c) < 3 or not c[2]]  # uncompiled
QUICK = {
    "train": {
        "steps": 2,
        "warmup": 1,
        "batch": 8,
        "n_pairs": 64,
        "model": QUICK_MODEL,
        "configs": QUICK_TRAIN_CONFIGS,
    },
    # eager modes only (tests/test_translator.py checks the compiled translator)
    "stylize": {
        "sizes": [128, 160],
        "repeats": 1,
        "ngf": 8,
        "n_blocks": 1,
        "isolate": False,
        "modes": [m for m in bench_stylize.MODES if len(m) == 2],
    },
    "peak": {"seconds": 0.2, "runs": 1, "matmul_size": 256, "conv_size": 8, "conv_batch": 4},
}
FULL = {
    "train": {"steps": 5, "warmup": 2, "batch": 64, "n_pairs": 4096, "model": None, "rounds": 2},
    "stylize": {"sizes": [512, 1024], "repeats": 3, "ngf": 64, "n_blocks": 9, "isolate": True},
    "peak": {"seconds": 3.0, "runs": 1},
}


def markdown(report: dict[str, Any]) -> str:
    """The report as Markdown: machine facts, a training table and a stylization table."""
    m, train, sty = report["machine"], report["train"], report["stylize"]
    lines = ["# Benchmark", ""]
    if report["quick"]:
        lines += [
            "**--quick**: tiny networks and sketches, a pipeline check; the numbers are not",
            "comparable with the reference.",
            "",
        ]
    lines += [
        "| machine | |",
        "|---|---|",
        f"| CPU | {m['cpu_model']} ({', '.join(m['cpu_flags']) or 'no bf16 flags'}) |",
        f"| CPUs | {m['cpu_count']} ({m['cpus_usable']} usable) |",
        f"| torch | {m['torch']}, {m['torch_threads']} threads, device {m['device']} |",
        f"| load average at start | {', '.join(f'{x:.2f}' for x in m['load_average'] or [])} |",
        f"| date | {m['date']} |",
        f"| git commit | {m['commit']}{' (uncommitted changes)' if m['dirty'] else ''} |",
        f"| wall time | {report['seconds']:.0f} s |",
        "",
    ]
    g, d = train["model"]["generator"], train["model"]["discriminator"]
    ref = train["reference"]
    lines += [
        f"## Training (ST GAN step: G then D, loss=full; ResNet ngf {g['ngf']} x "
        f"{g['n_blocks']} blocks, PatchGAN ndf {d['ndf']}, batch {train['results'][0]['batch']})",
        "",
        "| layers | precision | channels_last | compile | s/step | per round | patches/s "
        "| x reference | GFLOP/s | of peak |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| reference (authors' code, batch {ref['batch']}) | - | - | - | "
        f"{ref['s_per_step']:.2f} | - | {ref['patches_per_s']:.1f} | 1.00 | - | - |",
    ]
    for r in train["results"]:
        layers = "stock" if r.get("stock_layers") else "ours"
        lines.append(
            f"| {layers} | {r['precision']} | {r['channels_last']} | {r.get('compile', False)} | "
            f"{r['s_per_step']:.3f} | "
            f"{', '.join(f'{v:.2f}' for v in r.get('round_s_per_step', [r['s_per_step']]))} | "
            f"{r['patches_per_s']:.1f} | {r['speedup_vs_reference']:.2f} | "
            f"{fmt(r.get('gflops'), 0)} | {_pct(r.get('fraction_of_peak'))} |"
        )
    ms_ref, run_ref = sty["reference"]["ms_per_patch"], sty["reference"]["run"]
    lines += [
        "",
        f"## Stylization (ResNet ngf {sty['model']['ngf']} x {sty['model']['n_blocks']} "
        f"blocks, BFS order, {sty['threads']} threads, best of the repeats)",
        "",
        "| size | mode | precision | patches | wavefronts | wall s | all runs s | patches/s "
        "| ms/patch | x reference | x one-at-a-time fp32 | GFLOP/s | of peak | peak MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    sizes = sorted({r["size"] for r in sty["results"]} | {int(k) for k in run_ref})
    for size in sizes:
        if str(size) in run_ref:
            rr = run_ref[str(size)]
            lines.append(
                f"| {size} | reference (one fp32 forward per patch) | fp32 | {rr['patches']} "
                f"| - | "
                f"{rr['seconds']:.1f} | - | {rr['patches'] / rr['seconds']:.1f} | "
                f"{ms_ref[str(size)]:.1f} (translation only) | 1.00 | - | - | - | - |"
            )
        for r in (r for r in sty["results"] if r["size"] == size):
            precision = r["precision"]
            if r.get("compile"):
                precision += f" compiled (+{r['warmup_s']:.0f} s warm-up)"
            lines.append(
                f"| {size} ({r['shape'][0]}x{r['shape'][1]}) | {r['mode']} | {precision} | "
                f"{r['patches']} | {r.get('levels', '-')} | {r['seconds']:.2f} | "
                f"{', '.join(f'{v:.2f}' for v in r.get('all_seconds', [r['seconds']]))} | "
                f"{r['patches_per_s']:.1f} | "
                f"{r['ms_per_patch']:.1f} | {fmt(r['speedup_vs_reference'], 2)} | "
                f"{fmt(r.get('speedup_vs_sequential_fp32'), 2)} | {fmt(r.get('gflops'), 0)} | "
                f"{_pct(r.get('fraction_of_peak'))} | {r['peak_rss_mb']:.0f} |"
            )
    lines += [
        "",
        "x reference: the reference's s/step (training) or ms/patch (stylization) over ours;",
        "layers: stock = the same networks built from stock PyTorch layers (nn.InstanceNorm2d,",
        "NCHW output convolution), ours = sketchpatch's (group-norm kernel, channels-last output",
        "convolution); training s/step: the lowest per-round median of the timed steps",
        "(rounds interleave the configs; all per-round medians and step times are in bench.json);",
        f"peak MB: {sty['results'][0]['peak_rss_scope']} (resident set high-water mark);",
        "stylization translates the non-empty patches (margin completion "
        f"{'on' if sty.get('margins') else 'off'}, as the reference); compiled: torch.compile'd",
        "generator, timed after one untimed run that builds its graphs (the warm-up).",
        "GFLOP/s: matmul + conv FLOPs of the work done (2 per multiply-add; training: one",
        "step counted directly; stylization: the generator's FLOPs per 64 px patch x patches,",
        "over the whole run's wall time) per second; of peak: over the conv peak of the same",
        "precision measured in this run (below); x one-at-a-time fp32: this run's sequential",
        "fp32 time at that size over the row's.",
        "",
    ]
    if "peaks" in report:
        lines += peak.peaks_markdown(report["peaks"])
    return "\n".join(lines)


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f}%"


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """CLI: see the module docstring. Returns the report that was written."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes, a few steps")
    parser.add_argument("--out-dir", default=None, help="default experiments/speed/bench")
    parser.add_argument("--train-steps", type=int, default=None, help="timed training steps")
    parser.add_argument("--sizes", type=int, nargs="+", default=None, help="sketch sizes, px")
    parser.add_argument("--repeats", type=int, default=None, help="stylization repeats")
    parser.add_argument(
        "--threads", type=int, default=None, help="torch threads (default: all; 1 if --quick)"
    )
    args = parser.parse_args(argv)
    plan = json.loads(json.dumps(QUICK if args.quick else FULL))  # a deep copy
    if args.train_steps:
        plan["train"]["steps"] = args.train_steps
    if args.sizes:
        plan["stylize"]["sizes"] = args.sizes
    if args.repeats:
        plan["stylize"]["repeats"] = args.repeats
    # one thread for --quick: tiny ops on a shared machine suffer most from busy cores
    threads = args.threads or (1 if args.quick else None)
    if threads:
        torch.set_num_threads(threads)
    out_dir = Path(args.out_dir or ("outputs/bench_quick" if args.quick else OUT_DIR))
    start = time.perf_counter()
    machine = machine_facts()
    print("peak GFLOP/s", flush=True)
    peaks = peak.measure(plan["peak"])
    print("training benchmark", flush=True)
    train = bench_train.benchmark(**plan["train"])
    print("stylization benchmark", flush=True)
    stylize = bench_stylize.benchmark(threads=torch.get_num_threads(), **plan["stylize"])
    report = {
        "quick": args.quick,
        "seconds": time.perf_counter() - start,
        "machine": machine,
        "settings": plan,
        "train": train,
        "stylize": stylize,
    }
    peak.annotate(report, peaks)  # FLOP rates and fractions of the peak for every row
    report["seconds"] = time.perf_counter() - start
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "bench.json").write_text(json.dumps(report, indent=2))
    (out_dir / "bench.md").write_text(markdown(report))
    args_text = " ".join(argv if argv is not None else sys.argv[1:])
    command = "python -m experiments.speed.bench.run " + args_text
    # the one table of every machine measured lives with the peak experiment
    machines_dir = out_dir if args.quick or args.out_dir else peak.HERE
    peak.update_machines(machines_dir, peak.machine_row(report, command.strip()))
    print(f"wrote {out_dir / 'bench.json'}, {out_dir / 'bench.md'} and machines.md")
    return report


if __name__ == "__main__":
    main()
