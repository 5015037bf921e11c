"""Ship one pretrained model per built-in style: export chosen training checkpoints as
generator-only files into ``src/sketchpatch/assets/checkpoints/<style>.ckpt``, each with its
ONNX file ``<style>.onnx`` (``backend=onnx``: stylization without torch) and its int8 file
``<style>.int8.onnx`` (what ``precision=auto`` runs on a CPU with int8 dot products), and write
the model card (``README.md`` there: how each was trained, its CPU time, its scores).

    python -m experiments.quality.pretrained.run --ckpt double=PATH hatched=PATH ... \
        [--budgets double=path/to/budgets.json ...]

Each ``PATH`` is a checkpoint of ``python -m experiments.quality.learning_curve.run`` (the
``budgets.json`` beside it records batches and CPU seconds); scores are measured here on the
bundled house sketch against the procedural ground truth, fp32.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
from experiments.common import git_commit, machine_facts, stamp_png

from sketchpatch.app.methods import load_st_generator
from sketchpatch.assets import CHECKPOINT_DIR
from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.metrics import (
    content_preservation,
    ground_truth_similarity,
    seam_visibility,
)
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer, calibration_hybrids
from sketchpatch.models.checkpoint import export_inference_checkpoint, read_checkpoint
from sketchpatch.runtime.onnx_backend import beside_name, export_checkpoint_onnx, open_onnx


def stylized_house(path: Path, onnx: Path | None = None) -> tuple[np.ndarray, Any]:
    """The bundled house sketch and its stylization by the checkpoint ``path`` (fp32, BFS,
    default stitching), as the shipped-model test makes it; with ``onnx``, by that ONNX file
    (e.g. the int8 one) instead."""
    if onnx is None:
        generator, meta, _ = load_st_generator(path)
        engine = Stylizer(generator, meta, backend="eager", precision="32", device="cpu")
    else:
        model = open_onnx(onnx)
        engine = Stylizer(None, model.meta, backend="onnx", onnx_model=model)
    sketch = sample_sketches()["house"]
    res = engine.stylize_ink(sketch, QuiltSettings())
    return sketch, res


def scores(path: Path, style: str) -> dict[str, float]:
    """The shipped-model test's metrics of ``path`` on the house sketch (fp32), and the GT
    SSIM of its int8 ONNX file beside it."""
    sketch, res = stylized_house(path)
    g = res.grid
    content = content_preservation(res.styled, sketch)
    truth = apply_style(sketch, style, 6.0, 0)
    int8 = stylized_house(path, beside_name(path, "int8"))[1].styled
    return {
        "gt_ssim": ground_truth_similarity(res.styled, truth)["ssim"],
        "gt_ssim_int8": ground_truth_similarity(int8, truth)["ssim"],
        "seam_visibility": seam_visibility(res.styled, g.stride, g.overlap, g.origin),
        "spurious": content["spurious"],
        "coverage": content["coverage"],
    }


MAX_SHIPPED_BYTES = 5 * 1024 * 1024  # the budget of one shipped file


def export_onnx_files(ckpt: Path) -> bool:
    """Export ``<style>.onnx`` and ``<style>.int8.onnx`` beside the shipped checkpoint
    ``ckpt``; the float32 file is dropped again when over :data:`MAX_SHIPPED_BYTES` (built on
    first use instead). Whether the float32 file was kept."""
    onnx = Path(export_checkpoint_onnx(str(ckpt)))
    export_checkpoint_onnx(str(ckpt), precision="int8", calibrate=calibration_hybrids)
    if onnx.stat().st_size > MAX_SHIPPED_BYTES:
        onnx.unlink()
        return False
    return True


def training_overrides(ckpt: Path) -> list[str]:
    """The command-line overrides of the training run that wrote ``ckpt`` (a learning-curve
    checkpoint: ``<run>/ckpts/<name>.ckpt`` beside ``<run>/train/.hydra/overrides.yaml``)."""
    record = ckpt.parent.parent / "train" / ".hydra" / "overrides.yaml"
    if not record.is_file():
        return []
    import yaml

    return [str(o) for o in yaml.safe_load(record.read_text()) or []]


def figure(path: Path, cell: int = 420) -> Path:
    """``house_shipped_vs_truth.png``: per shipped style a row of shipped model | truth."""
    from PIL import Image

    from sketchpatch.assets import shipped_checkpoint, shipped_styles

    rows = []
    for style in shipped_styles():
        sketch, res = stylized_house(shipped_checkpoint(style))
        rows.append((res.styled, apply_style(sketch, style, 6.0, 0)))
    canvas = Image.new("L", (2 * cell + 8, len(rows) * (cell + 8)), 128)
    for r, pair in enumerate(rows):
        for c, ink in enumerate(pair):
            im = Image.fromarray(np.rint(255 * (1 - ink.max(axis=0))).astype(np.uint8))
            im.thumbnail((cell, cell))
            canvas.paste(im, (c * (cell + 8), r * (cell + 8)))
    canvas.save(path)
    return path


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ckpt", nargs="+", default=[], help="STYLE=PATH")
    p.add_argument("--command", default="", help="the training command, for the card")
    p.add_argument("--half", nargs="*", default=[], help="STYLEs stored as float16 weights")
    p.add_argument("--figure", action="store_true", help="only the house figure of the models")
    p.add_argument("--onnx", action="store_true",
                   help="only re-export every shipped model's ONNX and int8 files")  # fmt: skip
    p.add_argument("--scores", action="store_true",
                   help="only print the shipped models' house scores (the card's)")  # fmt: skip
    a = p.parse_args(argv)
    if a.scores:  # after a default changed: the card's columns for the files as shipped
        from sketchpatch.assets import shipped_checkpoint, shipped_styles

        for style in shipped_styles():
            s = scores(shipped_checkpoint(style), style)
            print(f"| {style} | " + " | ".join(f"{s[k]:.3f}" for k in s) + " |")
        return
    if a.onnx:  # after an export recipe change: the same weights, new files
        from sketchpatch.assets import shipped_checkpoint, shipped_styles

        for style in shipped_styles():
            kept = export_onnx_files(shipped_checkpoint(style))
            print(style, "float32 and int8" if kept else "int8 only (float32 over budget)")
        return
    if a.figure:
        path = figure(Path(__file__).resolve().parent / "house_shipped_vs_truth.png")
        stamp_png(path, "python -m experiments.quality.pretrained.run --figure")
        print(path)
        return
    rows = []
    for item in a.ckpt:
        style, src = item.split("=", 1)
        src = Path(src)
        record = {}
        budgets = src.parent / "budgets.json"
        if budgets.exists():
            for r in json.loads(budgets.read_text()):
                if Path(r["path"]).name == src.name:
                    record = r
        meta = read_checkpoint(src)["sketchpatch"]
        gen = meta["generator"]
        half = style in a.half  # float16 weights: larger networks within the 5 MB budget
        info = export_inference_checkpoint(src, CHECKPOINT_DIR / f"{style}.ckpt", half=half)
        info["half"] = half
        info["overrides"] = training_overrides(src)
        info["onnx"] = export_onnx_files(Path(info["path"]))
        s = scores(Path(info["path"]), style)
        rows.append((style, src, record, gen, info, s))
        print(style, info, s, flush=True)
    machine = machine_facts()
    lines = [
        "# Shipped models",
        "",
        "One seamless-translation (ST) generator per built-in style, generator weights only",
        "(`sketchpatch.models.checkpoint.export_inference_checkpoint`), loaded by",
        "`python -m sketchpatch.stylize style=<name>` and `make demo`; beside each, its ONNX",
        "file (`sketchpatch.runtime.onnx_backend.export_checkpoint_onnx`, the checkpoint's hash",
        "in its metadata), which `backend=onnx` / `auto` run without torch, and its int8 file",
        "(`<style>.int8.onnx`, `sketchpatch.runtime.onnx_int8`: what `precision=auto` runs on a",
        "CPU with int8 dot products).",
        "",
        f"Exported at commit `{git_commit()['commit']}` on {machine['cpu_model']} "
        f"({machine.get('isa', '')}), with `python -m experiments.quality.pretrained.run`.",
        "Training: `python -m experiments.quality.learning_curve.run` (one thread, "
        "`precision=auto` = bf16 on this AMX CPU), i.e. per style:",
        "",
        "```",
        a.command
        or "python -m sketchpatch.train style=<name> experiment=demo "
        "trainer.max_steps=<2 x batches> ...",
        "```",
        "",
        "| style | generator | batches (of 32) | training CPU min | file | GT SSIM | "
        "GT SSIM int8 | seams | spurious | coverage |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    commands = [
        f"- `{style}`: `python -m sketchpatch.train {' '.join(info['overrides'])}`"
        for style, _src, _record, _gen, info, _s in rows
        if info["overrides"]
    ]
    for style, _src, record, gen, info, s in rows:
        batches = record.get("batches", "?")
        cpu = f"{record['cpu_s'] / 60:.1f}" if "cpu_s" in record else "?"
        lines.append(
            f"| {style} | ngf {gen['ngf']} x {gen['n_blocks']} blocks | {batches} | {cpu} | "
            f"{info['bytes'] / 1e6:.2f} MB{' (float16)' if info['half'] else ''}"
            f"{'' if info['onnx'] else ', ONNX built on first use'} | "
            f"{s['gt_ssim']:.3f} | {s['gt_ssim_int8']:.3f} | {s['seam_visibility']:.3f} | "
            f"{s['spurious']:.4f} | {s['coverage']:.3f} |"
        )
    if commands:
        lines += ["", "Each model's training command (from its run's Hydra record):", ""]
        lines += commands
    lines += [
        "",
        "Scores: the bundled house sketch (384 px, 6 px strokes), BFS order, default stitching,",
        "fp32, against the procedural ground truth (`tests/test_shipped_models.py` checks them",
        "against fixed thresholds).",
        "",
    ]
    (CHECKPOINT_DIR / "README.md").write_text("\n".join(lines))
    print(np.round([r[5]["gt_ssim"] for r in rows], 3))


if __name__ == "__main__":
    main()
