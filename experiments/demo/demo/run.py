"""``make demo``: train a small ST model on a built-in style on the CPU, then stylize the
bundled sample sketches in raster and BFS order (PNG, GIF, order picture), and score them
(contact sheet input | output | ground truth, metrics table).

    .venv/bin/python -m experiments.demo.demo.run [--style double] [--out outputs/demo]

Every step is an ordinary command line, printed before it runs, so it can be rerun by hand.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import time
from pathlib import Path

from sketchpatch.assets import shipped_checkpoint
from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES, sample_sketches


def run(args: list[str]) -> None:
    print("$", shlex.join(args), flush=True)
    subprocess.run(args, check=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--style", default="double", choices=STYLE_NAMES)
    parser.add_argument("--out", default="outputs/demo")
    parser.add_argument("--steps", type=int, default=None, help="override trainer.max_steps")
    args = parser.parse_args()
    out = Path(args.out).resolve()
    py = sys.executable
    start = time.perf_counter()

    train_dir = out / "train"
    overrides = [f"style={args.style}", "experiment=demo", f"hydra.run.dir={train_dir}"]
    if args.steps:
        overrides.append(f"trainer.max_steps={args.steps}")
    run([py, "-m", "sketchpatch.train", *overrides])
    ckpt = train_dir / "checkpoints" / "last.ckpt"

    sketches = out / "sketches"
    for name, ink in sample_sketches().items():
        write_ink(sketches / f"{name}.png", ink)

    results = {}
    checkpoints = {"trained": ckpt}
    shipped = shipped_checkpoint(args.style)  # sketchpatch.assets.CHECKPOINT_DIR/<style>.ckpt
    if shipped is not None:
        checkpoints["shipped"] = shipped
    for label, path in checkpoints.items():
        for order in ("bfs", "raster"):
            target = out / f"stylized_{label}_{order}"
            run(
                [
                    py,
                    "-m",
                    "sketchpatch.stylize",
                    f"ckpt={path}",
                    f"input={sketches}",
                    f"output={target}",
                    f"order={order}",
                    "gif=true",
                    "order_png=true",
                    "truth=true",
                    "progress=false",
                ]
            )
            run([py, "-m", "sketchpatch.evaluate", f"run={target}"])
            results[f"{label}/{order}"] = target

    print(f"\ndemo finished in {time.perf_counter() - start:.0f} s")
    print(f"checkpoint:   {ckpt}")
    print(f"TensorBoard:  {py} -m tensorboard.main --logdir {train_dir}")
    for label, target in results.items():
        print(f"stylized ({label}): {target}/*.png  (+ .gif, _order.png)")
        print(f"  contact sheet and metrics: {target}/contact_sheet.png, {target}/metrics.md")


if __name__ == "__main__":
    main()
