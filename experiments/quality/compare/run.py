"""Compare SketchPatch with the paper's baselines on one style (paper Sec. 4.2, Fig. 9).

    .venv/bin/python -m experiments.quality.compare.run --style double \\
        --samples flower house cat word \\
        [--work outputs/compare/double] [--record experiments/quality/compare] [CPU-size flags]

For a built-in procedural style (or ``--sketches DIR`` of your own plain sketches) it trains
what each method needs, stylizes the sketches with every available method, scores them with
:mod:`sketchpatch.evaluation` and writes, into ``--record``:

* ``grid.png``: sketches in rows; input, ground truth and the methods in columns;
* ``metrics.md`` / ``metrics.json``: mean metrics per method and per-sketch values;
* ``commands.sh``: every command that ran, in order (each stage is an ordinary command line).

Methods: ``st`` (SketchPatch), ``pix2pix`` (ST network trained without hybrids, independent
patches), ``pbcg`` (patch CycleGAN, independent patches), ``fscg`` (full-sketch CycleGAN),
``image_analogies`` (A / A' = the style's plain / styled training exemplar) and ``nst``
(Gatys et al.; only with ``--nst-weights`` pointing at local VGG-19 weights, otherwise its
one-line "unavailable" error is recorded). Metrics: seam visibility on each method's own
patch grid (for the whole-image methods on the ST grid of the same sketch, as a reference),
content coverage / spurious ink, style distance to the styled exemplar and, for procedural
styles, blurred L1 and SSIM to the ground truth.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from experiments.common import ROOT, command_line, commit_line, fmt, stamp_png
from omegaconf import OmegaConf

from sketchpatch.data.io import write_ink
from sketchpatch.data.procedural import STYLE_NAMES, apply_style, paired_exemplar, sample_sketches
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.report import grid_on, load_run, score_run
from sketchpatch.evaluation.tables import write_json
from sketchpatch.inference.sketch import detached_reach
from sketchpatch.quilting.cleanup import CLEAN_PAPER, clean_paper, drop_detached

MODULE = "experiments.quality.compare.run"
METHODS = ("st", "pix2pix", "pbcg", "fscg", "image_analogies", "gpdm", "nst")
TITLES = {
    "st": "SketchPatch (ST)",
    "pix2pix": "pix2pix patches",
    "pbcg": "PBCG",
    "fscg": "FSCG",
    "image_analogies": "Image Analogies",
    "gpdm": "GPDM",
    "nst": "Gatys NST",
}
# the training overrides of the ST variant with a clean raw output, chosen on the validation
# split (experiments/quality/clean_raw): paper beyond the style's reach
CLEAN_RAW = ("net.generator.reach=auto",)
SHOWN = (
    "seam_visibility",
    "seam_peak",
    "seam_excess",
    "content_score",
    "content_spurious",
    "style_distance",
    "gt_blur_l1",
    "gt_ssim",
)


class Runner:
    """Runs stage commands (printed, recorded, timed); stops the comparison on failure."""

    def __init__(self, threads: int = 0) -> None:
        self.commands: list[str] = []
        self.seconds: dict[str, float] = {}  # wall clock (includes waiting for a busy CPU)
        self.cpu_seconds: dict[str, float] = {}  # user + system CPU time of the stage
        self.env = dict(os.environ)
        if threads > 0:  # torch reads it at start-up
            self.env["OMP_NUM_THREADS"] = str(threads)
        self.prefix = f"OMP_NUM_THREADS={threads} " if threads > 0 else ""

    def __call__(
        self, label: str, args: list[str], check: bool = True
    ) -> subprocess.CompletedProcess:
        """Run ``args``; with ``check`` stop on failure, else capture and return the output."""
        line = shlex.join(args)
        print(f"\n[{label}] $ {line}", flush=True)
        self.commands.append(f"# {label}\n{self.prefix}{line}")
        start, cpu = time.perf_counter(), _children_cpu()
        proc = subprocess.run(args, capture_output=not check, text=True, env=self.env)
        self.seconds[label] = round(time.perf_counter() - start, 1)
        self.cpu_seconds[label] = round(_children_cpu() - cpu, 1)
        if check and proc.returncode != 0:
            raise SystemExit(f"{label} failed (exit {proc.returncode})")
        return proc


def _children_cpu() -> float:
    """User + system CPU seconds of all finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _py(module: str) -> list[str]:
    return [sys.executable, "-m", module]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line flags: style, sketches, methods, folders and the CPU-sized settings."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--style", default="double", choices=STYLE_NAMES)
    p.add_argument("--samples", nargs="+", default=["flower", "house", "cat", "word"])
    p.add_argument("--sketches", default=None, help="folder of plain sketches (instead)")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--work", default="outputs/compare", help="checkpoints and outputs")
    p.add_argument(
        "--record", default="experiments/quality/compare", help="grid, metrics, commands"
    )
    p.add_argument("--size", type=int, default=384, help="exemplar and sample sketch size")
    p.add_argument("--stroke-width", type=float, default=6.0)
    # ST and pix2pix (python -m sketchpatch.train)
    p.add_argument("--steps", type=int, default=300, help="ST / pix2pix batches")
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--ngf", type=int, default=16)
    p.add_argument("--n-blocks", type=int, default=3)
    p.add_argument("--rotation-step", type=float, default=15.0, help="mining (degrees)")
    p.add_argument("--mining-stride", type=int, default=12)
    # patch CycleGAN (PBCG)
    p.add_argument("--cg-steps", type=int, default=300, help="patch CycleGAN batches")
    p.add_argument("--cg-batch", type=int, default=16)
    # full-sketch CycleGAN
    p.add_argument("--fscg-steps", type=int, default=300, help="FSCG batches")
    p.add_argument("--fscg-batch", type=int, default=4)
    p.add_argument("--fscg-resolution", type=int, default=128)
    p.add_argument("--fscg-rotation-step", type=float, default=10.0)
    # Image Analogies / NST
    p.add_argument("--ia-levels", type=int, default=3)
    p.add_argument(
        "--st-ckpt", default=None, help="an ST checkpoint to use instead of training one"
    )
    p.add_argument(
        "--reuse",
        action="store_true",
        help="keep finished stages of an earlier run in --work (checkpoints, stylized folders)",
    )
    p.add_argument(
        "--cleanup",
        default="none",
        choices=["none", "st", "all"],
        help="none: every method without clean-up (ST's paper and stray-fragment clean-ups "
        "off, like the baselines, which have none); st: ST with its default clean-ups; all: "
        "every method's output through ST's two clean-ups (the same for all)",
    )
    p.add_argument("--nst-weights", default=None, help="local VGG-19 state dict (torchvision)")
    p.add_argument("--nst-steps", type=int, default=200)
    p.add_argument("--precision", default="bf16-mixed", choices=["bf16-mixed", "32-true"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--threads",
        type=int,
        default=1,
        help="torch threads per stage (0: torch's default); on a busy 2-core CPU two threads "
        "spin-wait on each other and run small nets many times slower than one",
    )
    return p.parse_args(argv)


def _schedule(prefix: str, steps: int) -> list[str]:
    """Constant learning rate for 3/4 of the batches, then linear decay to 0 (in batches)."""
    n_constant = (3 * steps) // 4
    return [
        f"{prefix}.schedule.unit=step",
        f"{prefix}.schedule.n_constant={n_constant}",
        f"{prefix}.schedule.n_decay={steps - n_constant}",
    ]


def _net(prefix: str, a: argparse.Namespace) -> list[str]:
    return [
        f"{prefix}.generator.ngf={a.ngf}",
        f"{prefix}.generator.n_blocks={a.n_blocks}",
        f"{prefix}.discriminator.ndf={a.ngf}",
    ]


def common_train(a: argparse.Namespace, work: Path) -> list[str]:
    """Overrides shared by every training command."""
    return [
        f"style={a.style}",
        f"style.size={a.size}",
        f"style.stroke_width={a.stroke_width}",
        "experiment=demo",
        f"seed={a.seed}",
        f"data.mining.rotation_step={a.rotation_step}",
        f"data.mining.stride={a.mining_stride}",
        f"trainer.precision={a.precision}",
        "trainer.enable_progress_bar=false",
        f"paths.cache_dir={work / 'cache'}",
    ]


def train_commands(a: argparse.Namespace, work: Path) -> dict[str, tuple[list[str], Path]]:
    """Training command and resulting checkpoint of each method that needs one."""
    common = common_train(a, work)
    st_args = [
        *common,
        *_net("model", a),
        *_schedule("model", a.steps),
        f"data.batch_size={a.batch}",
        f"trainer.max_steps={2 * a.steps}",  # G and D steps both count
        "preview.enabled=false",
    ]
    out: dict[str, tuple[list[str], Path]] = {}
    variants = (
        ("st", []),
        ("pix2pix", ["data.hybrid.rule=none"]),
        ("st_clean", list(CLEAN_RAW)),
    )
    for name, extra in variants:
        run_dir = work / "train" / name
        out[name] = (
            [*_py("sketchpatch.train"), *st_args, *extra, f"hydra.run.dir={run_dir}"],
            run_dir / "checkpoints" / "last.ckpt",
        )
    pbcg_dir = work / "train" / "pbcg"
    out["pbcg"] = (
        [
            *_py("sketchpatch.train_baseline"),
            "baseline=pbcg",
            *common,
            *_net("pairing.model", a),
            *_schedule("pairing.model", a.cg_steps),
            f"pairing.batch_size={a.cg_batch}",
            f"++pairing.trainer.max_steps={2 * a.cg_steps}",
            "pairing.trainer.max_epochs=1000",
            f"hydra.run.dir={pbcg_dir}",
        ],
        pbcg_dir / "checkpoint.txt",
    )
    fscg_dir = work / "train" / "fscg"
    out["fscg"] = (
        [
            *_py("sketchpatch.train_baseline"),
            "baseline=fscg",
            *common,
            *_net("fscg.model", a),
            *_schedule("fscg.model", a.fscg_steps),
            f"fscg.resolution={a.fscg_resolution}",
            f"fscg.rotation_step={a.fscg_rotation_step}",
            f"fscg.batch_size={a.fscg_batch}",
            f"fscg.trainer.max_steps={2 * a.fscg_steps}",
            "fscg.trainer.max_epochs=1000",
            f"hydra.run.dir={fscg_dir}",
        ],
        fscg_dir / "checkpoints" / "last.ckpt",
    )
    return out


def prepare_inputs(a: argparse.Namespace, work: Path) -> tuple[Path, Path, Path, Path | None]:
    """Sketches, exemplar files and (procedural styles) ground truths under ``work``.

    Returns:
        ``(sketch folder, styled exemplar, plain exemplar, truth folder or None)``.
    """
    from sketchpatch.data import io

    sketches = work / "sketches"
    if a.sketches:
        paths = io.list_images(a.sketches, io.SKETCH_SUFFIXES)
        images = {p.stem: io.read_sketch(p) for p in paths}
    else:
        drawn = sample_sketches(size=a.size, stroke_width=a.stroke_width)
        images = {name: drawn[name] for name in a.samples}
    for stem, ink in images.items():
        write_ink(sketches / f"{stem}.png", ink)
    styled, plain = paired_exemplar(a.style, a.size, a.stroke_width, a.seed)
    write_ink(work / "exemplar" / "styled.png", styled)
    write_ink(work / "exemplar" / "plain.png", plain)
    truth = work / "truth"
    for stem, ink in images.items():
        write_ink(truth / f"{stem}.png", apply_style(ink, a.style, a.stroke_width, a.seed))
    return sketches, work / "exemplar" / "styled.png", work / "exemplar" / "plain.png", truth


def stylize_command(
    method: str, ckpt: Path | None, a: argparse.Namespace, sketches: Path, out: Path, ex: Path
) -> list[str]:
    """The ``python -m sketchpatch.stylize`` command of one method."""
    args = [
        *_py("sketchpatch.stylize"),
        f"method={method}",
        f"input={sketches}",
        f"output={out}",
        f"exemplar={ex}",
        "progress=false",
    ]
    if ckpt is not None:
        args.append(f"ckpt={ckpt}")
    if method in ("st", "pix2pix") and a.cleanup in ("none", "all"):
        args += ["clean_paper=0", "clean_detached=0"]
    if method == "st":
        args.append("order=bfs")
    if method == "gpdm":
        args += [f"gpdm.exemplar.styled={ex}"]
    if method == "image_analogies":
        args += [
            f"image_analogies.exemplar.styled={ex}",
            f"image_analogies.exemplar.plain={ex.with_name('plain.png')}",
            f"image_analogies.levels={a.ia_levels}",
        ]
    if method == "nst":
        args += [
            f"nst.exemplar.builtin={a.style}",
            f"nst.steps={a.nst_steps}",
        ]
        if a.nst_weights:
            args.append(f"nst.weights={a.nst_weights}")
    return args


def cleaned(output: np.ndarray, sketch: np.ndarray, reach: float) -> np.ndarray:
    """ST's two clean-ups (faint ink on paper, ink farther than ``reach`` px from every
    stroke), the same for every method's output."""
    return drop_detached(clean_paper(output, sketch, CLEAN_PAPER), sketch, reach)


def score(
    runs: dict[str, Path],
    exemplar: Path,
    truth: Path | None,
    metrics_cfg: Any,
    cleanup_reach: float | None = None,
) -> dict[str, Any]:
    """Score every method's run folder; whole-image methods use the ST grid of each sketch.
    ``cleanup_reach``: first put every output through ST's clean-ups (faint ink on paper,
    ink farther than this many px from every stroke), the same for every method."""
    style_kwargs = OmegaConf.to_container(metrics_cfg.style, resolve=True)
    style_kwargs["scales"] = tuple(style_kwargs["scales"])
    loaded = {m: load_run(d, exemplar=exemplar, truth=truth) for m, d in runs.items()}
    st_grids: dict[str, dict[str, Any]] = {}
    if "st" in loaded:
        manifest = json.loads((runs["st"] / "manifest.json").read_text())
        for entry in manifest["items"]:
            if entry.get("grid"):
                st_grids[entry["stem"]] = entry["grid"]
    results = {}
    for method, run in loaded.items():
        if cleanup_reach is not None:
            for item in run.items:
                item.output = cleaned(item.output, item.sketch, cleanup_reach)
        manifest = json.loads((runs[method] / "manifest.json").read_text())
        has_grid = {e["stem"]: bool(e.get("grid")) for e in manifest["items"]}
        for item in run.items:
            if not has_grid.get(item.stem) and item.stem in st_grids:
                oy, ox = item.offsets.get("output", [0, 0])
                g = st_grids[item.stem]
                origin = (g["origin"][0] + oy, g["origin"][1] + ox)
                item.grid = grid_on(item.output.shape[1:], g["patch"], g["overlap"], origin)
        results[method] = score_run(
            run, style_kwargs=style_kwargs, sigma=float(metrics_cfg.blur_sigma)
        )
    return {"methods": results, "loaded": loaded}


def write_tables(
    results: dict[str, Any], unavailable: dict[str, str], record: Path, about: dict[str, Any]
) -> str:
    """``metrics.md`` (mean per method, then per sketch) and ``metrics.json``."""
    lines = [f"# Method comparison: style `{about['style']}`", ""]
    lines += [f"- {k}: {v}" for k, v in about.items() if k != "style"]
    lines += ["", "## Mean over the sketches", ""]
    lines.append("| method | " + " | ".join(SHOWN) + " |")
    lines.append("|---|" + "---:|" * len(SHOWN))
    for method, res in results.items():
        mean = res["mean"]
        lines.append(
            f"| {method} | "
            + " | ".join(fmt(mean.get(k), missing="n/a", inf="n/a") for k in SHOWN)
            + " |"
        )
    for method in unavailable:
        lines.append(f"| {method} | " + " | ".join("not run" for _ in SHOWN) + " |")
    lines += [""] + [f"`{method}` not run: {why}" for method, why in unavailable.items()]
    for key in ("gt_blur_l1", "seam_visibility", "seam_excess", "style_distance"):
        stems = [i["stem"] for i in next(iter(results.values()))["items"]]
        lines += ["", f"## {key} per sketch", ""]
        lines.append("| method | " + " | ".join(stems) + " |")
        lines.append("|---|" + "---:|" * len(stems))
        for method, res in results.items():
            vals = {i["stem"]: i["metrics"].get(key) for i in res["items"]}
            lines.append(
                f"| {method} | "
                + " | ".join(fmt(vals.get(s), missing="n/a", inf="n/a") for s in stems)
                + " |"
            )
    lines += [
        "",
        "- `seam_visibility`: step strength on patch seams / elsewhere; 1 = no visible seams "
        "(whole-image methods: measured on the ST grid, a reference); measured at the "
        "reference cut, 8 px into the overlap",
        "- `seam_peak`: the worst grid phase's mean step over the median phase's, wherever "
        "a stitcher cuts; `seam_excess`: steps added over the ground truth's at the worst "
        "phase, in units of the truth's median step (<= 0: no patch-periodic defect)",
        "- `content_score`: skeleton coverage x (1 - spurious ink); higher",
        "- `content_spurious`: share of output ink far from every sketch stroke; lower",
        "- `style_distance`: sliced Wasserstein distance of ink patches to the exemplar; lower",
        "- `gt_blur_l1`, `gt_ssim`: to the procedural ground truth; lower / higher",
    ]
    text = "\n".join(lines) + "\n"
    (record / "metrics.md").write_text(text)
    slim = {
        m: {"mean": r["mean"], "items": {i["stem"]: i["metrics"] for i in r["items"]}}
        for m, r in results.items()
    }
    write_json({**about, "methods": slim, "unavailable": unavailable}, record / "metrics.json")
    return text


def comparison_grid(
    loaded: dict[str, Any], methods: list[str], record: Path, cell: int = 220
) -> Path:
    """Sketches in rows; input, ground truth and each method in columns (paper Fig. 9)."""
    first = next(iter(loaded.values()))
    stems = [item.stem for item in first.items]
    by_method = {m: {item.stem: item for item in run.items} for m, run in loaded.items()}
    rows = []
    for stem in stems:
        ref = by_method[next(iter(by_method))][stem]
        row = [ref.sketch, ref.truth]
        row += [by_method[m][stem].output if m in by_method else None for m in methods]
        rows.append(row)
    columns = ["input", "ground truth", *[TITLES[m] for m in methods]]
    path = record / "grid.png"
    contact_sheet(rows, stems, path, columns=columns, cell=cell)
    return path


def detail_figure(
    stylized: Path,
    record: Path,
    stem: str = "house",
    box: tuple[int, int, int, int] = (40, 150, 300, 370),
    methods: tuple[str, ...] = ("st", "pix2pix", "pbcg"),
    zoom: int = 2,
    cleanup_reach: float | None = None,
) -> Path | None:
    """Side-by-side crops (``box`` = left, top, right, bottom px) of one sketch, enlarged, as
    the paper's insets: patch seams show as breaks or knots every patch side.
    ``cleanup_reach``: draw the outputs after the clean-up the scores saw (as :func:`score`)."""
    from PIL import Image, ImageDraw, ImageFont

    from sketchpatch.data.io import read_ink
    from sketchpatch.imaging.ink import to_uint8

    files = [stylized / m / f"{stem}.png" for m in methods]
    if not all(f.is_file() for f in files):
        return None
    sketch_file = stylized.parent / "sketches" / f"{stem}.png"
    if cleanup_reach is not None and sketch_file.is_file():
        sketch = read_ink(sketch_file)
        inks = [read_ink(f, require_ink=False) for f in files]
        inks = [cleaned(i, sketch, cleanup_reach) for i in inks]
        pages = [Image.fromarray(255 - to_uint8(i[0])) for i in inks]
    else:
        pages = [Image.open(f).convert("L") for f in files]
    crops = [page.crop(box) for page in pages]
    crops = [c.resize((c.width * zoom, c.height * zoom), Image.Resampling.NEAREST) for c in crops]
    w, h = crops[0].size
    sheet = Image.new("L", (len(crops) * (w + 10) + 10, h + 30), 255)
    draw, font = ImageDraw.Draw(sheet), ImageFont.load_default(size=18)
    for i, (crop, method) in enumerate(zip(crops, methods, strict=True)):
        sheet.paste(crop, (10 + i * (w + 10), 30))
        draw.text((10 + i * (w + 10), 4), TITLES[method], fill=0, font=font)
    path = record / f"detail_{stem}.png"
    sheet.save(path)
    return path


def main(argv: list[str] | None = None) -> None:
    """Run the comparison (see the module docstring)."""
    a = parse_args(argv)
    work, record = Path(a.work).resolve(), Path(a.record).resolve()
    record.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    run = Runner(a.threads)
    sketches, ex_styled, _, truth = prepare_inputs(a, work)

    checkpoints: dict[str, Path | None] = {"image_analogies": None, "gpdm": None, "nst": None}
    if a.st_ckpt:
        checkpoints["st"] = Path(a.st_ckpt)
    for method, (args, ckpt) in train_commands(a, work).items():
        if method not in a.methods or (method == "st" and a.st_ckpt):
            continue
        if not (a.reuse and ckpt.exists()):
            run(f"train {method}", args)
        if method == "pbcg":  # its checkpoint lives in the stage cache; the run names it
            ckpt = Path(ckpt.read_text().strip())
        checkpoints[method] = ckpt

    runs: dict[str, Path] = {}
    unavailable: dict[str, str] = {}
    for method in a.methods:
        out = work / "stylized" / method
        args = stylize_command(method, checkpoints.get(method), a, sketches, out, ex_styled)
        if a.reuse and (out / "manifest.json").exists():
            runs[method] = out
            continue
        proc = run(f"stylize {method}", args, check=method != "nst")
        if method == "nst" and proc.returncode != 0:
            errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("error: ")]
            unavailable[method] = errors[-1][len("error: ") :] if errors else proc.stderr[-300:]
            print(f"nst not run: {unavailable[method]}")
            continue
        runs[method] = out

    metrics_cfg = OmegaConf.load(ROOT / "conf" / "evaluate.yaml").metrics
    reach = detached_reach("auto", a.stroke_width) if a.cleanup == "all" else None
    scored = score(runs, ex_styled, truth, metrics_cfg, reach)
    grid = comparison_grid(scored["loaded"], [m for m in a.methods if m in runs], record)
    detail = detail_figure(work / "stylized", record, cleanup_reach=reach)
    for figure in (grid, detail):
        if figure is not None:  # the figures carry the commit and this command
            stamp_png(figure, command_line(MODULE, argv))
    about = {
        "style": a.style,
        "sketches": ", ".join(p.stem for p in sorted(sketches.glob("*.png"))),
        "git commit": commit_line(),
        "wall seconds": json.dumps(run.seconds),
        "CPU seconds": json.dumps(run.cpu_seconds),
        "total wall seconds": round(time.perf_counter() - start, 1),
        "total CPU seconds (stages)": round(sum(run.cpu_seconds.values()), 1),
        "command": shlex.join(
            ["python", "-m", "experiments.quality.compare.run", *(argv or sys.argv[1:])]
        ),
    }
    table = write_tables(scored["methods"], unavailable, record, about)
    (record / "commands.sh").write_text("\n\n".join(run.commands) + "\n")
    print("\n" + table)
    print(f"grid: {grid}\ntables: {record / 'metrics.md'}, {record / 'metrics.json'}")


if __name__ == "__main__":
    main()
