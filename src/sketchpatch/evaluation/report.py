"""Scoring a stylization run folder: its items read and aligned, metrics per item and mean.

The scores are written by :mod:`sketchpatch.evaluation.tables` (JSON, Markdown) and shown by
:func:`run_contact_sheet` (:mod:`sketchpatch.evaluation.contact_sheet`).

A run folder (written by ``python -m sketchpatch.stylize``) holds ``<stem>.png`` outputs
(black on white) and a ``manifest.json``::

    {"style": str, "exemplar": path or null, "method": str,
     "items": [{"stem": str, "input": path, "output": "<stem>.png", "truth": path or null,
                "grid": {"patch": 64, "overlap": 16, "origin": [y, x]}}]}

Relative paths are looked up in the run folder first, then in the working directory. Images
are read into the internal ink convention (``float32`` ``(C, H, W)`` in [0, 1], ink = 1).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage, signal

from sketchpatch.data.io import SKETCH_SUFFIXES, InputError, read_ink, read_sketch
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.metrics import score_all, to_grey
from sketchpatch.imaging.ink import ink_mask
from sketchpatch.imaging.strokes import resample
from sketchpatch.quilting.grid import OVERLAP, PATCH_SIZE, PatchGrid

MANIFEST = "manifest.json"
# Blur (px) of the images matched when an output and its input differ in size: it makes
# the match tolerant to the decoration around the strokes.
ALIGN_SIGMA = 2.0


def grid_on(
    shape: tuple[int, int],
    patch: int = PATCH_SIZE,
    overlap: int = OVERLAP,
    origin: tuple[int, int] = (0, 0),
) -> PatchGrid:
    """The patch grid of an output of ``shape`` ``(H, W)``: its first patch's corner at
    ``origin`` ``(y, x)``, enough rows and columns to reach the image's far edges."""
    stride = patch - overlap
    rows = max(1, math.ceil((shape[0] - origin[0]) / stride))
    cols = max(1, math.ceil((shape[1] - origin[1]) / stride))
    return PatchGrid(patch, overlap, rows, cols, (int(origin[0]), int(origin[1])), shape)


@dataclass
class RunItem:
    """One evaluated item, its images brought onto one common canvas.

    Attributes:
        stem: the item's name.
        output: ``(C, H, W)`` ink of the stylized output.
        sketch: the plain input, aligned with ``output``, same ``H, W``.
        truth: the styled ground truth aligned with ``output``, or None.
        grid: the patch grid in the common canvas's coordinates.
        paths: the files read, by role (``input``, ``output``, ``truth``).
        offsets: ``(dy, dx)`` where each image's top-left corner landed on the canvas.
    """

    stem: str
    output: np.ndarray
    sketch: np.ndarray
    truth: np.ndarray | None
    grid: PatchGrid
    paths: dict[str, str | None] = field(default_factory=dict)
    offsets: dict[str, list[int]] = field(default_factory=dict)


@dataclass
class Run:
    """A loaded run folder."""

    run_dir: Path
    style: str | None
    method: str | None
    exemplar_path: Path | None
    exemplar: np.ndarray | None
    items: list[RunItem]


# --------------------------------------------------------------------------- reading


def read_ink_as_is(path: str | Path) -> np.ndarray:
    """Read a black-on-white image file as ink, as it is (no auto-inversion, blank allowed).

    Returns:
        ``(1, H, W)`` float32 ink, or ``(3, H, W)`` when the file holds colour.

    Raises:
        InputError: missing or unreadable file.
    """
    ink = read_ink(path, channels=3, require_ink=False, auto_invert=False)
    if np.array_equal(ink[0], ink[1]) and np.array_equal(ink[0], ink[2]):
        return ink[:1].copy()
    return ink


def _read_sketch(path: Path) -> np.ndarray:
    """The plain input as the stylizer reads it (raster or SVG)."""
    return read_sketch(path, channels=1)


def _in_run(run_dir: Path, value: str) -> Path | None:
    """A manifest path: absolute, else relative to the run folder, else to the working dir."""
    path = Path(value)
    candidates = [path] if path.is_absolute() else [run_dir / path, path]
    return next((c for c in candidates if c.is_file()), None)


