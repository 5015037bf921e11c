"""Does fast inference (bf16 autocast, compiled) stylize like fp32? Outputs and scores compared.

    .venv/bin/python -m experiments.speed.inference_precision.run [--ckpt PATH] [--out DIR]

Stylizes the built-in sample sketches with one ST checkpoint (default: the one ``make demo``
trains) three ways - fp32 eager, bf16 autocast eager (channels-last), bf16 autocast with the
generator compiled (``compile=true``) - in BFS order with the default settings, and reports
per sketch and way: the largest and mean absolute pixel difference to fp32, the share of
pixels whose ink/paper call (0.5) differs from fp32, and the scores of
:func:`sketchpatch.evaluation.metrics.score_all` (seams, content, ground-truth SSIM against
the procedural style). Writes ``results.json``, ``report.md`` and ``compare.png`` (rows:
sketches; columns: fp32 | bf16 | bf16 compiled | |bf16 compiled - fp32| x 4, dark = differs).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from sketchpatch.app.methods import load_st_generator
from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.metrics import score_all
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer
from sketchpatch.inference.translator import torch_translator

WAYS = {
    "fp32": {},
    "bf16": {"autocast_dtype": torch.bfloat16, "channels_last": True},
    "bf16_compiled": {"autocast_dtype": torch.bfloat16, "channels_last": True, "compile": True},
}
SCORES = ("seam_visibility", "content_coverage", "content_spurious", "gt_ssim", "gt_blur_l1")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ckpt", default="outputs/demo/train/checkpoints/last.ckpt")
    parser.add_argument("--out", default="experiments/speed/inference_precision")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    generator, meta, _ = load_st_generator(args.ckpt)
    pattern = (meta.get("style_info") or {}).get("pattern")
    settings = QuiltSettings(order="bfs")
    translators = {
        way: torch_translator(generator, max_batch=settings.max_batch, **kw)
        for way, kw in WAYS.items()
    }
    engines = {
        way: Stylizer(generator, {**meta, "exemplar_stroke_width": 0.0}, translator=translate)
        for way, translate in translators.items()
    }
    results: dict[str, Any] = {"checkpoint": args.ckpt, "style": pattern, "sketches": {}}
    rows = []
    for name, sketch in sample_sketches().items():
        truth = apply_style(sketch[:1], pattern) if pattern else None
        outputs, entry = {}, {}
        for way, engine in engines.items():
            if way == "bf16_compiled":  # untimed run: builds the graphs
                engine.stylize_ink(sketch, settings)
            start = time.perf_counter()
            result = engine.stylize_ink(sketch, settings)
            seconds = time.perf_counter() - start
            styled = outputs[way] = result.styled
            scores = score_all(styled, sketch, truth=truth, origin=result.grid.origin)
            diff = np.abs(styled - outputs["fp32"])
            entry[way] = {
                "seconds": seconds,
                "max_abs_diff": float(diff.max()),
                "mean_abs_diff": float(diff.mean()),
                "ink_flips": float(((styled > 0.5) != (outputs["fp32"] > 0.5)).mean()),
                **{k: float(scores[k]) for k in SCORES if k in scores},
            }
        results["sketches"][name] = entry
        delta = np.abs(outputs["bf16_compiled"] - outputs["fp32"]).max(axis=0, keepdims=True)
        rows.append([outputs[w] for w in WAYS] + [np.clip(4 * delta, 0.0, 1.0)])
        print(name, json.dumps({w: round(e["ink_flips"], 5) for w, e in entry.items()}))
    columns = [*WAYS, "|bf16_compiled - fp32| x 4"]
    contact_sheet(rows, list(results["sketches"]), out / "compare.png", columns)
    keys = ("max_abs_diff", "mean_abs_diff", "ink_flips", *SCORES)
    lines = [
        f"# Inference precision ({args.ckpt}, style {pattern})",
        "",
        "| sketch | way | " + " | ".join(keys) + " |",
        "|---|---|" + "---|" * len(keys),
    ]
    for name, entry in results["sketches"].items():
        for way, e in entry.items():
            cells = " | ".join(f"{e[k]:.4f}" if k in e else "-" for k in keys)
            lines.append(f"| {name} | {way} | {cells} |")
    entries = list(results["sketches"].values())
    for way in WAYS:
        mean = {k: float(np.mean([e[way][k] for e in entries if k in e[way]])) for k in keys}
        results.setdefault("mean", {})[way] = mean
        cells = " | ".join(f"{mean[k]:.4f}" for k in keys)
        lines.append(f"| **mean** | {way} | {cells} |")
    (out / "results.json").write_text(json.dumps(results, indent=2))
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'report.md'}, {out / 'compare.png'}")


if __name__ == "__main__":
    main()
