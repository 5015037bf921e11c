"""The paper's ablations as one table of weight-free metrics, on built-in procedural styles.

    .venv/bin/python -m experiments.quality.paper_table.run [--styles double hatched] [--steps 300]
        [--sketches house flower spiral cat] [--out experiments/quality/paper_table]

For every style, five ST networks are trained with the package's own ``train(cfg)`` on a
Hydra-composed ``conf/train.yaml`` + ``experiment=demo`` (small CPU networks; the exact
``python -m sketchpatch.train ...`` command of each is printed and stored), or loaded when
``<runs>/<style>/<training>/checkpoints/last.ckpt`` exists with the same overrides:

* the four loss sets of the ablation (paper Fig. 5): ``recon``, ``recon_disc``,
  ``recon_blur``, ``full``, trained on hybrids (``data.hybrid.rule=reference``);
* ``full`` without hybrids (``data.hybrid.rule=none``: plain -> styled patch pairs only).

Each network then restyles a fixed set of test sketches (``sample_sketches``) and every
output is scored against the plain sketch, the style's exemplar and the ground truth
``apply_style(sketch, style)``. Rows (cells):

* loss: the four loss sets, BFS quilting;
* order: the ``full`` network quilted in raster, BFS and BFS-on-max-overlap-tree order;
* hybrids: trained with / without hybrids x stylized by quilting / by independent
  non-overlapping patches (each patch translated from its plain content alone);
* reference rows: the ground truth itself and the plain input, scored the same way (their
  seam values, on the quilting grid and on the 64 px tile grid, are the seamless floor).

Quilting uses the stylize defaults (``conf/stylize.yaml``: overlap 16, pad 40, margins,
wavefront batches) in fp32. Wavefront timing: the ``full`` network on each sketch, one patch
per forward vs wavefront batches, fp32 and bf16 autocast.

Writes ``results.json``, ``results.md`` and ``contact_<style>_<group>.png`` into ``--out``,
and copies of every image the sheets show into ``<out>/outputs/<style>/<cell>/<sketch>.png``;
checkpoints, mined patches and every output PNG go under ``--runs`` (default ``<out>/runs``).
``--sheets`` redraws the contact sheets from those copies, training nothing (what ``make
figures`` runs); ``--sheets --collect`` first refreshes the copies from ``--runs``.
Images are ``float32 (C, H, W)`` ink in [0, 1] (ink = 1) throughout.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import shlex
import shutil
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from experiments.common import ROOT, command_line, fmt, git_commit, stamp_png
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf

from sketchpatch.app.configs import register_configs
from sketchpatch.app.methods import load_st_generator
from sketchpatch.app.methods import quilt_settings as settings_of
from sketchpatch.baselines.patchwise import translate_tiles
from sketchpatch.data import io
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, sample_sketches
from sketchpatch.data.style_source import load_exemplars
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.metrics import score_all
from sketchpatch.evaluation.report import mean_metrics, read_ink_as_is
from sketchpatch.evaluation.tables import finite_or_none
from sketchpatch.imaging.ink import INK_THRESHOLD, ink_bbox
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.stylizer import Stylizer
from sketchpatch.inference.translator import torch_translator
from sketchpatch.quilting.grid import build_canvas
from sketchpatch.quilting.quilt import Translator
from sketchpatch.runtime.config_utils import CONFIG_DIR
from sketchpatch.train import train

MODULE = "experiments.quality.paper_table.run"
# Trainings per style: the loss set (conf/loss/) and the hybrid rule (conf/data/ hybrid.rule).
TRAININGS: dict[str, dict[str, str]] = {
    "recon": {"loss": "recon", "hybrid": "reference"},
    "recon_disc": {"loss": "recon_disc", "hybrid": "reference"},
    "recon_blur": {"loss": "recon_blur", "hybrid": "reference"},
    "full": {"loss": "full", "hybrid": "reference"},
    "full_nohybrid": {"loss": "full", "hybrid": "none"},
}
# Loss sets with a discriminator: Lightning counts G and D optimiser steps, 2 per batch.
WITH_DISC = {"recon_disc", "full"}


@dataclass(frozen=True)
class Cell:
    """One way of producing an output: a training, an order, a method."""

    key: str
    label: str
    training: str | None  # a TRAININGS key; None for the reference rows
    order: str = "bfs"
    method: str = "quilt"  # quilt | independent | truth | input
    grid: str = "quilt"  # seam grid of truth / input rows: quilt (stride 48) | tiles (64)


CELLS: dict[str, Cell] = {
    c.key: c
    for c in (
        Cell("recon", "recon (L1)", "recon"),
        Cell("recon_disc", "recon + disc", "recon_disc"),
        Cell("recon_blur", "recon + blur", "recon_blur"),
        Cell("full", "full (recon + disc + blur)", "full"),
        Cell("full_raster", "full, raster order", "full", order="raster"),
        Cell("full_bfs_mst", "full, bfs_mst order", "full", order="bfs_mst"),
        Cell("full_indep", "hybrids, independent patches", "full", method="independent"),
        Cell("nohyb", "no hybrids, quilting", "full_nohybrid"),
        Cell(
            "nohyb_indep", "no hybrids, independent patches", "full_nohybrid", "bfs", "independent"
        ),
        Cell("truth", "ground truth (apply_style)", None, method="truth"),
        Cell(
            "truth_tiles",
            "ground truth, seams on the tile grid",
            None,
            method="truth",
            grid="tiles",
        ),
        Cell("input", "plain input", None, method="input"),
        Cell(
            "input_tiles",
            "plain input, seams on the tile grid",
            None,
            method="input",
            grid="tiles",
        ),
    )
}
# Table sections: (title, cell keys). "full" (hybrids, BFS quilting) appears in all three.
GROUPS: dict[str, tuple[str, list[str]]] = {
    "loss": (
        "Loss sets (paper Fig. 5), BFS quilting",
        ["recon", "recon_disc", "recon_blur", "full"],
    ),
    "order": ("Traversal order, full loss", ["full_raster", "full", "full_bfs_mst"]),
    "hybrids": (
        "Hybrids in training x quilting at inference, full loss",
        ["full", "full_indep", "nohyb", "nohyb_indep"],
    ),
    "reference": (
        "Reference rows (seamless images: the seam metric's floor on each grid)",
        ["truth", "truth_tiles", "input", "input_tiles"],
    ),
}
SHOWN = [k for k in CELLS if not k.endswith("_tiles")]  # the *_tiles cells repeat input/truth
# (metric key, column header) of the Markdown tables.
COLUMNS = [
    ("seam_visibility", "seams (1 = none)"),
    ("content_score", "content ↑"),
    ("content_spurious", "spurious ↓"),
    ("style_distance", "style dist ↓"),
    ("gt_blur_l1", "GT blur-L1 ↓"),
    ("gt_ssim", "GT SSIM ↑"),
]


# --------------------------------------------------------------------------- configs


def _compose(name: str, overrides: list[str]) -> DictConfig:
    register_configs()  # the code's defaults as config nodes
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose(name, overrides=overrides)


def train_overrides(style: str, training: str, args: argparse.Namespace) -> list[str]:
    """Hydra overrides of ``conf/train.yaml`` for one training (without the paths).

    ``--steps`` counts batches; ``trainer.max_steps`` counts optimiser steps (2 per batch
    with a discriminator), so that every loss set sees the same number of batches. The
    learning rate is constant for the first 3/4 of the batches and decays linearly to 0 in
    the last 1/4 (as ``experiment=demo``: 300 + 100).
    """
    spec = TRAININGS[training]
    batches = int(args.steps)
    n_constant = round(0.75 * batches)
    per_batch = 2 if spec["loss"] in WITH_DISC else 1
    return [
        f"style={style}",
        "experiment=demo",
        f"loss={spec['loss']}",
        f"data.hybrid.rule={spec['hybrid']}",
        f"style.size={args.exemplar_size}",
        f"model.generator.ngf={args.ngf}",
        f"model.generator.n_blocks={args.n_blocks}",
        f"model.discriminator.ndf={args.ndf}",
        f"data.batch_size={args.batch}",
        f"trainer.precision={args.precision}",
        f"trainer.max_steps={batches * per_batch}",
        f"model.schedule.n_constant={n_constant}",
        f"model.schedule.n_decay={batches - n_constant}",
        f"seed={args.seed}",
        "preview.enabled=false",
        "trainer.enable_progress_bar=false",
    ]


@functools.cache
def quilt_settings(order: str, wavefront: bool = True) -> QuiltSettings:
    """The stylize CLI's settings (``conf/stylize.yaml``) for ``order=<order>``."""
    cfg = _compose(
        "stylize", [f"order={order}", f"wavefront={str(wavefront).lower()}", "ckpt=-", "input=-"]
    )
    return QuiltSettings(**settings_of(cfg))