def _lookup(
    run_dir: Path, stem: str, value: str | None, folder: str | Path | None, role: str
) -> Path | None:
    """Resolve an item's file from the manifest entry or an override folder."""
    if folder is not None:
        folder = Path(folder)
        if not folder.is_dir():
            raise InputError(f"{folder}: {role} folder does not exist")
        names = [Path(value).name] if value else []
        names += [stem + suffix for suffix in SKETCH_SUFFIXES]
        for name in names:
            if (folder / name).is_file():
                return folder / name
        raise InputError(f"{folder}: no {role} file for item {stem!r} (looked for {names[0]})")
    if value is None:
        return None
    found = _in_run(run_dir, value)
    if found is None:
        raise InputError(
            f"{run_dir / MANIFEST}: item {stem!r}: {role} file {value} does not exist"
        )
    return found


def _read_manifest(run_dir: Path) -> dict[str, Any]:
    if not run_dir.is_dir():
        raise InputError(f"{run_dir}: no such run folder")
    path = run_dir / MANIFEST
    if not path.is_file():
        raise InputError(f"{path}: no {MANIFEST} in the run folder (is it a stylization run?)")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: cannot read the manifest ({err})") from err
    items = manifest.get("items") if isinstance(manifest, dict) else None
    if not isinstance(items, list) or not items:
        raise InputError(f"{path}: the manifest lists no items")
    for i, item in enumerate(items):
        if not isinstance(item, dict) or not isinstance(item.get("stem"), str):
            raise InputError(f"{path}: item {i} has no 'stem'")
    return manifest


def _grid(
    entry: Any, where: str, shape: tuple[int, int], shift: tuple[int, int] = (0, 0)
) -> PatchGrid:
    """The grid of a manifest entry (None: the paper's) on an output of ``shape``, its
    origin moved by ``shift``."""
    entry = {} if entry is None else entry
    try:
        origin = entry.get("origin", (0, 0))
        return grid_on(
            shape,
            int(entry.get("patch", PATCH_SIZE)),
            int(entry.get("overlap", OVERLAP)),
            (int(origin[0]) + shift[0], int(origin[1]) + shift[1]),
        )
    except (AttributeError, TypeError, ValueError, IndexError) as err:
        raise InputError(f"{where}: bad 'grid' entry {entry!r}") from err


def align_offset(reference: np.ndarray, moving: np.ndarray, sigma: float = ALIGN_SIGMA):
    """Integer shift that best lays ``moving`` onto ``reference`` (maximum cross-correlation).

    Both images are grey ink blurred by ``sigma`` px; the result ``(dy, dx)`` places
    ``moving``'s pixel ``(0, 0)`` at ``reference``'s pixel ``(dy, dx)``.
    """
    ref = ndimage.gaussian_filter(to_grey(reference), sigma, mode="constant")
    mov = ndimage.gaussian_filter(to_grey(moving), sigma, mode="constant")
    if not ref.any() or not mov.any():
        return 0, 0
    corr = signal.fftconvolve(ref, mov[::-1, ::-1], mode="full")
    i, j = np.unravel_index(int(np.argmax(corr)), corr.shape)
    return int(i) - (mov.shape[0] - 1), int(j) - (mov.shape[1] - 1)


def _place(image: np.ndarray, offset: tuple[int, int], shape: tuple[int, int]) -> np.ndarray:
    """``image`` (C, h, w) pasted at ``offset`` on a blank ``shape`` canvas (must fit)."""
    canvas = np.zeros((image.shape[0], *shape), np.float32)
    y, x = offset
    canvas[:, y : y + image.shape[1], x : x + image.shape[2]] = image
    return canvas


def _common_canvas(output: np.ndarray, others: dict[str, tuple[np.ndarray, tuple[int, int]]]):
    """Put ``output`` and images at given offsets (relative to it) on one paper canvas."""
    boxes = [(0, 0, *output.shape[1:])] + [
        (dy, dx, dy + img.shape[1], dx + img.shape[2]) for img, (dy, dx) in others.values()
    ]
    top, left = min(b[0] for b in boxes), min(b[1] for b in boxes)
    shape = (max(b[2] for b in boxes) - top, max(b[3] for b in boxes) - left)
    placed = {"output": (_place(output, (-top, -left), shape), (-top, -left))}
    for role, (img, (dy, dx)) in others.items():
        at = (dy - top, dx - left)
        placed[role] = (_place(img, at, shape), at)
    return placed


