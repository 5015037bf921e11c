"""``make demo``: results first, then a model learning.

1. Stylize the bundled sample sketches with the model shipped for every built-in style (BFS
   order, PNG + GIF + order picture + ground truth) and score them: seconds on a CPU.
2. Train a small ST model on one built-in style (``experiment=demo``, bounded by wall time so
   that the whole demo stays under 10 minutes on any 2-core x86-64 CPU), then stylize and
   score the samples with it in BFS and raster order.

    .venv/bin/python -m experiments.demo.demo.run [--style double] [--out outputs/demo]
        [--train-minutes 5] [--skip-training]

Every step is an ordinary command line, printed before it runs, so it can be rerun by hand.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import time
from pathlib import Path

from sketchpatch.assets import shipped_styles
from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES, sample_sketches

# Wall-time budget of the training step: with mining, stylization and scoring around it the
# demo stays under 10 minutes even where a batch takes 0.3 s (fp32 on an AVX2-only CPU).
TRAIN_MINUTES = 5.0


def run(args: list[str]) -> None:
    print("$", shlex.join(args), flush=True)
    subprocess.run(args, check=True)


def stylize_and_score(py: str, target: Path, sketches: Path, source: list[str], order: str):
    """One stylize call (PNG, GIF, order picture, ground truth) and its evaluation."""
    run(
        [py, "-m", "sketchpatch.stylize", *source, f"input={sketches}", f"output={target}",
         f"order={order}", "gif=true", "order_png=true", "truth=true", "progress=false"]
    )  # fmt: skip
    run([py, "-m", "sketchpatch.evaluate", f"run={target}"])


FIGURE_SKETCHES = ("cat", "word", "house", "spiral")


def demo_figure(out: Path, path: Path, command: str, cell: int = 280) -> Path:
    """``path``: per sample of :data:`FIGURE_SKETCHES` a row input | BFS | raster | ground
    truth of the trained model (the demo's ``trained_bfs`` / ``trained_raster`` folders),
    each image fitted into ``cell`` px, stamped with ``command``."""
    from experiments.common import stamp_png
    from PIL import Image

    from sketchpatch.data.io import read_ink
    from sketchpatch.imaging.ink import to_paper

    rows = []
    for name in FIGURE_SKETCHES:
        bfs = out / "trained_bfs"
        files = [out / "sketches" / f"{name}.png", bfs / f"{name}.png"]
        files += [out / "trained_raster" / f"{name}.png", bfs / f"{name}_truth.png"]
        rows.append([read_ink(f, channels=1)[0] for f in files])
    canvas = Image.new("L", (4 * (cell + 8), len(rows) * (cell + 8)), 128)
    for r, row in enumerate(rows):
        for c, ink in enumerate(row):
            im = Image.fromarray(to_paper(ink[None]))
            im.thumbnail((cell, cell), Image.Resampling.LANCZOS)
            canvas.paste(im, (c * (cell + 8), r * (cell + 8)))
    path.parent.mkdir(parents=True, exist_ok=True)
    canvas.save(path)
    stamp_png(path, command)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--style", default="double", choices=STYLE_NAMES)
    parser.add_argument("--out", default="outputs/demo")
    parser.add_argument("--steps", type=int, default=None, help="override trainer.max_steps")
    parser.add_argument("--train-minutes", type=float, default=TRAIN_MINUTES)
    parser.add_argument("--skip-training", action="store_true", help="shipped models only")
    parser.add_argument(
        "--figure",
        type=Path,
        default=None,
        help="also write input | BFS | raster | truth of the trained model to this PNG",
    )
    args = parser.parse_args()
    out = Path(args.out).resolve()
    py = sys.executable
    start = time.perf_counter()

    sketches = out / "sketches"
    for name, ink in sample_sketches().items():
        write_ink(sketches / f"{name}.png", ink)

    shipped = {}
    for style in shipped_styles():
        target = out / f"shipped_{style}"
        stylize_and_score(py, target, sketches, [f"style={style}"], "bfs")
        shipped[style] = target
    shipped_s = time.perf_counter() - start
    print(f"\nshipped models: {len(shipped)} styles in {shipped_s:.0f} s")
    for style, target in shipped.items():
        print(f"  {style}: {target}/contact_sheet.png  ({target}/*.png, .gif, _order.png)")
    if args.skip_training:
        return

    train_dir = out / "train"
    minutes = int(args.train_minutes)
    seconds = round((args.train_minutes - minutes) * 60)
    overrides = [
        f"style={args.style}",
        "experiment=demo",
        f"hydra.run.dir={train_dir}",
        f"+trainer.max_time=00:00:{minutes:02d}:{seconds:02d}",
    ]
    if args.steps:
        overrides.append(f"trainer.max_steps={args.steps}")
    print(f"\ntraining a small model on '{args.style}' (at most {args.train_minutes:g} min)")
    run([py, "-m", "sketchpatch.train", *overrides])
    ckpt = train_dir / "checkpoints" / "last.ckpt"
    trained = {}
    for order in ("bfs", "raster"):
        target = out / f"trained_{order}"
        stylize_and_score(py, target, sketches, [f"ckpt={ckpt}"], order)
        trained[order] = target

    if args.figure:
        command = shlex.join(["python", "-m", "experiments.demo.demo.run", *sys.argv[1:]])
        print(f"figure: {demo_figure(out, args.figure, command)}")
    print(f"\ndemo finished in {time.perf_counter() - start:.0f} s")
    print(f"checkpoint:   {ckpt}")
    print(f"TensorBoard:  {py} -m tensorboard.main --logdir {train_dir}")
    for style, target in shipped.items():
        print(f"shipped {style}: {target}/contact_sheet.png, {target}/metrics.md")
    for order, target in trained.items():
        print(f"trained ({order}): {target}/*.png  (+ .gif, _order.png)")
        print(f"  contact sheet and metrics: {target}/contact_sheet.png, {target}/metrics.md")


if __name__ == "__main__":
    main()
