"""Real decorative typefaces learned without plain counterparts (centre-line pairing), on a CPU.

    .venv/bin/python -m experiments.typefaces.unpaired_typeface.run \
        --font akronim=src/sketchpatch/assets/fonts/Akronim-Regular.ttf \
        --font monoton=/work/fonts/Monoton-Regular.ttf ... [--train] [--runs outputs/tf]

Per font ``NAME=PATH``:

1. (``--train``, or when ``RUNS/NAME/checkpoints/last.ckpt`` is missing) train with
   ``style=typeface plain=typeface pairing=centerline experiment=demo`` (the command is
   printed; one thread);
2. render the font's 36 glyphs (cap height 200 px) as a 6x6 grid: the style reference;
3. stylize the sample sketches (``sample_sketches()``, 6 px strokes) with BFS quilting and
   ``stroke.adjust=auto`` (timed);
4. score each output with :func:`sketchpatch.evaluation.metrics.score_all` (what
   ``python -m sketchpatch.evaluate`` computes) *at the training scale*: when the sketch was
   resampled to the training stroke width, the quilt before resampling back, against the
   resampled sketch, on its own patch grid (the seams of the asked-size output are no longer
   on integer positions); the plain input's style distance to the same glyph grid beside it;
5. write ``OUT/NAME/sheet.png`` (input | output per sketch), ``OUT/results.json`` and
   ``OUT/results.md``.

``--threshold FONT``: the stroke-matching study for ``stroke.adjust=auto``: sketches drawn at
several stroke widths, each stylized with ``morphology`` and with ``scale``, both scored.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from experiments.common import command_line, git_commit, stamp_png
from PIL import Image

from sketchpatch.app.methods import load_st_generator
from sketchpatch.data.heldout import HELDOUT_SPLITS, load_heldout
from sketchpatch.data.io import read_ink, write_ink
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.data.typeface import glyph_grid, render_glyphs
from sketchpatch.evaluation.defects import score_truth_free, small_pieces
from sketchpatch.evaluation.metrics import score_all, style_distance
from sketchpatch.imaging.strokes import estimate_stroke_width, resample
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer

KEYS = ("content_spurious", "style_ratio", "seam_visibility", "content_coverage")
THRESHOLDS = {  # issue part 5
    "content_spurious": ("<=", 0.02),
    "style_ratio": ("<=", 1 / 3),
    "seam_visibility": ("<=", 1.5),
    "content_coverage": (">=", 0.97),
}
STYLE_KW = {"patch": 8, "n_patches": 4000, "n_projections": 64, "seed": 0}


def train_command(
    name: str, font: str, runs: Path, cache: str, steps: int, pairing: str = "centerline"
) -> list[str]:
    """The training command of one font (one thread, demo network; ``pairing``:
    ``centerline`` or ``cyclegan``, the paper's, with the demo recipe's CycleGAN budget)."""
    return [
        sys.executable,
        "-m",
        "sketchpatch.train",
        "style=typeface",
        f"style.name={name}",
        f"style.font={font}",
        "plain=typeface",
        f"pairing={'default' if pairing == 'cyclegan' else pairing}",
        "experiment=demo",
        "preview.enabled=false",
        "trainer.enable_progress_bar=false",
        f"trainer.max_steps={steps}",
        # the schedule counts batches, max_steps both updates of each (records made before
        # 2026-12-17 gave it in Trainer steps: their rate never decayed)
        f"model.schedule={{n_constant: {steps // 3}, n_decay: {steps // 2 - steps // 3}, "
        "unit: step}",
        f"paths.cache_dir={cache}",
        f"paths.output_dir={runs / name}",
    ]


def paper_rgb(ink: np.ndarray) -> np.ndarray:
    """``(C, H, W)`` ink (ink = 1) -> ``(H, W)`` uint8 black on white."""
    return np.rint(255 * (1.0 - ink.max(axis=0))).astype(np.uint8)


def sheet(rows: list[tuple[np.ndarray, np.ndarray]], path: Path, cell: int = 320) -> None:
    """PNG of ``input | output`` rows, each image fitted into a ``cell`` px square."""
    canvas = Image.new("L", (2 * cell + 12, len(rows) * (cell + 8)), 255)
    for r, pair in enumerate(rows):
        for c, ink in enumerate(pair):
            im = Image.fromarray(paper_rgb(ink))
            im.thumbnail((cell, cell), Image.Resampling.LANCZOS)
            canvas.paste(im, (c * (cell + 12), r * (cell + 8)))
    canvas.save(path)


def score(result: Any, sketch: np.ndarray, glyphs: np.ndarray) -> dict[str, float]:
    """Metrics at the training scale (see the module docstring) and the plain input's style
    distance to the glyphs."""
    scale = result.stroke_scale
    out = result.styled_at_scale if scale != 1.0 else result.styled
    plain = resample(sketch, scale) if scale != 1.0 else sketch
    if out.shape != plain.shape:  # rounding of the resampled size
        out = out[:, : plain.shape[1], : plain.shape[2]]
        plain = plain[:, : out.shape[1], : out.shape[2]]
    grid = result.grid
    metrics = score_all(
        out,
        plain,
        exemplar=glyphs,
        stride=grid.stride,
        overlap=grid.overlap,
        origin=grid.origin,
        style_kwargs=STYLE_KW,
    )
    metrics["style_input"] = style_distance(plain, glyphs, **STYLE_KW)
    metrics["style_ratio"] = metrics["style_distance"] / metrics["style_input"]
    # the truth-free defect measures at the training scale and at the sketch's own
    train_width = estimate_stroke_width(plain)
    metrics.update(score_truth_free(out, plain, train_width))
    # the sketch's width as stroke.adjust measured it (the same estimate, not made again)
    own_width = result.widths.get("sketch") or estimate_stroke_width(sketch)
    own = score_truth_free(result.styled, sketch, own_width)
    metrics.update({f"{k}_own": v for k, v in own.items()})
    metrics["stroke_scale"] = scale
    metrics["stroke_iterations"] = result.stroke_iterations
    return metrics


SETTINGS: dict[str, Any] = {"seam": "straight"}  # --seam and --setting: QuiltSettings


def stylize_one(engine: Stylizer, sketch: np.ndarray, adjust: str) -> tuple[Any, float]:
    start = time.process_time()
    result = engine.stylize_ink(
        sketch, QuiltSettings(order="bfs", stroke_adjust=adjust, **SETTINGS)
    )
    return result, time.process_time() - start


def passes(mean: dict[str, float]) -> dict[str, bool]:
    return {k: (mean[k] <= v if op == "<=" else mean[k] >= v) for k, (op, v) in THRESHOLDS.items()}


def run_font(name: str, font: str, run_dir: Path, out: Path, sketches: dict) -> dict[str, Any]:
    """Stylize and score the sample sketches with one font's model."""
    generator, meta, _ = load_st_generator(run_dir / "checkpoints" / "last.ckpt")
    engine = Stylizer(generator, meta, device="cpu")  # precision=auto: bf16 only where native
    glyphs = glyph_grid(render_glyphs(font, canvas=400, cap_height=200))
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    write_ink(folder / "glyphs.png", glyphs)
    items, rows = {}, []
    for stem, sketch in sketches.items():
        result, cpu_s = stylize_one(engine, sketch, "auto")
        write_ink(folder / f"{stem}.png", result.styled)
        rows.append((sketch, result.styled))
        items[stem] = {**score(result, sketch, glyphs), "stylize_cpu_s": cpu_s}
        print(name, stem, {k: round(v, 4) for k, v in items[stem].items()}, flush=True)
    sheet(rows, folder / "sheet.png")
    mean = {k: float(np.mean([m[k] for m in items.values()])) for k in next(iter(items.values()))}
    record = {
        "font": font,
        "items": items,
        "mean": mean,
        "passes": passes(mean),
        "training_width": float(meta.get("exemplar_stroke_width", 0.0)),
    }
    if not (run_dir / "centerline" / "pairing.json").exists():  # CycleGAN pairing
        pairing = json.loads((run_dir / "cyclegan" / "pairing.json").read_text())
        keys = ("n_pairs", "plain_width", "width_plain", "styled_width")
        return {**record, "pairing": "cyclegan", **{k: pairing[k] for k in keys}, "kept": []}
    pairing = json.loads((run_dir / "centerline" / "pairing.json").read_text())
    return {
        **record,
        "kept": pairing["kept"],
        "dropped": pairing["dropped"],
        "n_pairs": pairing["n_pairs"],
        "close_radius": pairing["close_radius"],
        # pair consistency: styled ink within the body half width (+2 px) of the centre line
        "ink_near_line_kept": float(
            np.mean([r["ink_near_line"] for r in pairing["scores"] if r["kept"]])
        ),
        "pairing_s": pairing["seconds"],
    }