def _stroke_scale(entry: dict[str, Any], where: str, key: str = "stroke_scale") -> float:
    try:
        scale = float(entry.get(key, 1.0))
    except (TypeError, ValueError):
        scale = float("nan")
    if not (math.isfinite(scale) and scale > 0):
        raise InputError(f"{where}: bad {key!r} {entry.get(key)!r}")
    return scale


def load_run(
    run_dir: str | Path,
    exemplar: str | Path | None = None,
    inputs: str | Path | None = None,
    truth: str | Path | None = None,
) -> Run:
    """Read a run folder's manifest and images.

    When an output and its input differ in size (e.g. the output was cropped to its ink), the
    input is aligned by :func:`align_offset`; a ground truth of the input's size follows the
    input, one of the output's size is taken as aligned, others are aligned to the output.
    All three are then put on a common paper canvas and the grid origin shifted with them.
    An item stylized at another scale (``stroke_scale`` in the manifest: ``stroke.adjust``
    resampled the sketch by it, quilted there and resampled back) is read back at that
    scale, where its patch grid lies, so seams are measured where the patches met; an output
    written at that scale (``output_scale``, ``stroke.output=training``) is read as it is.

    Args:
        run_dir: the run folder.
        exemplar: styled exemplar image; default the manifest's ``exemplar``.
        inputs: folder of the plain inputs (matched by the manifest's file name, else by
            ``<stem>.<image suffix>``); default the manifest's paths.
        truth: folder of the styled ground truths, matched likewise.

    Raises:
        InputError: missing folder, manifest or file; malformed manifest; unreadable image.
    """
    run_dir = Path(run_dir)
    manifest = _read_manifest(run_dir)
    if exemplar is not None:
        exemplar_path: Path | None = Path(exemplar)
        if not exemplar_path.is_file():
            raise InputError(f"{exemplar_path}: exemplar image does not exist")
    elif manifest.get("exemplar"):
        exemplar_path = _in_run(run_dir, str(manifest["exemplar"]))
        if exemplar_path is None:
            raise InputError(
                f"{run_dir / MANIFEST}: exemplar {manifest['exemplar']} does not exist "
                "(pass exemplar=IMAGE to use another)"
            )
    else:
        exemplar_path = None
    exemplar_ink = read_ink_as_is(exemplar_path) if exemplar_path is not None else None
    if exemplar_ink is not None and not ink_mask(exemplar_ink).any():
        raise InputError(f"{exemplar_path}: the exemplar holds no ink")
    items = []
    for entry in manifest["items"]:
        stem = entry["stem"]
        out_path = _lookup(run_dir, stem, entry.get("output") or f"{stem}.png", None, "output")
        in_path = _lookup(run_dir, stem, entry.get("input"), inputs, "input")
        if in_path is None:
            raise InputError(f"{run_dir / MANIFEST}: item {stem!r} names no input")
        gt_path = _lookup(run_dir, stem, entry.get("truth"), truth, "truth")
        output, sketch = read_ink_as_is(out_path), _read_sketch(in_path)
        where = f"{run_dir / MANIFEST}: item {stem!r}"
        scale = _stroke_scale(entry, where)
        # an output left at the stroke scale (stroke.output=training) is read as it is
        kept = _stroke_scale(entry, where, "output_scale")
        if scale != 1.0:
            sketch = resample(sketch, scale)
            output = output if kept == scale else resample(output, scale / kept)
        same = sketch.shape[1:] == output.shape[1:]
        others = {"input": (sketch, (0, 0) if same else align_offset(output, sketch))}
        if gt_path is not None:
            gt = read_ink_as_is(gt_path)
            gt = gt if scale == 1.0 else resample(gt, scale)
            if gt.shape[1:] == output.shape[1:]:
                others["truth"] = (gt, (0, 0))
            elif gt.shape[1:] == sketch.shape[1:]:
                others["truth"] = (gt, others["input"][1])
            else:
                others["truth"] = (gt, align_offset(output, gt))
        placed = _common_canvas(output, others)
        canvas = placed["output"][0].shape[1:]
        grid = _grid(entry.get("grid"), where, canvas, tuple(placed["output"][1]))
        items.append(
            RunItem(
                stem=stem,
                output=placed["output"][0],
                sketch=placed["input"][0],
                truth=placed["truth"][0] if "truth" in placed else None,
                grid=grid,
                paths={
                    "input": str(in_path),
                    "output": str(out_path),
                    "truth": None if gt_path is None else str(gt_path),
                },
                offsets={role: list(at) for role, (_, at) in placed.items()},
            )
        )
    return Run(
        run_dir=run_dir,
        style=manifest.get("style"),
        method=manifest.get("method"),
        exemplar_path=exemplar_path,
        exemplar=exemplar_ink,
        items=items,
    )


