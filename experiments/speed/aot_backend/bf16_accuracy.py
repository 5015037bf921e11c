"""A bf16 AOT package against eager bf16 autocast and fp32 on a trained checkpoint.

Stylizes the bundled house sketch (384 px, BFS, default stitching) three ways and scores
each against the procedural ground truth; prints set-up and stylize seconds and the share
of pixels that differ by more than 1/255 between them.

    OMP_NUM_THREADS=1 python -m experiments.speed.aot_backend.bf16_accuracy \
        --ckpt outputs/learning_curve/double/medium/ckpts/batch001000.ckpt --style double
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np
import torch

from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.evaluation.metrics import ground_truth_similarity
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_st_generator


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ckpt", required=True)
    p.add_argument("--style", required=True, choices=STYLE_NAMES)
    p.add_argument("--cache", default=None, help="AOT package folder (default: a temp dir)")
    a = p.parse_args(argv)
    generator, meta, _ = load_st_generator(a.ckpt)
    sketch = sample_sketches()["house"]
    truth = apply_style(sketch, a.style, 6.0, 0)
    cache = a.cache or tempfile.mkdtemp(prefix="aot-")
    variants = {
        "eager_bf16": {"autocast_dtype": torch.bfloat16, "channels_last": True},
        "eager_fp32": {},
        "aot_bf16": {
            "autocast_dtype": torch.bfloat16,
            "channels_last": True,
            "backend": "aot",
            "aot_cache": cache,
        },
    }
    out = {}
    for name, kwargs in variants.items():
        start = time.perf_counter()
        translate = torch_translator(generator, **kwargs)
        built = time.perf_counter()
        engine = Stylizer(generator, meta, translator=translate)
        res = engine.stylize_ink(sketch, QuiltSettings())
        done = time.perf_counter()
        out[name] = res.styled
        ssim = ground_truth_similarity(res.styled, truth)["ssim"]
        print(f"{name}: set-up {built - start:.1f} s, stylize {done - built:.2f} s, "
              f"GT SSIM {ssim:.4f}", flush=True)  # fmt: skip
    for x, y in (
        ("aot_bf16", "eager_bf16"),
        ("eager_bf16", "eager_fp32"),
        ("aot_bf16", "eager_fp32"),
    ):
        diff = np.abs(out[x] - out[y])
        print(f"{x} vs {y}: max {diff.max():.3f}, pixels > 1/255 {(diff > 1 / 255).mean():.4f}")


if __name__ == "__main__":
    main()