def threshold_study(name: str, font: str, run_dir: Path, out: Path) -> dict[str, Any]:
    """Morphology vs scale at several sketch stroke widths (the flower sketch)."""
    generator, meta, _ = load_st_generator(run_dir / "checkpoints" / "last.ckpt")
    engine = Stylizer(generator, meta, backend="eager", precision="bf16", device="cpu")
    glyphs = glyph_grid(render_glyphs(font, canvas=400, cap_height=200))
    target = float(meta["exemplar_stroke_width"])
    rows, record = [], {}
    for ratio in (3.0, 2.0, 1.5, 1.2, 0.67, 0.5):
        width = target / ratio
        size = int(round(384 * max(1.0, width / 12)))  # wide strokes need a larger drawing
        sketches = sample_sketches(size=size, stroke_width=width)
        for stem in ("flower",):
            sketch = sketches[stem]
            for mode in ("morphology", "scale"):
                result, cpu_s = stylize_one(engine, sketch, mode)
                metrics = {**score(result, sketch, glyphs), "stylize_cpu_s": cpu_s}
                metrics["sketch_width"] = estimate_stroke_width(sketch)
                record[f"{ratio}/{stem}/{mode}"] = metrics
                print(ratio, stem, mode, {k: round(v, 4) for k, v in metrics.items()}, flush=True)
                if stem == "flower":
                    rows.append((sketch, result.styled))
    folder = out / "threshold"
    folder.mkdir(parents=True, exist_ok=True)
    # rows: per ratio, morphology then scale
    pairs = [(rows[i][1], rows[i + 1][1]) for i in range(0, len(rows), 2)]
    sheet(pairs, folder / f"{name}_morphology_vs_scale.png", cell=260)
    return record


