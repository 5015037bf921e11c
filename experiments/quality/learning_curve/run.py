"""Learning curves: ST quality against training batches and CPU time, per network size.

For each built-in style and generator size, one training run saves checkpoints at growing
budgets (``sketchpatch.training.callbacks.CheckpointAtSteps``, which also records wall and CPU
seconds); every checkpoint stylizes a fixed sketch set (the bundled samples plus a sheet of
long straight strokes) and is scored against the procedural ground truth with the project's
evaluator. Everything is an ordinary command (printed before it runs).

    python -m experiments.quality.learning_curve.run --styles double hatched \
        --sizes small medium --budgets 250 1000 2000 4000 --threads 1

Writes ``<out>/<style>/<size>/`` (checkpoints, stylized folders) and, next to this script,
``results.json``, ``results.md`` and ``curve_<style>.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import apply_style, paired_exemplar, sample_sketches
from sketchpatch.evaluation.metrics import seam_visibility
from sketchpatch.evaluation.report import load_run, score_run
from sketchpatch.runtime.perf import cpu_model, isa_class

HERE = Path(__file__).resolve().parent
# generator ngf x residual blocks, discriminator ndf (paper: 64 x 9, 64)
SIZES = {"small": (16, 3, 16), "medium": (32, 6, 32), "paper": (64, 9, 64)}
METRICS = ("seam_visibility", "gt_ssim", "style_distance", "content_spurious", "content_coverage")


def lines_sketch(size: int = 384, width: float = 6.0) -> np.ndarray:
    """Long straight strokes (horizontal, vertical, two diagonals), ``(1, H, W)`` ink = 1,
    where junction knots show most."""
    from skimage.draw import line_aa

    ink = np.zeros((size, size), np.float32)
    # margins off the 48 px grid phase, so no stroke runs along a seam line on purpose
    m = size // 10 + 1
    segments = [
        (m, m, m, size - m),
        (size // 2, m, size // 2, size - m),
        (m, m, size - m, m),
        (m, size - m, size - m, size - m),
        (m, m, size - m, size - m),
        (size - m, m, m + size // 3, size - m),
    ]
    for r0, c0, r1, c1 in segments:
        rr, cc, val = line_aa(r0, c0, r1, c1)
        ink[rr, cc] = np.maximum(ink[rr, cc], val)
    from scipy.ndimage import distance_transform_edt

    dist = distance_transform_edt(ink < 0.5)
    return np.clip(width / 2 + 0.5 - dist, 0, 1).astype(np.float32)[None]


def sketch_set(work: Path, style: str, size: int, width: float, seed: int) -> tuple[Path, Path]:
    """The sample sketches + the lines sheet, their ground truths, and the styled exemplar."""
    sketches, truth = work / "sketches", work / "truth"
    items = {**sample_sketches(size, width), "lines": lines_sketch(size, width)}
    for name, ink in items.items():
        write_ink(sketches / f"{name}.png", ink)
        write_ink(truth / f"{name}.png", apply_style(ink, style, width, seed))
    styled, _ = paired_exemplar(style, size, width, seed)
    write_ink(work / "exemplar.png", styled)
    return sketches, truth


def run(cmd: list[str], env: dict[str, str]) -> None:
    print("$", shlex.join(cmd), flush=True)
    subprocess.run(cmd, check=True, env=env)


def train(
    style: str,
    size: str,
    budgets: list[int],
    out: Path,
    env: dict[str, str],
    overrides: tuple[str, ...] = (),
) -> Path:
    """One training run with checkpoints at ``budgets`` batches (``overrides``: more
    ``key=value`` for the training command); returns the checkpoint dir."""
    ngf, blocks, ndf = SIZES[size]
    ckpts = out / "ckpts"
    if (ckpts / "budgets.json").exists():
        done = json.loads((ckpts / "budgets.json").read_text())
        if {d["batches"] for d in done} >= set(budgets):
            return ckpts
    total = 2 * max(budgets)  # Trainer steps: G and D each count
    batches = max(budgets)  # what the schedule counts
    run(
        [
            sys.executable,
            "-m",
            "sketchpatch.train",
            f"style={style}",
            "experiment=demo",
            f"net.generator.ngf={ngf}",
            f"net.generator.n_blocks={blocks}",
            f"net.discriminator.ndf={ndf}",
            f"trainer.max_steps={total}",
            # constant rate, linear decay over the last quarter of the batches (runs before
            # 2026-12-17 gave these in Trainer steps, twice too long: they never decayed)
            f"model.schedule.n_constant={batches * 3 // 4}",
            f"model.schedule.n_decay={batches - batches * 3 // 4}",
            "+callbacks.curve._target_=sketchpatch.training.callbacks.CheckpointAtSteps",
            f"+callbacks.curve.dirpath={ckpts}",
            f"+callbacks.curve.batches=[{','.join(map(str, budgets))}]",
            "trainer.enable_progress_bar=false",
            f"hydra.run.dir={out / 'train'}",
            *overrides,
        ],
        env,
    )
    return ckpts


def evaluate(ckpt: Path, sketches: Path, truth: Path, exemplar: Path, out: Path, env) -> dict:
    """Stylize the sketch set with ``ckpt`` (BFS) and score it; mean and per-item metrics."""
    target = out / ckpt.stem
    if not (target / "manifest.json").exists():
        run(
            [
                sys.executable,
                "-m",
                "sketchpatch.stylize",
                f"ckpt={ckpt}",
                f"input={sketches}",
                f"output={target}",
                "order=bfs",
                "progress=false",
            ],
            env,
        )
    loaded = load_run(target, exemplar=exemplar, truth=truth)
    scored = score_run(loaded)
    per_item = {i["stem"]: i["metrics"] for i in scored["items"]}
    # the ground truth's own seam score on the same grid
    truth_seams = {
        it.stem: seam_visibility(it.truth, it.grid.stride, it.grid.overlap, it.grid.origin)
        for it in loaded.items
    }
    return {
        "mean": scored["mean"],
        "items": per_item,
        "truth_seams": float(np.mean(list(truth_seams.values()))),
    }


def row_key(row: dict) -> tuple[str, str, str, int]:
    """(style, size, variant, batches) of a results row."""
    return row["style"], row["size"], row.get("variant", ""), row["batches"]


def plot(style: str, rows: list[dict], path: Path, machine: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(METRICS), figsize=(4 * len(METRICS), 7))
    runs = sorted({row_key(r)[1:3] for r in rows}, key=lambda k: (list(SIZES).index(k[0]), k[1]))
    for size, variant in runs:
        sel = sorted(
            (r for r in rows if row_key(r)[1:3] == (size, variant)), key=lambda r: r["batches"]
        )
        label = f"{size} ({variant})" if variant else size
        for j, metric in enumerate(METRICS):
            ys = [r["mean"].get(metric) for r in sel]
            axes[0, j].plot([r["batches"] for r in sel], ys, "o-", label=label)
            axes[1, j].plot([r["cpu_s"] / 60 for r in sel], ys, "o-", label=label)
    for j, metric in enumerate(METRICS):
        axes[0, j].set_title(metric)
        axes[0, j].set_xscale("log")
        axes[0, j].set_xlabel("batches")
        axes[1, j].set_xlabel("CPU-minutes (training)")
        axes[1, j].set_xscale("log")
        if metric == "seam_visibility" and rows:
            ref = float(np.mean([r["truth_seams"] for r in rows]))
            for ax in axes[:, j]:
                ax.axhline(ref, color="k", ls="--", lw=0.8, label="ground truth")
    axes[0, 0].legend()
    fig.suptitle(f"{style}: ST quality vs budget ({machine})")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def machine_line(threads: int) -> str:
    """CPU model, ISA class, threads and Python version, for the figures and tables."""
    return f"{cpu_model()}, {isa_class()}, {threads} thread(s), {platform.python_version()}"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--styles", nargs="+", default=["double", "hatched"])
    p.add_argument("--sizes", nargs="+", default=["small", "medium"], choices=list(SIZES))
    p.add_argument("--budgets", nargs="+", type=int, default=[250, 1000, 2000, 4000])
    p.add_argument("--size-budgets", nargs="*", default=[], help="SIZE=B1,B2 overrides")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument(
        "--variant",
        default="",
        help="a name for runs with --overrides (rows, folders and curves are kept apart)",
    )
    p.add_argument("--overrides", nargs="*", default=[], help="more training key=value")
    p.add_argument("--out", default="outputs/learning_curve")
    p.add_argument("--results", default=str(HERE / "results.json"))
    a = p.parse_args(argv)
    env = {**os.environ, "OMP_NUM_THREADS": str(a.threads)}
    per_size = {
        k: [int(b) for b in v.split(",")] for k, v in (s.split("=") for s in a.size_budgets)
    }
    results_path = Path(a.results)
    results = json.loads(results_path.read_text()) if results_path.exists() else {"rows": []}
    results["machine"] = machine_line(a.threads)
    precision = "auto"
    for style in a.styles:
        work = Path(a.out) / style
        sketches, truth = sketch_set(work, style, 384, 6.0, 0)
        for size in a.sizes:
            budgets = per_size.get(size, a.budgets)
            start = time.perf_counter()
            label = f"{size}-{a.variant}" if a.variant else size
            ckpts = train(style, size, budgets, work / label, env, tuple(a.overrides))
            print(f"{style}/{size}: trained in {time.perf_counter() - start:.0f} s", flush=True)
            for rec in json.loads((ckpts / "budgets.json").read_text()):
                if rec["batches"] not in budgets:
                    continue
                scores = evaluate(
                    Path(rec["path"]), sketches, truth, work / "exemplar.png", work / label, env
                )
                row = {"style": style, "size": size, "variant": a.variant, **rec, **scores}
                row.update(precision=precision, overrides=a.overrides)
                key = (style, size, a.variant, rec["batches"])
                results["rows"] = [r for r in results["rows"] if row_key(r) != key] + [row]
                results_path.write_text(json.dumps(results, indent=1, default=float))
            plot(
                style,
                [r for r in results["rows"] if r["style"] == style],
                results_path.with_name(f"curve_{style}.png"),
                results["machine"],
            )
    write_markdown(results, results_path.with_suffix(".md"))


def write_markdown(results: dict, path: Path) -> None:
    lines = [
        f"Machine: {results['machine']}",
        "",
        "| style | size | batches | CPU min | seams | truth seams | GT SSIM | style dist | "
        "spurious | coverage | seam peak | seam excess |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(results["rows"], key=row_key):
        m = r["mean"]
        size = f"{r['size']} ({r['variant']})" if r.get("variant") else r["size"]
        lines.append(
            f"| {r['style']} | {size} | {r['batches']} | {r['cpu_s'] / 60:.1f} | "
            f"{m['seam_visibility']:.3f} | {r['truth_seams']:.3f} | {m['gt_ssim']:.3f} | "
            f"{m['style_distance']:.4f} | {m['content_spurious']:.4f} | "
            f"{m['content_coverage']:.3f} | {m.get('seam_peak', float('nan')):.3f} | "
            f"{m.get('seam_excess', float('nan')):.3f} |"
        )
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
