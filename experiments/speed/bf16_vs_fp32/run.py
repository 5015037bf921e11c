"""Does bf16 autocast train the same network as fp32? Loss curves and outputs side by side.

    .venv/bin/python -m experiments.speed.bf16_vs_fp32.run [--batches 300] [--style double]

Trains the ``experiment=demo`` ST network twice from the same seed and the same cached
patches, once with ``trainer.precision=32-true`` and once with ``bf16-mixed``, then

* reads every logged loss from TensorBoard and reports, per term, the mean over the last
  100 batches of each run and the mean absolute gap between the two (smoothed) curves,
  next to the batch-to-batch noise of the fp32 curve;
* draws the curves into ``curves.png``;
* stylizes the sample sketches with both checkpoints (BFS, fp32 inference) and scores them
  (``python -m sketchpatch.evaluate``), writing ``report.md`` and ``results.json``.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import sample_sketches

TERMS = ("loss/g_recon", "loss/g_blur", "loss/g_disc", "loss/d")
PRECISIONS = {"fp32": "32-true", "bf16": "bf16-mixed"}
COLOURS = {"fp32": (30, 90, 200), "bf16": (220, 60, 40)}


def run(args: list[str]) -> float:
    print("$", shlex.join(args), flush=True)
    start = time.perf_counter()
    subprocess.run(args, check=True)
    return time.perf_counter() - start


def scalars(run_dir: Path) -> dict[str, np.ndarray]:
    """``{tag: (n,) values in step order}`` of every term in :data:`TERMS`."""
    (events,) = (run_dir / "tensorboard").glob("events.*")
    acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
    acc.Reload()
    return {
        t: np.array([e.value for e in acc.Scalars(t)]) for t in TERMS if t in acc.Tags()["scalars"]
    }


def smooth(x: np.ndarray, k: int = 20) -> np.ndarray:
    """Moving average over ``k`` logged points (valid part)."""
    return np.convolve(x, np.ones(k) / k, mode="valid") if len(x) >= k else x


def draw_curves(curves: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    """One panel per loss term, both precisions overlaid (smoothed)."""
    w, h, pad = 420, 220, 30
    img = Image.new("RGB", (w * len(TERMS), h + 20), "white")
    draw = ImageDraw.Draw(img)
    for i, term in enumerate(TERMS):
        series = {p: smooth(c[term]) for p, c in curves.items() if term in c}
        if not series:
            continue
        lo = min(s.min() for s in series.values())
        hi = max(s.max() for s in series.values())
        x0 = i * w
        draw.rectangle([x0 + pad, pad, x0 + w - 10, h - 10], outline=(160, 160, 160))
        draw.text((x0 + pad, 8), f"{term}  [{lo:.3g}, {hi:.3g}]", fill="black")
        for prec, s in series.items():
            xs = x0 + pad + np.linspace(0, w - pad - 10, len(s))
            ys = h - 10 - (s - lo) / max(hi - lo, 1e-9) * (h - pad - 10)
            draw.line(
                list(zip(xs.tolist(), ys.tolist(), strict=True)), fill=COLOURS[prec], width=2
            )
        draw.text((x0 + pad, h + 2), "blue fp32, red bf16 (moving mean of 20)", fill="black")
    img.save(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=300)
    parser.add_argument("--style", default="double")
    parser.add_argument("--out", default="outputs/bf16_vs_fp32")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    py = sys.executable
    sketches = out / "sketches"
    for name, ink in sample_sketches().items():
        write_ink(sketches / f"{name}.png", ink)

    curves, seconds, metrics = {}, {}, {}
    for label, precision in PRECISIONS.items():
        train_dir = out / label
        seconds[label] = run([
            py, "-m", "sketchpatch.train", f"style={args.style}", "experiment=demo",
            f"trainer.precision={precision}", f"trainer.max_steps={2 * args.batches}",
            "trainer.log_every_n_steps=1", "model.schedule.n_constant=100000",
            f"paths.cache_dir={out / 'cache'}", f"hydra.run.dir={train_dir}",
        ])  # fmt: skip
        curves[label] = scalars(train_dir)
        styled = out / f"stylized_{label}"
        run([py, "-m", "sketchpatch.stylize", f"ckpt={train_dir / 'checkpoints' / 'last.ckpt'}",
             f"input={sketches}", f"output={styled}", "precision=32", "truth=true",
             "progress=false"])  # fmt: skip
        run([py, "-m", "sketchpatch.evaluate", f"run={styled}"])
        metrics[label] = json.loads((styled / "metrics.json").read_text())["mean"]

    draw_curves(curves, out / "curves.png")
    report = {"batches": args.batches, "style": args.style, "train_seconds": seconds, "terms": {}}
    lines = [
        f"# bf16 vs fp32, {args.batches} batches of experiment=demo, style={args.style}",
        "",
        "| term | fp32 last-100 mean | bf16 last-100 mean | mean gap of smoothed curves "
        "| fp32 batch-to-batch noise (std of diff / sqrt 2) |",
        "|---|---:|---:|---:|---:|",
    ]
    for term in TERMS:
        if term not in curves["fp32"] or term not in curves["bf16"]:
            continue
        a, b = curves["fp32"][term], curves["bf16"][term]
        n = min(len(a), len(b))
        gap = float(np.abs(smooth(a[:n]) - smooth(b[:n])).mean())
        noise = float(np.std(np.diff(a)) / np.sqrt(2))
        row = {"fp32": float(a[-100:].mean()), "bf16": float(b[-100:].mean()), "gap": gap,
               "noise": noise}  # fmt: skip
        report["terms"][term] = row
        lines.append(
            f"| {term} | {row['fp32']:.4f} | {row['bf16']:.4f} | {gap:.4f} | {noise:.4f} |"
        )
    keys = sorted(set(metrics["fp32"]) & set(metrics["bf16"]))
    lines += ["", "| metric (mean over sketches) | fp32 | bf16 |", "|---|---:|---:|"]
    lines += [f"| {k} | {metrics['fp32'][k]:.4g} | {metrics['bf16'][k]:.4g} |" for k in keys]
    lines += [
        "",
        f"training wall time: fp32 {seconds['fp32']:.0f} s, bf16 {seconds['bf16']:.0f} s",
    ]
    report["metrics"] = metrics
    (out / "results.json").write_text(json.dumps(report, indent=2))
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