def load_sketches(split: str) -> dict[str, np.ndarray]:
    """``samples``: the bundled sample sketches; ``validation`` / ``test``: a held-out split."""
    return sample_sketches() if split == "samples" else load_heldout(split)


def figure(
    out: Path,
    names: list[str],
    stems: list[str],
    cell: int = 220,
    split: str = "samples",
    path: Path | None = None,
) -> Path:
    """A row of glyph grids (``OUT/NAME/glyphs.png``), then per sketch of ``stems`` its input
    and each font's output (``OUT/NAME/STEM.png``), written to ``path`` (default
    ``OUT/figure.png``); returns the path."""
    sketches = load_sketches(split)
    rows = [[read_ink(out / n / "glyphs.png") for n in names]]
    rows[0].insert(0, np.zeros((1, 8, 8), np.float32))
    rows += [[sketches[s], *(read_ink(out / n / f"{s}.png") for n in names)] for s in stems]
    canvas = Image.new("L", (len(rows[0]) * (cell + 8), len(rows) * (cell + 8)), 255)
    for r, row in enumerate(rows):
        for c, ink in enumerate(row):
            im = Image.fromarray(paper_rgb(ink))
            im.thumbnail((cell, cell), Image.Resampling.LANCZOS)
            canvas.paste(im, (c * (cell + 8), r * (cell + 8)))
    path = out / "figure.png" if path is None else path
    canvas.save(path)
    return path


