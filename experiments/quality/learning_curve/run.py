"""Learning curves: ST quality against training batches and CPU time, per network size.

For each built-in style and generator size, one training run saves checkpoints at growing
budgets (``sketchpatch.training.callbacks.CheckpointAtSteps``, which also records wall and CPU
seconds); every checkpoint stylizes a fixed sketch set (the bundled samples plus a sheet of
long straight strokes) and is scored against the procedural ground truth with the project's
evaluator. Everything is an ordinary command (printed before it runs).

    python -m experiments.quality.learning_curve.run --styles double hatched \
        --sizes small medium --budgets 250 1000 2000 4000 --threads 1

Writes ``<out>/<style>/<size>/`` (checkpoints, stylized folders) and, next to this script,
``results.json``, ``results.md`` and ``curve_<style>.png`` (stamped with the commit and this
command, ``experiments.common.stamp_png``). ``--replot`` trains and scores nothing: it redraws
every ``curve_<style>.png`` and ``results.md`` from the recorded ``results.json`` alone::

    python -m experiments.quality.learning_curve.run --replot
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
from experiments.common import command_line, stamp_png

from sketchpatch.data.heldout import HELDOUT_SPLITS, load_heldout
from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import apply_style, paired_exemplar, sample_sketches
from sketchpatch.evaluation.metrics import seam_visibility
from sketchpatch.evaluation.report import load_run, score_run
from sketchpatch.runtime.perf import cpu_model, isa_class

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.learning_curve.run"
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


def sketch_set(
    work: Path, style: str, size: int, width: float, seed: int, split: str = "samples"
) -> tuple[Path, Path]:
    """The sketches (``samples``: the bundled samples + the lines sheet; ``validation`` /
    ``test``: a held-out split), their ground truths, and the styled exemplar."""
    folder = work if split == "samples" else work / split
    sketches, truth = folder / "sketches", folder / "truth"
    if split == "samples":
        items = {**sample_sketches(size, width), "lines": lines_sketch(size, width)}
    else:
        items = load_heldout(split)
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


def evaluate(
    ckpt: Path,
    sketches: Path,
    truth: Path,
    exemplar: Path,
    out: Path,
    env: dict[str, str],
    split: str = "samples",
    raw: bool = False,
) -> dict:
    """Stylize the sketch set with ``ckpt`` (BFS; ``raw``: clean-up off) and score it; mean and
    per-item metrics."""
    target = out / ckpt.stem if split == "samples" else out / split / ckpt.stem
    target = target.with_name(target.name + "_raw") if raw else target
    cleanup = ["clean_paper=0", "clean_detached=0"] if raw else []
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
                *cleanup,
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


# y-axis label of each plotted metric (what it measures, which way is better)
AXIS_LABELS = {
    "seam_visibility": "seam visibility at the ref. cut (1 = none)",
    "gt_ssim": "GT SSIM (higher is better)",
    "style_distance": "style distance (lower is better)",
    "content_spurious": "spurious ink (lower is better)",
    "content_coverage": "stroke coverage (1 = all)",
    "seam_excess": "seam excess over the truth (0 = none)",
    "recall_2px": "truth ink recalled within 2 px",
    "knot_peak": "knot peak: worst grid phase / median",
    "fragments": "fragments per sketch (0 = none)",
    "element_error": "element count error (0 = truth's)",
    "joint_recall": "ink recall at joints and ends",
}
# the defect measures of sketchpatch.evaluation.defects, plotted when recorded
DEFECT_METRICS = ("recall_2px", "knot_peak", "fragments", "element_error", "joint_recall")
# the quality bars drawn on the curves: GT SSIM 0.95 ("ground-truth level", README), truth
# ink recall >= 0.97 at 2 px, element counts within 5 % of the truth's
BARS = {"gt_ssim": 0.95, "recall_2px": 0.97, "element_error": 0.05}
BATCH_TICKS = (250, 500, 1000, 2000, 4000)


def log_ticks(low: float, high: float) -> list[float]:
    """Tick values for a log axis over ``[low, high]``: the coarsest of 1 / 1-2-5 /
    1-1.5-2-3-5-7 per decade that puts at least three ticks in the range."""
    decades = range(int(np.floor(np.log10(low))), int(np.ceil(np.log10(high))) + 1)
    for steps in ((1,), (1, 2, 5), (1, 1.5, 2, 3, 5, 7)):
        ticks = [m * 10.0**d for d in decades for m in steps if low <= m * 10.0**d <= high]
        if len(ticks) >= 3:
            break
    return [int(t) if float(t).is_integer() else t for t in ticks]


def plotted_metrics(rows: list[dict]) -> list[str]:
    """:data:`METRICS`, then ``seam_excess`` and each of :data:`DEFECT_METRICS` that every
    row has (rows recorded before the defect measures have none)."""
    extra = [
        m for m in ("seam_excess", *DEFECT_METRICS) if rows and all(m in r["mean"] for r in rows)
    ]
    return [*METRICS, *extra]


def series(rows: list[dict]) -> dict[str, list[dict]]:
    """The rows of each network size / variant, by batches; a ``decay`` variant (a run
    resumed from its base run's last checkpoint) starts at that base row, so its line
    continues the base run's."""
    runs = sorted({row_key(r)[1:3] for r in rows}, key=lambda k: (list(SIZES).index(k[0]), k[1]))
    out = {}
    for size, variant in runs:
        sel = sorted((r for r in rows if row_key(r)[1:3] == (size, variant)), key=row_key)
        if variant == "decay" or variant.endswith("-decay"):
            base = variant.removesuffix("decay").removesuffix("-")
            before = [r for r in rows if row_key(r)[1:3] == (size, base)]
            before = [r for r in before if r["batches"] < sel[0]["batches"]]
            if before:
                sel.insert(0, max(before, key=lambda r: r["batches"]))
        out[f"{size} ({variant})" if variant else size] = sel
    return out


def plot(style: str, rows: list[dict], path: Path, machine: str) -> None:
    """``curve_<style>.png``: every metric against training batches (top half) and against
    training CPU-minutes (bottom half), one line per network size / variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator, ScalarFormatter

    metrics = plotted_metrics(rows)
    ncols = 3
    nrows = -(-len(metrics) // ncols)
    fig = plt.figure(figsize=(13, 5.6 * nrows + 1.2), layout="constrained")
    halves = fig.subfigures(2, 1)
    batches = [r["batches"] for r in rows]
    minutes = [r["cpu_s"] / 60 for r in rows]
    x_axes = (
        (
            "against training batches",
            "batches of 32 (log scale)",
            BATCH_TICKS,
            (min(batches) / 1.2, max(batches) * 1.2),
        ),
        (
            "against training CPU time",
            "training CPU-minutes (log scale)",
            log_ticks(min(minutes) / 1.2, max(minutes) * 1.2),
            (min(minutes) / 1.2, max(minutes) * 1.2),
        ),
    )
    runs = series(rows)
    for half, (title, xlabel, ticks, xlim) in zip(halves, x_axes, strict=True):
        half.suptitle(title, fontsize=12, fontweight="bold")
        axes = half.subplots(nrows, ncols, squeeze=False).ravel()
        for ax in axes[len(metrics) :]:
            ax.set_visible(False)
        for ax, metric in zip(axes, metrics, strict=False):
            for label, sel in runs.items():
                xs = [r["batches"] if ticks is BATCH_TICKS else r["cpu_s"] / 60 for r in sel]
                ys = [r["mean"].get(metric, np.nan) for r in sel]
                ax.plot(xs, ys, "o-", ms=4, label=label)
            ax.set_title(metric, fontsize=11)
            ax.set_xscale("log")
            ax.set_xlim(*xlim)
            ax.xaxis.set_major_locator(FixedLocator(ticks))
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_locator(NullLocator())
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.set_xlabel(xlabel)
            ax.set_ylabel(AXIS_LABELS.get(metric, metric))
            ax.ticklabel_format(axis="y", useOffset=False)
            ax.grid(alpha=0.3)
            values = [r["mean"][metric] for r in rows if metric in r["mean"]]
            if metric == "content_coverage":  # 1.000 everywhere: no magnified noise
                ax.set_ylim(min(0.99, *values) - 0.001, 1.001)
            if metric == "seam_visibility" and rows:
                ref = float(np.mean([r["truth_seams"] for r in rows]))
                ax.axhline(ref, color="k", ls="--", lw=0.9, label="ground truth's own seams")
            if metric in BARS:
                bar = BARS[metric]
                ax.axhline(bar, color="tab:red", ls=":", lw=1.4)
                ax.annotate(
                    f"target {bar:g}",
                    (0.02, bar),
                    xycoords=("axes fraction", "data"),
                    xytext=(0, -12),
                    textcoords="offset points",
                    color="tab:red",
                )
                if metric == "gt_ssim":
                    ax.set_ylim(top=max(bar, *values) + 0.01)
            if metric == "seam_excess":
                ax.set_ylim(bottom=0)
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, frameon=False)
    splits = sorted({r.get("split", "samples") for r in rows})
    where = "" if splits == ["samples"] else f", held-out {' + '.join(splits)} split"
    fig.suptitle(f"{style}: ST quality vs training budget{where}\n({machine})", fontsize=13)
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
    p.add_argument(
        "--split",
        default="samples",
        choices=("samples", *HELDOUT_SPLITS),
        help="score on the bundled samples + lines sheet, or on a held-out split",
    )
    p.add_argument("--raw", action="store_true", help="score the output with clean-up off")
    p.add_argument(
        "--replot",
        action="store_true",
        help="only redraw curve_<style>.png and results.md from --results (no training)",
    )
    a = p.parse_args(argv)
    command = command_line(MODULE, argv)
    if a.replot:
        replot(Path(a.results), command)
        return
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
        sketches, truth = sketch_set(work, style, 384, 6.0, 0, a.split)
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
                    Path(rec["path"]),
                    sketches,
                    truth,
                    work / "exemplar.png",
                    work / label,
                    env,
                    a.split,
                    a.raw,
                )
                row = {"style": style, "size": size, "variant": a.variant, **rec, **scores}
                row["split"] = a.split
                row["raw"] = a.raw
                row.update(precision=precision, overrides=a.overrides)
                key = (style, size, a.variant, rec["batches"])
                results["rows"] = [r for r in results["rows"] if row_key(r) != key] + [row]
                results_path.write_text(json.dumps(results, indent=1, default=float))
            curve = curve_path(results_path, style)
            plot(
                style,
                [r for r in results["rows"] if r["style"] == style],
                curve,
                results["machine"],
            )
            stamp_png(curve, command)
    write_markdown(results, results_path.with_suffix(".md"))


def curve_path(results_path: Path, style: str) -> Path:
    """``curve_<style>.png`` beside ``results.json``; ``<stem>_<style>.png`` beside any other
    results file (the held-out records keep their own curves)."""
    stem = results_path.stem
    name = f"curve_{style}.png" if stem == "results" else f"{stem}_{style}.png"
    return results_path.with_name(name)


def replot(results_path: Path, command: str) -> list[Path]:
    """Redraw every style's ``curve_<style>.png`` and ``results.md`` beside ``results_path``
    from its recorded rows alone, and stamp the curves with ``command``."""
    results = json.loads(results_path.read_text())
    written = []
    for style in sorted({r["style"] for r in results["rows"]}):
        curve = curve_path(results_path, style)
        plot(style, [r for r in results["rows"] if r["style"] == style], curve, results["machine"])
        stamp_png(curve, command)
        written.append(curve)
    write_markdown(results, results_path.with_suffix(".md"))
    written.append(results_path.with_suffix(".md"))
    for path in written:
        print(f"wrote {path}")
    return written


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
    defects = [m for m in DEFECT_METRICS if all(m in r["mean"] for r in results["rows"])]
    if defects:
        lines += [
            "",
            "Defect measures (`sketchpatch.evaluation.defects`; means over the sketches):",
            "",
            "| style | size | batches | " + " | ".join(defects) + " |",
            "|---|---|---|" + "---|" * len(defects),
        ]
        for r in sorted(results["rows"], key=row_key):
            size = f"{r['size']} ({r['variant']})" if r.get("variant") else r["size"]
            cells = " | ".join(f"{r['mean'][m]:.3f}" for m in defects)
            lines.append(f"| {r['style']} | {size} | {r['batches']} | {cells} |")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