# --------------------------------------------------------------------------- scoring


def mean_metrics(items: Sequence[dict[str, float]]) -> dict[str, float]:
    """Per-metric mean over the items that have it, ``nan`` values left out (``inf`` kept)."""
    keys = list(dict.fromkeys(k for item in items for k in item))
    means = {}
    for key in keys:
        values = [item[key] for item in items if key in item and not math.isnan(item[key])]
        means[key] = float(np.mean(values)) if values else math.nan
    return means


def score_run(
    run: Run,
    style_kwargs: dict[str, Any] | None = None,
    sigma: float = 2.0,
    seam_cut: int | None = None,
) -> dict[str, Any]:
    """Metrics of every item of a loaded run (:func:`sketchpatch.evaluation.metrics.score_all`).

    Returns:
        ``{"run", "style", "method", "exemplar", "items": [{"stem", "paths", "offsets",
        "grid", "metrics"}], "mean"}``; metric values may be ``inf`` / ``nan`` (see the
        metrics), which :func:`sketchpatch.evaluation.tables.write_json` stores as null.
    """
    items = []
    for item in run.items:
        grid = item.grid
        metrics = score_all(
            item.output,
            item.sketch,
            exemplar=run.exemplar,
            truth=item.truth,
            stride=grid.stride,
            overlap=grid.overlap,
            origin=grid.origin,
            style_kwargs=style_kwargs,
            sigma=sigma,
            seam_cut=seam_cut,
        )
        items.append(
            {
                "stem": item.stem,
                "paths": item.paths,
                "offsets": item.offsets,
                "grid": {
                    "patch": grid.patch,
                    "overlap": grid.overlap,
                    "origin": list(grid.origin),
                },
                "metrics": metrics,
            }
        )
    return {
        "run": str(run.run_dir),
        "style": run.style,
        "method": run.method,
        "exemplar": None if run.exemplar_path is None else str(run.exemplar_path),
        "items": items,
        "mean": mean_metrics([item["metrics"] for item in items]),
    }


def evaluate_run(
    run_dir: str | Path,
    exemplar: str | Path | None = None,
    inputs: str | Path | None = None,
    truth: str | Path | None = None,
    style_kwargs: dict[str, Any] | None = None,
    sigma: float = 2.0,
    seam_cut: int | None = None,
) -> dict[str, Any]:
    """Load a run folder (:func:`load_run`) and score it (:func:`score_run`)."""
    return score_run(load_run(run_dir, exemplar, inputs, truth), style_kwargs, sigma, seam_cut)


def run_contact_sheet(
    run: Run, path: str | Path, cell: int = 256, font_size: int = 14
) -> np.ndarray:
    """Contact sheet of a loaded run: input | output | ground truth (when any item has one)."""
    with_truth = any(item.truth is not None for item in run.items)
    columns = ["input", "output"] + (["ground truth"] if with_truth else [])
    rows = [
        [item.sketch, item.output] + ([item.truth] if with_truth else []) for item in run.items
    ]
    labels = [item.stem for item in run.items]
    return contact_sheet(rows, labels, path, columns=columns, cell=cell, font_size=font_size)
