"""Restyle one whole sketch with a patch translator: stroke weight, grid, order, quilting.

Pure orchestration over :mod:`sketchpatch.quilting` (numpy) plus a small wrapper that turns a
generator ``nn.Module`` into a batch translator. Images are ``(C, H, W)`` float32 ink (ink = 1).
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

from sketchpatch.ink import from_net, to_net
from sketchpatch.quilting.cleanup import clean_paper, drop_detached
from sketchpatch.quilting.grid import PatchGrid, build_canvas, place_back
from sketchpatch.quilting.orders import Traversal, make_traversal
from sketchpatch.quilting.quilt import QuiltInfo, Translator, quilt
from sketchpatch.strokes import adjust_stroke_weight, estimate_stroke_width, iterations_to_match

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class QuiltSettings:
    """How a sketch is cut, ordered and stitched (paper Sec. 3.3; REFERENCE.md "Inference").

    Attributes:
        order: ``"raster"``, ``"bfs"`` or ``"bfs_mst"``.
        seed: seed of the traversal's random root choices.
        overlap: strip shared by neighbouring patches (paper: o = 16, so stride 48).
        pad: paper px around the ink box (reference: 40).
        paste_keep: share of a finished neighbour's strip that keeps its pixels (reference 0.5;
            straight seams).
        seam: ``"straight"`` (the reference cut) or ``"mincut"`` (minimum-error cut through
            each finished strip, :mod:`sketchpatch.quilting.seams`).
        strip: px of a finished neighbour's pixels in the hybrid (``None``: the overlap).
        wavefront: batch all patches whose earlier neighbours are done (exact).
        max_batch: cap of patches per forward pass (memory).
        margins: afterwards complete empty patches that ornaments spilled into (ink they
            draw unconnected to the strokes is dropped).
        clean_paper: output ink fainter than this, where the input is paper, becomes paper.
        clean_detached: output ink wholly farther than this many px from every stroke (stray
            fragments) becomes paper; ``"auto"``: max(12, 2 x the training stroke width);
            0: off (see :func:`sketchpatch.quilting.cleanup.drop_detached`).
        stroke_adjust: "auto" (match the training plain stroke width), or an int of
            dilation (> 0) / erosion (< 0) iterations, 0 for none.
        seed_orientation: paste an exemplar sub-patch into each root's empty area.
        crop: crop the output to its ink plus ``crop_margin`` px instead of the input's canvas.
        crop_margin: see ``crop`` (reference: 4).
        record_frames: keep the canvas after each wavefront / patch (for the GIF).
    """

    order: str = "bfs"
    seed: int = 0
    overlap: int = 16
    pad: int = 40
    paste_keep: float = 0.5
    seam: str = "straight"
    strip: int | None = None
    wavefront: bool = True
    max_batch: int = 64
    margins: bool = True
    clean_paper: float = 0.15
    clean_detached: float | str = "auto"
    stroke_adjust: int | str = 0
    seed_orientation: bool = False
    crop: bool = False
    crop_margin: int = 4
    record_frames: bool = False


@dataclass
class StylizeResult:
    """Output of :func:`stylize_array` (or of a baseline method): the styled image and what
    happened on the way. ``grid`` is None for methods without patches; ``empty`` marks a
    sketch without ink, returned unchanged."""

    styled: np.ndarray
    grid: PatchGrid | None = None
    traversal: Traversal | None = None
    info: QuiltInfo | None = None
    canvas: np.ndarray | None = None
    frames: list[np.ndarray] = field(default_factory=list)
    stroke_iterations: int = 0
    widths: dict[str, float] = field(default_factory=dict)
    empty: bool = False


def predict_items(
    batch: list[dict[str, Any]],
    channels: int,
    expected_by: str,
    stylize: Callable[[np.ndarray], StylizeResult],
    style_info: dict[str, Any],
    truth: bool = False,
    cropped: bool = False,
) -> list[dict[str, Any]]:
    """The per-sketch loop of the predict steps (ST quilting and the baseline methods).

    Args:
        batch: items ``{"stem", "path", "ink" (C, H, W)}`` or ``{"error": message}``.
        channels: the channel count the model expects; ``expected_by`` names it in errors
            (e.g. ``"the checkpoint"``).
        stylize: ink ``(C, H, W)`` -> :class:`StylizeResult`.
        style_info: the checkpoint's style info; a procedural style gives a ground truth.
        truth: add ``"truth"`` (the procedural style applied to the sketch) when possible,
            never for cropped outputs.
        cropped: whether ``stylize`` crops its output (recorded as ``"cropped"``).

    Returns:
        One ``{"result", "cropped"[, "truth"]}`` or ``{"error": message}`` per item; a failing
        item never stops the others.
    """
    outputs: list[dict[str, Any]] = []
    for item in batch:
        if "error" in item:
            outputs.append({"error": item["error"]})
            continue
        ink = item["ink"]
        if ink.shape[0] != channels:
            outputs.append(
                {
                    "error": f"{item['path']}: has {ink.shape[0]} channel(s), {expected_by} "
                    f"expects {channels}"
                }
            )
            continue
        out: dict[str, Any] = {"result": stylize(ink), "cropped": cropped}
        if truth and style_info.get("kind") == "procedural" and not cropped:
            from sketchpatch.data.procedural import apply_style

            out["truth"] = apply_style(ink[:1], style_info["pattern"])
        outputs.append(out)
    return outputs


def batch_buckets(max_batch: int) -> list[int]:
    """Batch sizes a compiled translator runs: powers of two below ``max_batch``, then it."""
    sizes = [1]
    while sizes[-1] * 2 < max_batch:
        sizes.append(sizes[-1] * 2)
    return sorted({*sizes, max(1, max_batch)})


def split_into_buckets(n: int, buckets: list[int], call_cost: float = 1.0) -> list[int]:
    """Cheapest way to run ``n`` samples as batches whose sizes are in ``buckets``.

    A batch of bucket size ``b`` costs ``call_cost + b`` (in units of one sample's compute:
    ``call_cost`` is the fixed cost of a forward pass); a batch may hold fewer than ``b``
    samples (zero-padded). Returns the real sample counts of the batches, e.g. 9 -> [8, 1]
    and 15 -> [15] (padded to 16) with the default buckets.
    """
    best: list[float] = [0.0] + [float("inf")] * n
    choice = [0] * (n + 1)
    for m in range(1, n + 1):
        for b in buckets:
            cost = best[max(0, m - b)] + call_cost + b
            if cost < best[m]:
                best[m], choice[m] = cost, b
    out, m = [], n
    while m > 0:
        out.append(min(choice[m], m))
        m -= out[-1]
    return out


def have_cpp_compiler() -> bool:
    """Whether a C++ compiler is on PATH (``$CXX``, g++, c++ or clang++): ``torch.compile``
    builds its CPU kernels with one."""
    names = [os.environ.get("CXX", ""), "g++", "c++", "clang++"]
    return any(shutil.which(n) for n in names if n)


# Inductor settings of a compiled translator, read when a graph is built: the weights frozen
# into the graph (prepacked for oneDNN), its calls made from C++ rather than a Python wrapper.
COMPILED_INDUCTOR_CONFIG = {"freezing": True, "cpp_wrapper": True}


def compiled_guard_options() -> dict[str, Any] | None:
    """``torch.compile`` options of a compiled translator: guards on the input tensors only.

    The generator is private to its translator and its weights are frozen into the graph, so
    guarding its attributes on every call only costs time (about 1-2 ms per call); the input
    guards pick the graph of each batch size. None where this torch has no guard filters.
    """
    keep_inputs = getattr(torch.compiler, "keep_tensor_guards_unsafe", None)
    return {"guard_filter_fn": keep_inputs} if keep_inputs else None


def torch_translator(
    generator: nn.Module,
    device: torch.device | str = "cpu",
    autocast_dtype: torch.dtype | None = None,
    channels_last: bool = False,
    compile: bool = False,
    max_batch: int = 64,
) -> Translator:
    """Wrap a generator ([-1, 1] in and out) as a batch translator of ``[0, 1]`` ink patches.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] (ink = +1) to the same shape.
        device: where to run it.
        autocast_dtype: e.g. ``torch.bfloat16`` to autocast (fast on AMX CPUs and GPUs).
        channels_last: feed channels-last tensors (pair with bf16 on CPU).
        compile: ``torch.compile`` the generator for inference, its weights frozen into the
            graph (prepacked for oneDNN: the main gain at small batches), called through
            inductor's C++ wrapper and guarded on its input tensors only (later changes to
            the generator's weights or attributes are not seen). Batches run in
            sizes from :func:`batch_buckets` (zero-padded, or split, see
            :func:`split_into_buckets`), so at most a handful of graphs are built (seconds
            each, once per process; inductor caches the kernels on disk for later ones).
            Every sample is still translated independently of its batch mates.
        max_batch: the largest batch the caller sends (sets the buckets when compiling).

    Returns:
        ``translate(hybrids (N, C, p, p) float32 ink) -> (N, C, p, p) float32 ink``.
    """
    device = torch.device(device)
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    generator = generator.to(device).eval()
    if channels_last:
        generator = generator.to(memory_format=torch.channels_last)
    if compile and device.type == "cpu" and not have_cpp_compiler():
        logger.warning("compile: no C++ compiler found (set CXX or install g++); running eager")
        compile = False
    forward: Callable[[torch.Tensor], torch.Tensor] = generator
    if compile:
        import torch._inductor.config as inductor_config

        compiled = torch.compile(generator, dynamic=False, options=compiled_guard_options())
        buckets = batch_buckets(max_batch)

        def forward(x: torch.Tensor) -> torch.Tensor:
            outs = []
            with inductor_config.patch(**COMPILED_INDUCTOR_CONFIG):
                for chunk in x.split(split_into_buckets(len(x), buckets)):
                    n = len(chunk)
                    size = next((b for b in buckets if b >= n), n)
                    if size > n:
                        pad = chunk.new_zeros((size - n, *chunk.shape[1:]))
                        chunk = torch.cat([chunk, pad])
                    outs.append(compiled(chunk.contiguous(memory_format=fmt))[:n])
            return torch.cat(outs)

    @torch.inference_mode()
    def translate(hybrids: np.ndarray) -> np.ndarray:
        x = to_net(torch.from_numpy(np.ascontiguousarray(hybrids, dtype=np.float32)))
        x = x.to(device).contiguous(memory_format=fmt)
        # no context at all without a dtype: an outer autocast (Trainer precision) stays on
        ctx = (
            torch.autocast(device.type, dtype=autocast_dtype)
            if autocast_dtype is not None
            else contextlib.nullcontext()
        )
        with ctx:
            y = forward(x)
        return from_net(y.float()).cpu().numpy()

    return translate


# clean_detached="auto": the smallest reach, and the reach in training stroke widths (the
# built-in styles reach at most one stroke width beyond the plain stroke's edge).
DETACHED_REACH_MIN = 12.0
DETACHED_REACH_WIDTHS = 2.0


def detached_reach(setting: float | str, exemplar_width: float) -> float:
    """The ``clean_detached`` reach in px: a number as given, ``"auto"`` from the training
    stroke width (``exemplar_width`` px, 0 when unknown)."""
    if setting == "auto":
        return max(DETACHED_REACH_MIN, DETACHED_REACH_WIDTHS * exemplar_width)
    return float(setting)


def stroke_iterations(
    sketch: np.ndarray, adjust: int | str, exemplar_width: float
) -> tuple[int, dict[str, float]]:
    """Iterations of dilation (> 0) / erosion (< 0) for ``stroke_adjust`` and the widths used."""
    if adjust in (0, "0", None):
        return 0, {}
    if adjust != "auto":
        return int(adjust), {}
    if exemplar_width <= 0:
        logger.warning("stroke.adjust=auto: the checkpoint has no exemplar stroke width; skipped")
        return 0, {}
    width = estimate_stroke_width(sketch)
    n = iterations_to_match(width, exemplar_width)
    logger.info(
        "stroke width: sketch %.1f px, exemplar %.1f px -> %+d iteration(s)",
        width,
        exemplar_width,
        n,
    )
    return n, {"sketch": width, "exemplar": exemplar_width}


def stylize_array(
    sketch: np.ndarray,
    translate: Translator,
    settings: QuiltSettings,
    patch_size: int = 64,
    exemplar_width: float = 0.0,
    seed_patch: np.ndarray | None = None,
    on_step: Callable[[np.ndarray, int], None] | None = None,
) -> StylizeResult:
    """Restyle a whole sketch.

    Args:
        sketch: ``(C, H, W)`` float32 plain sketch in [0, 1], ink = 1.
        translate: batch translator of hybrid patches (see :func:`torch_translator`).
        settings: cutting, ordering and stitching settings.
        patch_size: the translator's patch side (from the checkpoint).
        exemplar_width: the training plain stroke width (for ``stroke_adjust="auto"``).
        seed_patch: ``(C, p, p)`` styled exemplar patch for orientation seeding, or None.
        on_step: extra progress callback ``(canvas, patches_done)``.

    Returns:
        A :class:`StylizeResult`; ``styled`` has the input's shape unless ``settings.crop``.
        A sketch without ink comes back unchanged (``grid`` is None).
    """
    n_iter, widths = stroke_iterations(sketch, settings.stroke_adjust, exemplar_width)
    plain = adjust_stroke_weight(sketch, n_iter) if n_iter else sketch
    try:
        canvas, grid = build_canvas(plain, patch_size, settings.overlap, settings.pad)
    except ValueError:  # no ink: nothing to translate
        return StylizeResult(
            styled=sketch.copy(), stroke_iterations=n_iter, widths=widths, empty=True
        )
    traversal = make_traversal(settings.order, canvas, grid, settings.seed)
    frames: list[np.ndarray] = []

    def step(snapshot: np.ndarray, done: int) -> None:
        if settings.record_frames:
            frames.append(snapshot)
        if on_step is not None:
            on_step(snapshot, done)

    styled_canvas, info = quilt(
        canvas,
        grid,
        traversal,
        translate,
        paste_keep=settings.paste_keep,
        seam=settings.seam,
        strip=settings.strip,
        wavefront=settings.wavefront,
        max_batch=settings.max_batch,
        margins=settings.margins,
        seed_patch=seed_patch if settings.seed_orientation else None,
        # no callback, no canvas copy per wavefront
        on_step=step if settings.record_frames or on_step is not None else None,
    )
    styled_canvas = clean_paper(styled_canvas, canvas, settings.clean_paper)
    reach = detached_reach(settings.clean_detached, exemplar_width)
    styled_canvas = drop_detached(styled_canvas, canvas, reach)
    styled = place_back(styled_canvas, grid, crop=settings.crop, margin=settings.crop_margin)
    return StylizeResult(
        styled=styled,
        grid=grid,
        traversal=traversal,
        info=info,
        canvas=canvas,
        frames=frames,
        stroke_iterations=n_iter,
        widths=widths,
    )


def _reach_setting(value: Any) -> float | str:
    """``clean_detached`` from a config: ``"auto"`` or a number of px (clear error otherwise)."""
    if str(value) == "auto":
        return "auto"
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"clean_detached must be auto or a number of px, got {value!r}") from None


def settings_from_config(cfg: Any) -> QuiltSettings:
    """Build :class:`QuiltSettings` from a ``stylize.yaml``-shaped config node."""
    return QuiltSettings(
        order=str(cfg.order.name),
        seed=int(cfg.order.get("seed", 0)),
        overlap=int(cfg.grid.overlap),
        pad=int(cfg.grid.pad),
        paste_keep=float(cfg.paste_keep),
        seam=str(cfg.get("seam", "straight")),
        strip=None if cfg.grid.get("strip") is None else int(cfg.grid.strip),
        wavefront=bool(cfg.wavefront),
        max_batch=int(cfg.batch),
        margins=bool(cfg.margins),
        clean_paper=float(cfg.get("clean_paper", 0.15)),
        clean_detached=_reach_setting(cfg.get("clean_detached", "auto")),
        stroke_adjust=cfg.stroke.adjust if cfg.stroke.adjust == "auto" else int(cfg.stroke.adjust),
        seed_orientation=bool(cfg.seed_orientation),
        crop=bool(cfg.crop.enabled),
        crop_margin=int(cfg.crop.margin),
        record_frames=bool(cfg.gif),
    )
