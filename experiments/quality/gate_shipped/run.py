"""Give a trained ST checkpoint the reach gate: paper wherever the sketch has no ink within the
style's reach (``sketchpatch.nn.generators.reach_gate``), without retraining.

    python -m experiments.quality.gate_shipped.run --reach double=8 beads=9 ... \
        [--out outputs/gate_infer]      # gated copies of the shipped models, to score
    python -m experiments.quality.gate_shipped.run --reach double=8 ... --ship
        # the shipped models themselves, with their ONNX and int8 files

The gate has no weights: it is the ``reach`` entry of the checkpoint's generator metadata, so
a gated copy is the same file with that one number changed. The reach of each style is what
``net.generator.reach=auto`` measures on that model's training pairs (``sketchpatch.stages.
reach.style_reach``; the README gives the commands). ``--ship`` rewrites
``src/sketchpatch/assets/checkpoints/<style>.ckpt`` in place, exports its ONNX and int8 files
again (their metadata carry the new checkpoint's hash) and prints the model card's house
scores of each; choosing whether to ship is the validation split's job (README).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.quality.pretrained.run import export_onnx_files, scores

from sketchpatch.assets import CHECKPOINT_DIR
from sketchpatch.models.checkpoint import with_reach


def ship(style: str, reach: int) -> dict[str, float]:
    """Gate the shipped model of ``style`` in place and export its ONNX and int8 files again;
    its house scores (``experiments.quality.pretrained.run.scores``)."""
    path = CHECKPOINT_DIR / f"{style}.ckpt"
    with_reach(path, path, reach)
    export_onnx_files(path)
    return scores(path, style)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reach", nargs="+", required=True, help="STYLE=PX")
    p.add_argument("--out", type=Path, default=Path("outputs/gate_infer"))
    p.add_argument("--ship", action="store_true", help="gate the shipped models in place")
    a = p.parse_args(argv)
    for item in a.reach:
        style, px = item.split("=", 1)
        if a.ship:
            print(style, f"reach {int(px)} px", ship(style, int(px)), flush=True)
        else:
            dst = a.out / f"{style}_reach{int(px)}.ckpt"
            print(with_reach(CHECKPOINT_DIR / f"{style}.ckpt", dst, int(px)), flush=True)


if __name__ == "__main__":
    main()
