"""Benchmarks against the machine's limit: peaks, FLOPs of the benchmarked work, machines table.

    .venv/bin/python -m experiments.speed.peak.run [--runs 3] [--seconds 3] [--threads 2]
        [--recorded experiments/speed/bench/bench.json] [--out-dir experiments/speed/peak]

Measures this machine's achievable GFLOP/s
(:func:`sketchpatch.runtime.perf.measure_peaks`: fp32 and,
where native, bf16, a square GEMM and the generator's residual-block 3x3 convolution),
``--runs`` times, and keeps the best run as the peak (every run is in the JSON: the spread).
With ``--recorded`` it also gives a benchmark report written earlier by
``experiments.speed.bench.run`` its FLOP rates and fractions of the peak (FLOPs counted now for
the report's networks) and writes ``peak.json``; every run updates this machine's row of
``machines.md`` (and ``machines.json``).

``experiments.speed.bench.run`` uses the same functions: :func:`measure`, :func:`annotate`,
:func:`update_machines`. FLOPs are matmul + convolution FLOPs at 2 per multiply-add
(``torch.utils.flop_counter``); a row's GFLOP/s is the FLOPs of the work it did over its
measured wall time (for stylization that wall time includes quilting, so the figure is a
lower bound of the generator's own rate), its fraction is of the conv peak of its precision.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import torch
from experiments.speed.bench_train import run as bench_train

from sketchpatch.runtime import perf

PATCH = 64  # the generator's patch side (the paper's 64x64 one-channel patches)
HERE = Path(__file__).resolve().parent
MACHINES_BEGIN, MACHINES_END = "<!-- machines:begin -->", "<!-- machines:end -->"
MACHINES_HEADER = """# Machines the benchmarks ran on