def markdown(results: dict[str, Any]) -> str:
    lines = [
        "| font | kept glyphs | pairs | spurious | style out / in | seams | seam peak | "
        "coverage | stylize CPU s | passes |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for name, r in results["fonts"].items():
        m = r["mean"]
        ok = ", ".join(k for k, v in r["passes"].items() if not v) or "all"
        lines.append(
            f"| {name} | {len(r['kept'])}/36 | {r['n_pairs']} | {m['content_spurious']:.4f} | "
            f"{m['style_distance']:.4f} / {m['style_input']:.4f} = {m['style_ratio']:.2f} | "
            f"{m['seam_visibility']:.2f} | {m.get('seam_peak', float('nan')):.2f} | "
            f"{m['content_coverage']:.3f} | "
            f"{sum(i['stylize_cpu_s'] for i in r['items'].values()):.0f} | "
            f"{'all' if ok == 'all' else 'fails ' + ok} |"
        )
    return "\n".join(lines) + "\n"


def defect_markdown(results: dict[str, Any], out: Path) -> str:
    """The truth-free defect measures per font (means over the sketches), at the training
    scale and at the sketch's own, beside the glyphs' own share of small pieces (a style of
    separate marks has some by design)."""
    lines = [
        "| font | small pieces / sketch | their ink share | glyphs' own share | "
        "detached / sketch | detached ink share | largest detached (w²) | "
        "small pieces / sketch, own scale | detached / sketch, own scale | seam peak |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in results["fonts"].items():
        m = r["mean"]
        if "small_pieces" not in m:
            continue
        glyphs = read_ink(out / name / "glyphs.png")
        own = small_pieces(glyphs, r["training_width"])["ink_share"]
        largest = max(i["detached_largest_w2"] for i in r["items"].values())
        lines.append(
            f"| {name} | {m['small_pieces']:.1f} | {m['small_ink']:.3f} | {own:.3f} | "
            f"{m['detached']:.1f} | {m['detached_area']:.4f} | {largest:.2f} | "
            f"{m['small_pieces_own']:.1f} | {m['detached_own']:.1f} | {m['seam_peak']:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--font", action="append", default=[], help="NAME=PATH")
    parser.add_argument("--runs", type=Path, default=Path("outputs/tf"))
    parser.add_argument("--out", type=Path, default=Path("outputs/tf_record"))
    parser.add_argument("--cache", default="/tmp/tf_cache")
    parser.add_argument("--steps", type=int, default=3000, help="ST optimiser steps (G + D)")
    parser.add_argument("--train", action="store_true", help="train even when a run exists")
    parser.add_argument("--sketches", nargs="*", default=None, help="sketch names")
    parser.add_argument(
        "--split",
        default="samples",
        choices=("samples", *HELDOUT_SPLITS),
        help="which sketches: the bundled samples or a held-out split",
    )
    parser.add_argument("--threshold", default=None, help="NAME: the stroke.adjust study")
    parser.add_argument("--figure", nargs="*", default=None, help="NAMES: only the figure")
    parser.add_argument("--seam", default="mincut", choices=("straight", "mincut"))
    parser.add_argument(
        "--setting", action="append", default=[], help="NAME=VALUE: a QuiltSettings field (JSON)"
    )
    parser.add_argument(
        "--summary", action="store_true", help="only rewrite OUT/results.md from results.json"
    )
    parser.add_argument(
        "--pairing",
        default="centerline",
        choices=("centerline", "cyclegan"),
        help="how plain partners are made; cyclegan runs are recorded as NAME_cyclegan",
    )
    args = parser.parse_args()
    SETTINGS["seam"] = args.seam
    SETTINGS.update({k: json.loads(v) for k, v in (a.split("=", 1) for a in args.setting)})
    torch.set_num_threads(1)
    fonts = dict(spec.split("=", 1) for spec in args.font)
    args.out.mkdir(parents=True, exist_ok=True)
    old = args.out / "results.json"  # fonts recorded by earlier invocations stay
    results: dict[str, Any] = json.loads(old.read_text()) if old.exists() else {"fonts": {}}
    if args.summary:
        text = markdown(results) + "\n" + defect_markdown(results, args.out)
        (args.out / "results.md").write_text(text)
        print(text)
        return
    results["commit"] = git_commit()
    if args.figure:
        stems = args.sketches or list(load_sketches(args.split))[:3]
        path = figure(args.out, args.figure, stems, split=args.split)
        stamp_png(path, command_line("experiments.typefaces.unpaired_typeface.run"))
        print(path)
        return
    if args.threshold:
        record = threshold_study(
            args.threshold, fonts[args.threshold], args.runs / args.threshold, args.out
        )
        (args.out / "threshold.json").write_text(json.dumps(record, indent=1))
        return
    sketches = load_sketches(args.split)
    results["split"] = args.split
    if args.sketches:
        sketches = {k: v for k, v in sketches.items() if k in args.sketches}
    for name, font in fonts.items():
        if args.pairing == "cyclegan":
            name = f"{name}_cyclegan"
        run_dir = args.runs / name
        if args.train or not (run_dir / "checkpoints" / "last.ckpt").exists():
            cmd = train_command(name, font, args.runs, args.cache, args.steps, args.pairing)
            print("$", shlex.join(cmd), flush=True)
            subprocess.run(cmd, check=True)
        results["fonts"][name] = run_font(name, font, run_dir, args.out, sketches)
        (args.out / "results.json").write_text(json.dumps(results, indent=1))
    text = markdown(results) + "\n" + defect_markdown(results, args.out)
    (args.out / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
