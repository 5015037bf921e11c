"""int8 ONNX against float32 ONNX and torch bf16: speed and quality on the shipped models.

    OMP_NUM_THREADS=1 .venv/bin/python -m experiments.speed.int8_onnx.run [--styles ...]

Per shipped style: the bundled samples (384 px, 6 px strokes) stylized with the float32 ONNX
file, the int8 one (``precision=int8``, :mod:`sketchpatch.runtime.onnx_int8`) and torch under bf16
autocast (eager), BFS, default stitching; each scored against the procedural ground truth
(GT SSIM, style distance to the paired exemplar) and against the float32 output (SSIM);
``stylize_ink`` seconds over the six sketches and milliseconds per batch of 64 hybrids.
Writes ``results.json`` and ``house.png`` (per style: float32 | int8 | bf16) beside this file,
and the house outputs it shows into ``outputs/<style>/<variant>.png``; ``--figure`` redraws
``house.png`` from those copies, measuring nothing (what ``make figures`` runs).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from experiments.common import command_line, git_commit, machine_facts, markdown_table, stamp_png

from sketchpatch.assets import shipped_checkpoint
from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import apply_style, paired_exemplar, sample_sketches
from sketchpatch.evaluation.metrics import ground_truth_similarity, style_distance
from sketchpatch.evaluation.report import read_ink_as_is
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer, calibration_hybrids
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_st_generator
from sketchpatch.runtime.onnx_backend import load_or_export

HERE = Path(__file__).resolve().parent
VARIANTS = ("onnx_fp32", "onnx_int8", "torch_bf16")
MODULE = "experiments.speed.int8_onnx.run"
COPIES = HERE / "outputs"  # <style>/<variant>.png: the house outputs house.png shows


def translators(path: Path) -> tuple[dict[str, Any], float, float]:
    """The three translators of a checkpoint, its GFLOP per patch and training stroke width."""
    fp32, int8 = (
        load_or_export(path),
        load_or_export(path, precision="int8", calibrate=calibration_hybrids),
    )
    generator = load_st_generator(path)[0]
    bf16 = torch_translator(generator, autocast_dtype=torch.bfloat16, channels_last=True)
    found = {"onnx_fp32": fp32.translator(), "onnx_int8": int8.translator(), "torch_bf16": bf16}
    return found, fp32.flops_per_patch / 1e9, float(fp32.meta["exemplar_stroke_width"])


def ms_per_64(translate: Any) -> float:
    """Best of three: milliseconds for one batch of 64 random hybrids."""
    x = np.random.default_rng(0).random((64, 1, 64, 64), dtype=np.float32)
    translate(x)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        translate(x)
        best = min(best, time.perf_counter() - start)
    return best * 1e3


def measure(style: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One style's row and its three house stylizations."""
    path = shipped_checkpoint(style)
    found, gflop, width = translators(path)
    sketches = sample_sketches(384, 6.0)
    exemplar, _ = paired_exemplar(style, 384, 6.0, 0)
    row: dict[str, Any] = {"gflop_per_patch": gflop}
    outputs: dict[str, dict[str, np.ndarray]] = {}
    channels = next(iter(sketches.values())).shape[0]
    for name in VARIANTS:
        start = time.perf_counter()
        meta = {"channels": channels, "exemplar_stroke_width": width}
        engine = Stylizer(None, meta, translator=found[name])
        with torch.inference_mode():
            outputs[name] = {
                k: engine.stylize_ink(v, QuiltSettings()).styled for k, v in sketches.items()
            }
        seconds = time.perf_counter() - start
        gt, sd, agree = [], [], []
        for k, sketch in sketches.items():
            out = outputs[name][k]
            gt.append(ground_truth_similarity(out, apply_style(sketch, style, 6.0, 0))["ssim"])
            sd.append(style_distance(out, exemplar))
            agree.append(ground_truth_similarity(out, outputs["onnx_fp32"][k])["ssim"])
        row[name] = {
            "ms_per_64": ms_per_64(found[name]),
            "stylize_s": seconds,
            "gt_ssim": float(np.mean(gt)),
            "style_distance": float(np.mean(sd)),
            "ssim_to_fp32": float(np.mean(agree)),
            "min_ssim_to_fp32": float(np.min(agree)),
        }
        print(style, name, json.dumps(row[name]), flush=True)
    return row, {name: outputs[name]["house"] for name in VARIANTS}


def draw_house(styles: list[str], argv: list[str] | None) -> None:
    """``house.png`` from the copies: one row per style, float32 | int8 | bf16; stamped."""
    wanted = [f"{s}/{n}.png" for s in styles for n in VARIANTS]
    missing = [name for name in wanted if not (COPIES / name).is_file()]
    if missing:
        raise SystemExit(f"{COPIES}: no {missing[0]} (a full run writes the copies)")
    rows = [
        np.concatenate([read_ink_as_is(COPIES / s / f"{n}.png") for n in VARIANTS], axis=2)
        for s in styles
    ]
    write_ink(HERE / "house.png", np.concatenate(rows, axis=1))
    stamp_png(HERE / "house.png", command_line(MODULE, argv))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--styles", nargs="+", default=["double", "hatched", "beads", "barbed"])
    parser.add_argument("--figure", action="store_true", help="only redraw house.png (copies)")
    args = parser.parse_args(argv)
    if args.figure:
        record = json.loads((HERE / "results.json").read_text())
        draw_house(list(record["styles"]), argv)
        return record
    record: dict[str, Any] = {"commit": git_commit(), "machine": machine_facts(), "styles": {}}
    for style in args.styles:
        record["styles"][style], houses = measure(style)
        for name, house in houses.items():
            write_ink(COPIES / style / f"{name}.png", house)
    draw_house(args.styles, argv)
    (HERE / "results.json").write_text(json.dumps(record, indent=2))
    print(table(record))
    return record


def table(record: dict[str, Any]) -> str:
    """The README's table, one line per style and variant."""
    headers = ["style", "GFLOP/patch", "variant", "ms / 64 patches", "stylize 6 sketches (s)"]
    headers += ["GT SSIM", "style dist", "SSIM to fp32 (min)"]
    rows = [
        [style, f"{row['gflop_per_patch']:.2f}", name, f"{r['ms_per_64']:.0f}"]
        + [f"{r['stylize_s']:.2f}", f"{r['gt_ssim']:.4f}", f"{r['style_distance']:.4f}"]
        + [f"{r['ssim_to_fp32']:.4f} ({r['min_ssim_to_fp32']:.4f})"]
        for style, row in record["styles"].items()
        for name, r in ((n, row[n]) for n in VARIANTS)
    ]
    return markdown_table(headers, rows)


if __name__ == "__main__":
    main()