One row per machine (CPU model, ISA class, torch threads, device), updated by every
`python -m experiments.speed.bench.run` or `python -m experiments.speed.peak.run` run on
it (data: `machines.json`). Peaks:
best GFLOP/s of `sketchpatch.runtime.perf.measure_peak` (GEMM 2048^3; 3x3 conv 256->256 channels at
16x16, batch 64, channels-last for bf16), `-` where bf16 is not native; each cell: the
wall-clock figure (in brackets: from CPU time, the idle-machine estimate), `*` marking the one
the fractions divide by. Headline numbers: patches/s and, in brackets, the fraction of the conv
peak of the same precision.
"""


# -- peaks ------------------------------------------------------------------------------------
def measure(settings: dict[str, Any], threads: int | None = None) -> dict[str, Any]:
    """``settings["runs"]`` passes of :func:`sketchpatch.runtime.perf.measure_peaks`; the best
    run counts.

    Returns:
        ``{"runs": [per-run {name: result}], "gflops": {name: best or None},
        "spread": {name: [every run's best]}, "gflops_cpu" and "spread_cpu" (the same from
        CPU time: the idle-machine estimate, see :func:`sketchpatch.runtime.perf.measure_peak`),
        "reason": {name: why None}, "threads", "settings"}``.
    """
    settings = dict(settings)
    n_runs = int(settings.pop("runs", 1))
    runs = [perf.measure_peaks(threads=threads, **settings) for _ in range(n_runs)]
    best, spread, best_cpu, spread_cpu, reason = {}, {}, {}, {}, {}
    for name in runs[0]:
        spread[name] = [r[name]["gflops"] for r in runs]
        best[name] = None if None in spread[name] else max(spread[name])
        spread_cpu[name] = [r[name]["gflops_cpu"] for r in runs]
        best_cpu[name] = None if None in spread_cpu[name] else max(spread_cpu[name])
        reason[name] = runs[0][name]["reason"]
    return {
        "runs": runs,
        "gflops": best,
        "spread": spread,
        "gflops_cpu": best_cpu,
        "spread_cpu": spread_cpu,
        "reason": reason,
        "threads": runs[0]["conv_fp32"]["threads"],
        "settings": {"runs": n_runs, **settings},
    }


def conv_peak(peaks: dict[str, Any], precision: str, basis: str = "gflops") -> float | None:
    """The conv peak (GFLOP/s) matching a row's precision (``fp32``/``32-true``/``bf16...``).

    ``basis``: ``"gflops"`` (wall clock, the conditions of the run) or ``"gflops_cpu"`` (the
    idle-machine estimate from CPU time).
    """
    name = "conv_bf16" if str(precision).startswith("bf16") else "conv_fp32"
    return peaks[basis].get(name)


# -- FLOPs of the benchmarked work ------------------------------------------------------------
def generator_flops_per_patch(ngf: int, n_blocks: int) -> int:
    """Forward FLOPs of ``ResnetGenerator(1, 1, ngf, n_blocks)`` on one 64x64 patch."""
    from sketchpatch.nn import ResnetGenerator

    return perf.model_flops(ResnetGenerator(1, 1, ngf=ngf, n_blocks=n_blocks), _patches(1))


def _patches(n: int) -> torch.Tensor:
    return torch.zeros(n, 1, PATCH, PATCH)


def train_step_flops(model: dict[str, Any] | None, batch: int) -> int:
    """FLOPs of one ST GAN training batch (G step then D step, forward and backward), counted
    directly around the real Lightning step in fp32 (bf16 and compiled runs do the same math).
    """
    import lightning as L
    from lightning.pytorch.callbacks import Callback
    from torch.utils.flop_counter import FlopCounterMode

    from sketchpatch.data.datamodule import PairedPatchDataModule
    from sketchpatch.models.st_gan import SeamlessTranslationGAN

    class CountBatch(Callback):
        """Counts the FLOPs between the start and the end of every training batch."""

        def __init__(self) -> None:
            self.flops: list[int] = []
            self._mode: FlopCounterMode | None = None

        def on_train_batch_start(self, *args: Any) -> None:
            self._mode = FlopCounterMode(display=False)
            self._mode.__enter__()

        def on_train_batch_end(self, *args: Any) -> None:
            assert self._mode is not None
            self._mode.__exit__(None, None, None)
            self.flops.append(int(self._mode.get_total_flops()))

    torch.manual_seed(0)
    module = SeamlessTranslationGAN(
        **(model or bench_train.PAPER_MODEL), log_images_every_n_steps=0
    )
    counter = CountBatch()
    with tempfile.TemporaryDirectory(prefix="train_flops_") as tmp:
        pairs = bench_train.synthetic_pairs(Path(tmp) / "pairs.npy", batch)
        trainer = L.Trainer(
            accelerator="cpu",
            devices=1,
            precision="32-true",
            max_steps=2,  # one batch: the G and the D optimizer step
            logger=False,
            enable_checkpointing=False,
            enable_progress_bar=False,
            enable_model_summary=False,
            callbacks=[counter],
        )
        dm = PairedPatchDataModule(str(pairs), batch_size=batch, num_workers=0)
        trainer.fit(module, datamodule=dm)
    return counter.flops[0]


def annotate(
    report: dict[str, Any], peaks: dict[str, Any], basis: str = "gflops"
) -> dict[str, Any]:
    """Add FLOP rates and fractions of the peak to a bench report's rows, in place.

    ``basis``: which peak the fractions divide by (see :func:`conv_peak`): the wall-clock one
    for peaks measured in the same run as the rows, the CPU-time one for rows recorded at
    another time than a peak measured on a busy machine. Training rows get
    ``flops_per_step``, ``gflops``, ``fraction_of_peak``; stylization rows
    ``flops_per_patch``, ``gflops``, ``fraction_of_peak`` and ``speedup_vs_sequential_fp32``
    (the same run's one-patch-at-a-time fp32 seconds at that size over the row's).
    """
    report["peaks"] = peaks
    peaks["basis"] = basis
    train = report["train"]
    batches = {r["batch"] for r in train["results"]}
    step_flops = {b: train_step_flops(train["model"], b) for b in batches}
    train["flops_per_step"] = {str(b): f for b, f in step_flops.items()}
    for r in train["results"]:
        r["flops_per_step"] = step_flops[r["batch"]]
        r["gflops"] = perf.gflops(r["flops_per_step"], r["s_per_step"])
        r["fraction_of_peak"] = perf.fraction_of_peak(
            r["gflops"], conv_peak(peaks, r["precision"], basis)
        )
    sty = report["stylize"]
    per_patch = generator_flops_per_patch(sty["model"]["ngf"], sty["model"]["n_blocks"])
    sty["flops_per_patch"] = per_patch
    for r in sty["results"]:
        r["flops_per_patch"] = per_patch
        r["gflops"] = perf.gflops(per_patch * r["patches"], r["seconds"])
        r["fraction_of_peak"] = perf.fraction_of_peak(
            r["gflops"], conv_peak(peaks, r["precision"], basis)
        )
        base = [
            b["seconds"]
            for b in sty["results"]
            if b["size"] == r["size"] and (b["mode"], b["precision"]) == ("sequential", "fp32")
            and not b.get("compile")
        ]  # fmt: skip
        r["speedup_vs_sequential_fp32"] = base[0] / r["seconds"] if base else None
    return report


# -- Markdown ---------------------------------------------------------------------------------
def _g(value: float | None) -> str:
    return "-" if value is None else f"{value:.0f}"


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f}%"


def peaks_markdown(peaks: dict[str, Any]) -> list[str]:
    """A ``## Peaks`` section: best GFLOP/s, every run's, the shapes."""
    lines = [
        f"## Peaks (achievable GFLOP/s, {peaks['threads']} threads, best of "
        f"{peaks['settings']['runs']} run(s) of timed repeats)",
        "",
        "| workload | dtype | GFLOP/s | every run | from CPU time (idle estimate) | every run "
        "| shape |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, best in peaks["gflops"].items():
        kind, dtype = name.split("_")
        shape = peaks["runs"][0][name]["shape"]
        runs = ", ".join(_g(v) for v in peaks["spread"][name])
        runs_cpu = ", ".join(_g(v) for v in peaks.get("spread_cpu", {}).get(name, []))
        cpu = _g(peaks.get("gflops_cpu", {}).get(name))
        note = peaks["reason"][name] or (shape and ", ".join(f"{k} {v}" for k, v in shape.items()))
        lines.append(f"| {kind} | {dtype} | {_g(best)} | {runs} | {cpu} | {runs_cpu} | {note} |")
    return [
        *lines,
        "",
        "From CPU time: the FLOPs over the CPU seconds the process received per thread, what",
        "the wall-clock figure would be on an otherwise idle machine (errs low: spin-waits",
        "count). Fractions of peak use the "
        + ("wall-clock" if basis_of(peaks) == "gflops" else "CPU-time")
        + " conv peak of the row's precision.",
        "",
    ]


def basis_of(peaks: dict[str, Any]) -> str:
    """Which peak figure the fractions were computed from (``peaks["basis"]``)."""
    return peaks.get("basis", "gflops")


# -- the machines table -----------------------------------------------------------------------
def machine_row(report: dict[str, Any], command: str) -> dict[str, Any]:
    """This run's row of the machines table (see :data:`MACHINES_HEADER`)."""
    m, peaks = report["machine"], report["peaks"]
    headline: dict[str, Any] = {}
    train = report.get("train", {}).get("results", [])
    for label, prefix in (("train fp32", "32"), ("train bf16", "bf16")):
        rows = [r for r in train if str(r["precision"]).startswith(prefix)]
        if rows:
            r = min(rows, key=lambda r: r["s_per_step"])
            headline[label] = [r["patches_per_s"], r.get("fraction_of_peak")]
    sty = report.get("stylize", {}).get("results", [])
    if sty:
        size = max(r["size"] for r in sty)
        at = [r for r in sty if r["size"] == size]
        seq = [r for r in at if r["mode"] == "sequential" and r["precision"] == "fp32"]
        if seq:
            headline[f"stylize {size} one-at-a-time fp32"] = [
                seq[0]["patches_per_s"],
                seq[0].get("fraction_of_peak"),
            ]
        r = max(at, key=lambda r: r["patches_per_s"])
        label = f"stylize {size} best ({r['mode']} {r['precision']}"
        label += " compiled)" if r.get("compile") else ")"
        headline[label] = [r["patches_per_s"], r.get("fraction_of_peak")]
    return {
        "cpu_model": m["cpu_model"],
        "isa": m.get("isa") or perf.isa_class(set(m.get("cpu_flags", []))),
        "threads": m["torch_threads"],
        "device": m.get("device", "cpu"),
        "torch": m["torch"],
        "date": m["date"],
        "commit": (m.get("commit") or "-")[:7],
        "quick": bool(report.get("quick")),
        "peaks": peaks["gflops"],
        "peaks_cpu": peaks.get("gflops_cpu", {}),
        "basis": basis_of(peaks),
        "headline": headline,
        "command": command,
    }


def _key(row: dict[str, Any]) -> tuple:
    return (row["cpu_model"], row["isa"], row["threads"], row["device"])


def machines_markdown(rows: list[dict[str, Any]]) -> str:
    """The machines table, between the markers :func:`update_machines` rewrites."""
    lines = [
        MACHINES_BEGIN,
        "| CPU | ISA | threads | device | torch | date | commit | matmul fp32 | conv fp32 "
        "| matmul bf16 | conv bf16 | headline: patches/s (fraction of conv peak) | command |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p, c = r["peaks"], r.get("peaks_cpu", {})
        cpu_basis = r.get("basis") == "gflops_cpu"

        def cell(name: str, p=p, c=c, cpu_basis=cpu_basis) -> str:
            if p.get(name) is None:
                return "-"
            wall, est = _g(p[name]), _g(c.get(name))
            return f"{wall} ({est}*)" if cpu_basis else f"{wall}* ({est})"

        head = (
            "; ".join(f"{k}: {v[0]:.1f} ({_pct(v[1])})" for k, v in r["headline"].items()) or "-"
        )
        lines.append(
            f"| {r['cpu_model']} | {r['isa']} | {r['threads']} | {r['device']} | {r['torch']} "
            f"| {r['date']} | {r['commit']}{' (--quick)' if r['quick'] else ''} "
            f"| {cell('matmul_fp32')} | {cell('conv_fp32')} "
            f"| {cell('matmul_bf16')} | {cell('conv_bf16')} | {head} "
            f"| `{r['command']}` |"
        )
    return "\n".join([*lines, MACHINES_END])


def update_machines(out_dir: Path, row: dict[str, Any]) -> Path:
    """Replace (or append) ``row``'s machine in ``out_dir/machines.json`` and rewrite the table
    in ``out_dir/machines.md`` (text outside the markers is kept). Returns the Markdown path."""
    data_path, md_path = out_dir / "machines.json", out_dir / "machines.md"
    rows = json.loads(data_path.read_text()) if data_path.exists() else []
    rows = [r for r in rows if _key(r) != _key(row)] + [row]
    data_path.write_text(json.dumps(rows, indent=2))
    table = machines_markdown(rows)
    text = md_path.read_text() if md_path.exists() else f"{MACHINES_HEADER}\n{MACHINES_END}\n"
    if MACHINES_BEGIN in text and MACHINES_END in text:
        head, rest = text.split(MACHINES_BEGIN, 1)
        text = head + table + rest.split(MACHINES_END, 1)[1]
    else:
        text = text.replace(MACHINES_END, table, 1) if MACHINES_END in text else text + table
    md_path.write_text(text)
    return md_path


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """CLI: see the module docstring. Returns what was written to ``peak.json``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="passes over all peaks")
    parser.add_argument("--seconds", type=float, default=3.0, help="timed seconds per peak")
    parser.add_argument("--threads", type=int, default=None, help="torch threads (default all)")
    parser.add_argument("--recorded", default=None, help="a bench.json to annotate")
    parser.add_argument(
        "--basis",
        choices=["gflops", "gflops_cpu"],
        default="gflops_cpu",
        help="the recorded rows' fractions: of the wall-clock peak or of the CPU-time one "
        "(default: the rows were timed at another time than the peaks)",
    )
    parser.add_argument("--out-dir", default=str(HERE))
    args = parser.parse_args(argv)
    import bench

    if args.threads:
        torch.set_num_threads(args.threads)
    machine = bench.machine_facts()
    peaks = measure({"runs": args.runs, "seconds": args.seconds})
    args_given = argv if argv is not None else sys.argv[1:]
    command = "python -m experiments.speed.peak.run " + " ".join(args_given)
    out: dict[str, Any] = {"machine": machine, "peaks": peaks}
    if args.recorded:
        recorded = json.loads(Path(args.recorded).read_text())
        annotate(recorded, peaks, args.basis)
        out["recorded"] = {"path": args.recorded, "machine": recorded["machine"]}
        out["train"], out["stylize"] = recorded["train"], recorded["stylize"]
        # the row carries the recorded run's numbers and commit, with the peaks measured now
        report = {**recorded, "machine": {**recorded["machine"], "isa": machine["isa"]}}
        row = machine_row(report, command.strip())
        row["date"] = f"{recorded['machine']['date']} (peaks {machine['date']})"
    else:
        row = machine_row({"machine": machine, "peaks": peaks}, command.strip())
    out["measured_at"] = dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "peak.json").write_text(json.dumps(out, indent=2))
    md = update_machines(out_dir, row)
    print("\n".join(peaks_markdown(peaks)))
    print(f"wrote {out_dir / 'peak.json'} and {md}")
    return out


if __name__ == "__main__":
    main()