def _command(overrides: list[str], run_dir: Path, cache_dir: Path) -> str:
    extra = [f"hydra.run.dir={_rel(run_dir)}", f"paths.cache_dir={_rel(cache_dir)}"]
    return shlex.join([".venv/bin/python", "-m", "sketchpatch.train", *overrides, *extra])


def _rel(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def train_or_load(style: str, training: str, args: argparse.Namespace) -> dict[str, Any]:
    """Train one network with ``train(cfg)``, or reuse its checkpoint if the overrides match.

    Returns:
        ``{"checkpoint", "overrides", "command", "seconds", "batches", "global_step",
        "loaded"}``, also stored as ``paper_table_train.json`` in the run folder.
    """
    run_dir = Path(args.runs) / style / training
    cache_dir = Path(args.runs) / "cache"
    overrides = train_overrides(style, training, args)
    record_path = run_dir / "paper_table_train.json"
    ckpt = run_dir / "checkpoints" / "last.ckpt"
    if not args.retrain and ckpt.is_file() and record_path.is_file():
        record = json.loads(record_path.read_text())
        if record.get("overrides") == overrides:
            print(f"[{style}/{training}] reusing {_rel(ckpt)}", flush=True)
            return {**record, "loaded": True}
    if run_dir.exists():
        shutil.rmtree(run_dir)
    command = _command(overrides, run_dir, cache_dir)
    print(f"[{style}/{training}] $ {command}", flush=True)
    cfg = _compose(
        "train", [*overrides, f"paths.output_dir={run_dir}", f"paths.cache_dir={cache_dir}"]
    )
    start = time.perf_counter()
    result = train(cfg)
    seconds = time.perf_counter() - start
    global_step = int(torch.load(result["checkpoint"], weights_only=True)["global_step"])
    record = {
        "checkpoint": _rel(Path(result["checkpoint"])),
        "overrides": overrides,
        "command": command,
        "seconds": seconds,
        "batches": int(args.steps),
        "global_step": global_step,
        "stroke_width": result["stroke_width"],
    }
    record_path.write_text(json.dumps(record, indent=2))
    print(f"[{style}/{training}] trained in {seconds:.0f} s", flush=True)
    return {**record, "loaded": False}


# --------------------------------------------------------------------------- stylization


def tile_origin(sketch: np.ndarray, pad: int = 40) -> tuple[int, int]:
    """``(y, x)`` of the first independent tile (``translate_tiles``): the ink box corner
    minus ``pad`` (``(0, 0)`` for a sketch without ink)."""
    box = ink_bbox(sketch, INK_THRESHOLD)
    return (0, 0) if box is None else (box[0] - pad, box[1] - pad)


def load_translator(ckpt: str | Path, bf16: bool = False) -> tuple[Translator, int]:
    """The generator of an ST checkpoint as a batch translator, and its patch size."""
    path = Path(ckpt) if Path(ckpt).is_absolute() else ROOT / ckpt
    generator, meta, _ = load_st_generator(path)
    translate = torch_translator(
        generator, autocast_dtype=torch.bfloat16 if bf16 else None, channels_last=bf16
    )
    return translate, int(meta["patch_size"])


def stylize_cell(
    cell: Cell, sketch: np.ndarray, truth: np.ndarray, translate: Translator | None, patch: int
) -> tuple[np.ndarray, dict[str, Any]]:
    """The cell's output for one sketch and the seam grid to score it on.

    Returns:
        ``(output (C, H, W) ink, {"stride", "overlap", "origin", "patches"})``.
    """
    settings = quilt_settings(cell.order)
    if cell.method in ("truth", "input"):
        if cell.grid == "quilt":
            grid = build_canvas(sketch, patch, settings.overlap, settings.pad)[1]
            seams = {"stride": grid.stride, "overlap": grid.overlap, "origin": list(grid.origin)}
        else:  # the tiling of the independent patches (translate_tiles)
            seams = {
                "stride": patch,
                "overlap": 0,
                "origin": list(tile_origin(sketch, settings.pad)),
            }
        return (truth if cell.method == "truth" else sketch), {**seams, "patches": 0}
    assert translate is not None
    if cell.method == "independent":
        # the same faint-grey clean-up as the quilting's (where the stylize step has one)
        clean = float(getattr(settings, "clean_paper", 0.0))
        result = translate_tiles(
            sketch, translate, patch, settings.pad, blank_empty=True, clean_level=clean
        )
        origin = list(result.grid.origin) if result.grid is not None else [0, 0]
        return result.styled, {"stride": patch, "overlap": 0, "origin": origin, "patches": None}
    meta = {"channels": sketch.shape[0], "patch_size": patch}
    engine = Stylizer(None, meta, translator=translate)
    result = engine.stylize_ink(sketch, settings)
    grid = result.grid
    return result.styled, {
        "stride": grid.stride,
        "overlap": grid.overlap,
        "origin": list(grid.origin),
        "patches": result.info.translated,
    }


def score(
    output: np.ndarray, sketch: np.ndarray, exemplar: np.ndarray, truth: np.ndarray, grid: dict
) -> dict[str, float]:
    """:func:`score_all` on one output, its sketch, the exemplar and the ground truth."""
    return score_all(
        output,
        sketch,
        exemplar=exemplar,
        truth=truth,
        stride=int(grid["stride"]),
        overlap=int(grid["overlap"]),
        origin=tuple(grid["origin"]),
    )


def time_wavefront(
    ckpt: str, sketch: np.ndarray, repeats: int = 1
) -> dict[str, dict[str, float | int]]:
    """Sequential vs wavefront BFS quilting of one sketch, fp32 and bf16 (best of repeats)."""
    rows: dict[str, dict[str, float | int]] = {}
    outputs: dict[str, np.ndarray] = {}
    for precision in ("fp32", "bf16"):
        translate, patch = load_translator(ckpt, bf16=precision == "bf16")
        meta = {"channels": sketch.shape[0], "patch_size": patch}
        engine = Stylizer(None, meta, translator=translate)
        for wavefront in (False, True):
            settings = quilt_settings("bfs", wavefront=wavefront)
            engine.stylize_ink(sketch, settings)  # warm-up: kernel creation
            best, result = math.inf, None
            for _ in range(repeats):
                t = time.perf_counter()
                result = engine.stylize_ink(sketch, settings)
                best = min(best, time.perf_counter() - t)
            key = f"{'wavefront' if wavefront else 'sequential'}_{precision}"
            outputs[key] = result.styled
            rows[key] = {
                "seconds": best,
                "patches": result.info.translated,
                "forward_calls": result.info.calls,
                "ms_per_patch": 1000 * best / max(result.info.translated, 1),
            }
    for precision in ("fp32", "bf16"):
        diff = np.abs(outputs[f"wavefront_{precision}"] - outputs[f"sequential_{precision}"])
        rows[f"wavefront_{precision}"]["max_abs_diff_vs_sequential"] = float(diff.max())
        rows[f"wavefront_{precision}"]["speedup"] = float(
            rows[f"sequential_{precision}"]["seconds"] / rows[f"wavefront_{precision}"]["seconds"]
        )
    return rows


# --------------------------------------------------------------------------- reports


def markdown_tables(results: dict[str, Any]) -> str:
    """results.md: the run's command and trainings, one table per style (sections = ablation
    groups), the mean over the styles, the wavefront timing."""
    settings, git = results["settings"], results["git"]
    lines: list[str] = [
        "# Paper table (CPU-sized)",
        "",
        f"`{results['command']}` at commit `{git['commit']}`"
        + (" (with uncommitted changes)" if git.get("dirty") else "")
        + f"; {results['seconds']:.0f} s wall.",
        "",
        f"ST networks: ResNet ngf {settings['ngf']} x {settings['n_blocks']} blocks, PatchGAN "
        f"ndf {settings['ndf']}, batch {settings['batch']}, {settings['precision']}, "
        f"{settings['steps']} batches each, {settings['threads']} torch thread(s); exemplars "
        f"{settings['exemplar_size']} px, test sketches {', '.join(results['sketches'])} at "
        f"{settings['sketch_size']} px, stroke {settings['stroke_width']:g} px.",
        "",
        "| style | training | overrides | wall s | batches | optimiser steps | reused |",
        "|---|---|---|---|---|---|---|",
    ]
    for style, per in results["trainings"].items():
        for name, rec in per.items():
            spec = TRAININGS[name]
            lines.append(
                f"| {style} | {name} | loss={spec['loss']} data.hybrid.rule={spec['hybrid']} | "
                f"{rec['seconds']:.0f} | {rec['batches']} | {rec['global_step']} | "
                f"{'yes' if rec.get('loaded') else 'no'} |"
            )
    lines.append("")
    header = "| cell | " + " | ".join(h for _, h in COLUMNS) + " |"
    rule = "|---" * (len(COLUMNS) + 1) + "|"

    def table(metrics: dict[str, dict[str, float]]) -> None:
        lines.extend([header, rule])
        for group, (title, keys) in GROUPS.items():
            lines.append(f"| **{group}**: {title} |" + " |" * len(COLUMNS))
            for key in keys:
                m = metrics[key]
                cells = " | ".join(fmt(m.get(k)) for k, _ in COLUMNS)
                lines.append(f"| {CELLS[key].label} | {cells} |")
        lines.append("")

    styles = list(results["metrics"])
    for style in styles:
        lines += [f"### Style `{style}` (mean over {len(results['sketches'])} sketches)", ""]
        table({k: v["mean"] for k, v in results["metrics"][style].items()})
    if len(styles) > 1:
        lines += [f"### Mean over the styles ({', '.join(styles)})", ""]
        table(results["mean_over_styles"])
    lines += [
        "### Wavefront timing (full network, BFS quilting, "
        f"{settings['threads']} thread(s), best of {settings['timing_repeats']})",
        "",
        "| style | sketch | patches | sequential fp32 s | wavefront fp32 s | x | max diff "
        "| sequential bf16 s | wavefront bf16 s | x | max diff |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for style, per_sketch in results["timing"].items():
        for name, t in per_sketch.items():
            sf, wf = t["sequential_fp32"], t["wavefront_fp32"]
            sb, wb = t["sequential_bf16"], t["wavefront_bf16"]
            lines.append(
                f"| {style} | {name} | {sf['patches']} ({wf['forward_calls']} batches) | "
                f"{sf['seconds']:.2f} | {wf['seconds']:.2f} | {wf['speedup']:.1f} | "
                f"{wf['max_abs_diff_vs_sequential']:.1e} | {sb['seconds']:.2f} | "
                f"{wb['seconds']:.2f} | {wb['speedup']:.1f} | "
                f"{wb['max_abs_diff_vs_sequential']:.1e} |"
            )
    lines += [
        "",
        "Metrics (`sketchpatch.evaluation.metrics`): seams = step strength on the patch seams "
        "over elsewhere (about 1 when seams are invisible; measured on each output's own grid: "
        "stride 48 / cut 8 for quilting, stride 64 / cut 0 for independent patches); content = "
        "sketch-skeleton coverage x (1 - spurious ink); style dist = sliced Wasserstein "
        "distance of 8 px ink patches to the exemplar's; GT = ground truth "
        "`apply_style(sketch, style)`: L1 of the Gaussian-blurred (sigma 2) images and SSIM.",
        "",
    ]
    return "\n".join(lines)


def zoom_window(sketch: np.ndarray, size: int = 128) -> tuple[slice, slice]:
    """A ``size x size`` window centred on the sketch's ink box (clipped to the image)."""
    box = ink_bbox(sketch, INK_THRESHOLD) or (0, 0, *sketch.shape[1:])
    h, w = sketch.shape[1:]
    cy, cx = (box[0] + box[2]) // 2, (box[1] + box[3]) // 2
    y0 = min(max(cy - size // 2, 0), max(h - size, 0))
    x0 = min(max(cx - size // 2, 0), max(w - size, 0))
    return slice(y0, y0 + size), slice(x0, x0 + size)


def write_contact_sheets(
    images: dict[str, dict[str, dict[str, np.ndarray]]], out: Path, cell: int
) -> list[str]:
    """``contact_<style>_<group>.png``: rows = input, ground truth and the group's cells;
    ``contact_<style>_zoom.png``: every cell's centre ``cell/2`` px window at 2x (seams)."""
    written = []
    for style, per_cell in images.items():
        sketches = list(per_cell["input"])
        keys = SHOWN
        windows = {s: zoom_window(per_cell["input"][s], cell // 2) for s in sketches}
        rows = [[per_cell[k][s][(slice(None), *windows[s])] for s in sketches] for k in keys]
        path = out / f"contact_{style}_zoom.png"
        contact_sheet(rows, [CELLS[k].label for k in keys], path, columns=sketches, cell=cell)
        written.append(path.name)
        for group, (_, keys) in GROUPS.items():
            if group == "reference":
                continue
            keys = ["input", "truth", *keys]
            rows = [[per_cell[k][s] for s in sketches] for k in keys]
            labels = [CELLS[k].label for k in keys]
            path = out / f"contact_{style}_{group}.png"
            contact_sheet(rows, labels, path, columns=sketches, cell=cell)
            written.append(path.name)
    return written


COPIES = "outputs"  # <out>/outputs/<style>/<cell>/<sketch>.png: what the sheets show


def collect(runs: Path, out: Path, styles: list[str], sketches: list[str]) -> int:
    """Copy each cell's outputs of ``runs/<style>/outputs/`` into ``out/outputs/``; how many."""
    count = 0
    for style in styles:
        for key in SHOWN:
            for name in sketches:
                source = runs / style / "outputs" / key / f"{name}.png"
                target = out / COPIES / style / key / f"{name}.png"
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(source, target)
                count += 1
    return count


def load_copies(
    out: Path, styles: list[str], sketches: list[str]
) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """The committed copies as ``write_contact_sheets`` takes them: style -> cell -> sketch ->
    ``float32 (1, H, W)`` ink in [0, 1]."""
    folder = out / COPIES
    missing = [
        f"{s}/{k}/{n}.png"
        for s in styles
        for k in SHOWN
        for n in sketches
        if not (folder / s / k / f"{n}.png").is_file()
    ]
    if missing:
        raise SystemExit(
            f"{folder}: {len(missing)} copies missing (first: {missing[0]}); "
            "run with --sheets --collect while the run's --runs folder exists"
        )
    return {
        s: {k: {n: read_ink_as_is(folder / s / k / f"{n}.png") for n in sketches} for k in SHOWN}
        for s in styles
    }


def redraw_sheets(args: argparse.Namespace, argv: list[str] | None) -> dict[str, Any]:
    """``--sheets``: the contact sheets from the copies (``--collect``: copied from ``--runs``
    first), for the styles, sketches and cell size that ``results.json`` records; returns
    that record."""
    out = Path(args.out)
    results = json.loads((out / "results.json").read_text())
    styles = list(results["metrics"])
    sketches = list(results["sketches"])
    if args.collect:
        count = collect(Path(args.runs), out, styles, sketches)
        print(f"copied {count} images into {out / COPIES}")
    cell = int(results["settings"].get("cell", args.cell))
    written = write_contact_sheets(load_copies(out, styles, sketches), out, cell)
    for name in written:
        stamp_png(out / name, command_line(MODULE, argv))
    print(f"redrew {len(written)} contact sheets in {out}")
    return results


# --------------------------------------------------------------------------- main


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The CLI flags (CPU-sized defaults)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--styles", nargs="+", default=["double", "hatched"], choices=STYLE_NAMES)
    p.add_argument(
        "--sketches", nargs="+", default=["house", "flower", "spiral", "cat"],
        help="names from sketchpatch.data.procedural.sample_sketches",
    )  # fmt: skip
    p.add_argument("--sketch-size", type=int, default=384, help="sample_sketches size, px")
    p.add_argument("--stroke-width", type=float, default=6.0, help="test sketch stroke, px")
    p.add_argument("--exemplar-size", type=int, default=384, help="style.size, px")
    p.add_argument("--steps", type=int, default=300, help="training batches per network")
    p.add_argument("--ngf", type=int, default=16)
    p.add_argument("--n-blocks", type=int, default=3)
    p.add_argument("--ndf", type=int, default=16)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument(
        "--precision", default="auto", help="trainer.precision (auto: bf16 where native)"
    )
    p.add_argument("--threads", type=int, default=1, help="torch threads (1 on a busy CPU)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timing-repeats", type=int, default=1)
    p.add_argument("--no-timing", action="store_true", help="skip the wavefront timing")
    p.add_argument("--retrain", action="store_true", help="ignore existing checkpoints")
    p.add_argument("--cell", type=int, default=256, help="contact sheet cell, px")
    p.add_argument("--out", default="experiments/quality/paper_table", help="reports folder")
    p.add_argument("--runs", default=None, help="checkpoints and outputs (<out>/runs)")
    p.add_argument(
        "--report-only", action="store_true", help="rewrite results.md from results.json"
    )
    p.add_argument(
        "--sheets", action="store_true", help="redraw the contact sheets from <out>/outputs/"
    )
    p.add_argument(
        "--collect", action="store_true", help="with --sheets: copy the images from --runs first"
    )
    args = p.parse_args(argv)
    args.runs = args.runs or str(Path(args.out) / "runs")
    return args


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Train or load, stylize, score, and write the reports; returns ``results.json``'s dict."""
    args = parse_args(argv)
    if args.report_only:
        results = json.loads((Path(args.out) / "results.json").read_text())
        (Path(args.out) / "results.md").write_text(markdown_tables(results))
        return results
    if args.sheets:
        return redraw_sheets(args, argv)
    git_start = git_commit()
    torch.set_num_threads(args.threads)
    start = time.perf_counter()
    out, runs = Path(args.out), Path(args.runs)
    out.mkdir(parents=True, exist_ok=True)
    sketches_all = sample_sketches(size=args.sketch_size, stroke_width=args.stroke_width)
    unknown = [s for s in args.sketches if s not in sketches_all]
    if unknown:
        raise SystemExit(f"unknown sketch(es) {unknown}: choose from {list(sketches_all)}")
    sketches = {name: sketches_all[name] for name in args.sketches}
    trainings: dict[str, dict[str, Any]] = {}
    metrics: dict[str, dict[str, Any]] = {}
    timing: dict[str, dict[str, Any]] = {}
    images: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for style in args.styles:
        trainings[style] = {t: train_or_load(style, t, args) for t in TRAININGS}
        style_cfg = _compose(
            "train", train_overrides(style, "full", args) + ["paths.output_dir=-"]
        )
        exemplar = load_exemplars(OmegaConf.to_container(style_cfg.style, resolve=True)).styled[0]
        io.write_ink(runs / style / "exemplar.png", exemplar)
        truths = {
            name: apply_style(
                ink, style, stroke_width=args.stroke_width, seed=int(style_cfg.style.seed)
            )
            for name, ink in sketches.items()
        }
        translators = {
            t: load_translator(rec["checkpoint"]) for t, rec in trainings[style].items()
        }
        metrics[style], images[style] = {}, {}
        for key, cell in CELLS.items():
            translate, patch = translators[cell.training] if cell.training else (None, 64)
            per_sketch, images[style][key] = {}, {}
            for name, sketch in sketches.items():
                t = time.perf_counter()
                output, grid = stylize_cell(cell, sketch, truths[name], translate, patch)
                seconds = time.perf_counter() - t
                io.write_ink(runs / style / "outputs" / key / f"{name}.png", output)
                images[style][key][name] = output
                per_sketch[name] = {
                    "metrics": score(output, sketch, exemplar, truths[name], grid),
                    "grid": grid,
                    "seconds": seconds,
                }
            metrics[style][key] = {
                "per_sketch": per_sketch,
                "mean": mean_metrics([v["metrics"] for v in per_sketch.values()]),
            }
            m = metrics[style][key]["mean"]
            print(
                f"[{style}] {cell.label:34s} seams {m['seam_visibility']:.2f}  "
                f"content {m['content_score']:.3f}  style {m['style_distance']:.3f}  "
                f"gt-L1 {m['gt_blur_l1']:.4f}  ssim {m['gt_ssim']:.3f}",
                flush=True,
            )
        if not args.no_timing:
            ckpt = trainings[style]["full"]["checkpoint"]
            timing[style] = {
                name: time_wavefront(ckpt, sketch, args.timing_repeats)
                for name, sketch in sketches.items()
            }
    mean_over_styles = {
        key: mean_metrics([metrics[s][key]["mean"] for s in args.styles]) for key in CELLS
    }
    results = {
        "command": shlex.join(
            [
                ".venv/bin/python",
                "-m",
                "experiments.quality.paper_table.run",
                *(argv or sys.argv[1:]),
            ]
        ),
        "git": git_start,
        "git_at_end": git_commit(),
        "settings": {k: v for k, v in vars(args).items()},
        "machine": {"torch": torch.__version__, "threads": torch.get_num_threads()},
        "sketches": list(sketches),
        "cells": {k: asdict(c) for k, c in CELLS.items()},
        "groups": {g: {"title": t, "cells": keys} for g, (t, keys) in GROUPS.items()},
        "trainings": trainings,
        "metrics": metrics,
        "mean_over_styles": mean_over_styles,
        "timing": timing,
    }
    collect(runs, out, args.styles, list(sketches))
    results["contact_sheets"] = write_contact_sheets(images, out, args.cell)
    for name in results["contact_sheets"]:  # the sheets carry the commit and this command
        stamp_png(out / name, command_line(MODULE, argv))
    results["seconds"] = time.perf_counter() - start
    (out / "results.json").write_text(json.dumps(finite_or_none(results), indent=2))
    (out / "results.md").write_text(markdown_tables(results))
    print(
        f"wrote results.json, results.md and {len(results['contact_sheets'])} contact sheets "
        f"into {out} in {results['seconds']:.0f} s"
    )
    return results


if __name__ == "__main__":
    main()
