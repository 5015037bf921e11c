"""Where do the knots at patch junctions come from? Stitching variants on one checkpoint.

Stylizes a fixed sketch set (the bundled samples plus a sheet of long straight strokes) with
one ST checkpoint under several stitching settings and measures, for every grid phase
(0 = a patch's own edge, 8 = the reference cut, 16 = where its hybrid strip ends), the mean
oriented step across the lines of that phase (``evaluation.metrics.seam_profile``); a knot
made at the same place of every patch is a peak of that profile, whatever the cut. Also the
usual scores (seams at the cut, GT SSIM, spurious ink) against the procedural ground truth.

    python -m experiments.quality.knots.run --ckpt CKPT --style double [--variants ...]

Writes ``<out>/results.json``, ``<out>/profile_<style>.png`` and ``<out>/detail_<style>.png``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
import torch
from experiments.common import command_line, stamp_png
from experiments.quality.learning_curve.run import lines_sketch

from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.metrics import (
    content_preservation,
    ground_truth_similarity,
    profile_peak,
    seam_excess,
    seam_profile,
    seam_visibility,
)
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_generator

HERE = Path(__file__).resolve().parent
MODULE = "experiments.quality.knots.run"
VARIANTS: dict[str, dict] = {
    "reference": {},
    "keep_0": {"paste_keep": 0.0},
    "keep_1": {"paste_keep": 1.0},
    "keep_025": {"paste_keep": 0.25},
    "overlap_24": {"overlap": 24},
    "overlap_32": {"overlap": 32},
    "mincut": {"seam": "mincut"},
    "mincut_overlap_24": {"seam": "mincut", "overlap": 24},
    "mincut_overlap_32": {"seam": "mincut", "overlap": 32},
    "overlap_24_strip_16": {"overlap": 24, "strip": 16},
    "overlap_32_strip_16": {"overlap": 32, "strip": 16},
    "overlap_32_strip_24": {"overlap": 32, "strip": 24},
    "overlap_24_strip_12": {"overlap": 24, "strip": 12},
    "mincut_overlap_24_strip_16": {"overlap": 24, "strip": 16, "seam": "mincut"},
    "no_margins": {"margins": False},
    "no_cleanup": {"clean_paper": 0.0, "clean_detached": 0},
}


def sketches(size: int = 384, width: float = 6.0) -> dict[str, np.ndarray]:
    return {**sample_sketches(size, width), "lines": lines_sketch(size, width)}


def error_profile(styled, truth, stride: int, origin, sigma: float = 1.0) -> np.ndarray:
    """Mean blurred |output - truth| near ink on the lines of each grid phase (both axes):
    a patch-periodic defect (a knot at the same place of every patch) is a peak."""
    from scipy.ndimage import binary_dilation, gaussian_filter

    a, b = gaussian_filter(styled[0], sigma), gaussian_filter(truth[0], sigma)
    err = np.abs(a - b)
    near = binary_dilation((styled[0] > 0.5) | (truth[0] > 0.5), iterations=3)
    out = np.zeros(stride)
    for k in range(stride):
        cols = np.arange((origin[1] + k) % stride, err.shape[1], stride)
        rows = np.arange((origin[0] + k) % stride, err.shape[0], stride)
        vals = np.concatenate([err[:, cols][near[:, cols]], err[rows][near[rows]]])
        out[k] = vals.mean() if vals.size else 0.0
    return out


def score(styled, sketch, truth, result, cut: int) -> dict:
    g = result.grid
    profile = seam_profile(styled, g.stride, g.origin)
    errors = error_profile(styled, truth, g.stride, g.origin)
    return {
        "error_profile": errors.tolist(),
        "profile": profile.tolist(),
        "profile_peak": profile_peak(profile),
        "seams": seam_visibility(styled, g.stride, g.overlap, g.origin, cut),
        "gt_ssim": ground_truth_similarity(styled, truth)["ssim"],
        "spurious": content_preservation(styled, sketch)["spurious"],
        "origin": list(g.origin),
        "stride": g.stride,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ckpt")
    p.add_argument("--style")
    p.add_argument(
        "--replot",
        nargs="+",
        metavar="STYLE_TAG",
        help="only redraw profile_STYLE_TAG.png from the recorded results_STYLE_TAG.json",
    )
    p.add_argument("--variants", nargs="+", default=list(VARIANTS))
    p.add_argument("--out", default=str(HERE))
    p.add_argument("--tag", default="")
    a = p.parse_args(argv)
    out = Path(a.out)
    if a.replot:
        command = command_line(MODULE, argv)
        for name in a.replot:
            path = out / f"profile_{name}.png"
            plot(json.loads((out / f"results_{name}.json").read_text()), path)
            stamp_png(path, command)
            print(path)
        return
    if not (a.ckpt and a.style):
        p.error("--ckpt and --style are needed (or --replot)")
    out.mkdir(parents=True, exist_ok=True)
    generator, meta = load_generator(a.ckpt)
    translate = torch_translator(generator, autocast_dtype=torch.bfloat16, channels_last=True)
    engine = Stylizer(generator, meta, translator=translate)
    items = sketches()
    truths = {k: apply_style(v, a.style, 6.0, 0) for k, v in items.items()}
    results: dict = {"ckpt": a.ckpt, "style": a.style, "variants": {}}
    pictures = {}
    for name in a.variants:
        settings = dataclasses.replace(QuiltSettings(), **VARIANTS[name])
        cut = round(settings.paste_keep * (settings.strip or settings.overlap))
        per_item = {}
        for stem, ink in items.items():
            res = engine.stylize_ink(ink, settings)
            per_item[stem] = score(res.styled, ink, truths[stem], res, cut)
            if stem == "lines":
                pictures[name] = res.styled
        truth_profile = np.mean(
            [
                seam_profile(truths[s], v["stride"], tuple(v["origin"]))
                for s, v in per_item.items()
            ],
            axis=0,
        )
        profile = np.mean([v["profile"] for v in per_item.values()], axis=0)
        errors = np.mean([v["error_profile"] for v in per_item.values()], axis=0)
        results["variants"][name] = {
            "settings": VARIANTS[name],
            "profile": profile.round(5).tolist(),
            "error_profile": errors.round(5).tolist(),
            # worst phase of the error to the truth over its median: knots per patch
            "error_peak": profile_peak(errors),
            "error_peak_phase": int(np.argmax(errors)),
            "error_mean": float(errors.mean()),
            "profile_peak": profile_peak(profile),
            "peak_phase": int(np.argmax(profile)),
            "truth_profile_peak": profile_peak(truth_profile),
            # steps the output adds over the ground truth's at its worst phase, in units of
            # the truth's median step: knots at a fixed place of every patch
            "excess": seam_excess(profile, truth_profile),
            **{
                k: float(np.mean([v[k] for v in per_item.values()]))
                for k in ("seams", "gt_ssim", "spurious")
            },
        }
        r = results["variants"][name]
        print(
            f"{name:18s} err peak {r['error_peak']:.2f} @{r['error_peak_phase']:2d} "
            f"mean {r['error_mean']:.4f} | excess {r['excess']:.2f} peak {r['profile_peak']:.2f} "
            f"@phase {r['peak_phase']:2d} "
            f"(truth {r['truth_profile_peak']:.2f}) seams {r['seams']:.3f} "
            f"ssim {r['gt_ssim']:.3f} spurious {r['spurious']:.4f}",
            flush=True,
        )
    results["truth_profile"] = truth_profile.round(5).tolist()
    tag = f"_{a.tag}" if a.tag else ""
    (out / f"results_{a.style}{tag}.json").write_text(json.dumps(results, indent=1))
    plot(results, out / f"profile_{a.style}{tag}.png")
    detail(pictures, truths["lines"], out / f"detail_{a.style}{tag}.png")
    for name in ("profile", "detail"):  # the figures carry the commit and this command
        stamp_png(out / f"{name}_{a.style}{tag}.png", command_line(MODULE, argv))


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    for name, r in results["variants"].items():
        ax.plot(r["profile"], label=f"{name} ({r['profile_peak']:.2f})")
    ax.plot(results["truth_profile"], "k--", label="ground truth")
    ax.set_xlabel("grid phase (px from the patch edge; stride 48)")
    ax.set_ylabel("mean oriented step")
    ax.legend(fontsize=7)
    ax.set_title(f"{results['style']}: step profile over the patch grid")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def detail(pictures: dict[str, np.ndarray], truth: np.ndarray, path: Path) -> None:
    """The lines sheet: ground truth and each variant side by side (crop of the centre)."""
    from PIL import Image, ImageDraw

    tiles = [("ground truth", truth), *pictures.items()]
    h, w = truth.shape[1:]
    crop = (slice(h // 4, 3 * h // 4), slice(w // 4, 3 * w // 4))
    cells = []
    for label, img in tiles:
        g = (255 - np.clip(img[0][crop], 0, 1) * 255).astype(np.uint8)
        im = Image.fromarray(g).resize((g.shape[1] * 2, g.shape[0] * 2), Image.NEAREST)
        ImageDraw.Draw(im).text((4, 4), label, fill=0)
        cells.append(im)
    sheet = Image.new("L", (sum(c.width + 4 for c in cells), cells[0].height), 128)
    x = 0
    for c in cells:
        sheet.paste(c, (x, 0))
        x += c.width + 4
    sheet.save(path)


if __name__ == "__main__":
    main()
