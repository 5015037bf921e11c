"""Restyle one whole sketch with a patch translator: stroke weight, grid, order, quilting,
clean-up (paper Sec. 3.3).

Pure orchestration over :mod:`sketchpatch.quilting` (numpy); the translator comes from
:mod:`sketchpatch.inference.translator`. Images are ``(C, H, W)`` float32 ink (ink = 1).
"""

from __future__ import annotations

import logging
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace

import numpy as np

from sketchpatch.imaging.ink import ink_bbox
from sketchpatch.imaging.strokes import (
    adjust_stroke_weight,
    estimate_stroke_width,
    iterations_to_match,
    match_mode,
    resample,
    resize_to,
)
from sketchpatch.inference.limits import LIMITS, STROKE_MODES, check_options, check_relations
from sketchpatch.quilting.cleanup import (
    CLEAN_PAPER,
    SCIPY_MODULES,
    clean_paper,
    drop_detached,
)
from sketchpatch.quilting.grid import (
    CANVAS_PAD,
    OUTPUT_MARGIN,
    OVERLAP,
    PATCH_SIZE,
    PatchGrid,
    build_canvas,
    place_back,
)
from sketchpatch.quilting.orders import Traversal, make_traversal
from sketchpatch.quilting.quilt import (
    CONTEXT,
    MARGINS,
    MAX_BATCH,
    PASTE_KEEP,
    STRIP_ALONG,
    STRIP_NOTCH,
    STYLIZE_SEAM,
    QuiltInfo,
    Translator,
    along_px,
    max_context,
    quilt,
)
from sketchpatch.runtime.preload import preload

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class QuiltSettings:
    """How a sketch is cut, ordered and stitched (paper Sec. 3.3 and the reference
    implementation's inference).

    Attributes:
        order: one of :data:`sketchpatch.quilting.orders.ORDERS` (``"bfs"``: the paper).
        seed: seed of the traversal's random root choices.
        overlap: strip shared by neighbouring patches (paper: o = 16, so stride 48).
        pad: paper px around the ink box (reference: 40).
        paste_keep: share of a finished neighbour's strip that keeps its pixels (reference 0.5;
            straight seams).
        seam: ``"mincut"`` (default: a minimum-error cut through each finished strip,
            :mod:`sketchpatch.quilting.seams`) or ``"straight"`` (the reference cut).
        strip: px of a finished neighbour's pixels in the hybrid (``None``: the overlap).
        strip_notch: px: a plain stroke ending this close inside a strip's inner edge stays
            plain in the hybrid (:func:`sketchpatch.quilting.quilt.strip_mask`), so strokes
            along a patch row keep the decoration they spill past it; 0: whole strips.
        strip_along: px: a plain stroke crossing a strip's inner edge along this many px in
            a row (one that runs along the patch row, mostly under the strip) stays plain in
            the hybrid too; ``"auto"``: 4/3 of the training stroke width (8 px at 6 px,
            :func:`sketchpatch.quilting.quilt.along_px`); 0: off.
        defer: a patch leaves the band a later 4-neighbour overwrites anyway unwritten, so
            that neighbour sees it plain (:func:`sketchpatch.quilting.quilt.quilt`).
        context: px of the canvas around each patch window the network also sees (its
            output there dropped), so that no stroke ends at the window's edge (default 8,
            chosen on the validation split: fewer fragments and knots); 0: the window alone.
            At most :func:`~sketchpatch.quilting.quilt.max_context` px are used (6 px at
            ``overlap=28``, none at 32).
        plain_gate: each translated patch keeps ink only within the model's reach (its
            generator's ``reach``, a disc) of the *plain* sketch: the generator's own gate
            measures from the hybrid, whose styled strips reach past the plain strokes, so
            stray ends next to a strip survived it (fewer fragments on the validation split);
            nothing for a model without a reach gate.
        wavefront: batch all patches whose earlier neighbours are done (exact).
        max_batch: cap of patches per forward pass (memory).
        margins: afterwards complete empty patches that ornaments spilled into (ink they
            draw unconnected to the strokes is dropped).
        clean_paper: output ink fainter than this, where the input is paper, becomes paper.
        clean_detached: output ink wholly farther than this many px from every stroke (stray
            fragments) becomes paper; ``"auto"``: max(12, 2 x the training stroke width);
            0: off (see :func:`sketchpatch.quilting.cleanup.drop_detached`).
        stroke_adjust: match the sketch's stroke width to the training plain width:
            ``"morphology"`` (dilate / erode), ``"scale"`` (resample the sketch by
            ``training / sketch`` width, stylize, resample back to the input's size),
            ``"auto"`` (morphology for width ratios in [0.67, 1.5], scale outside:
            :func:`sketchpatch.imaging.strokes.match_mode`); or an int of dilation (> 0) /
            erosion (< 0) iterations, 0 for none.
        stroke_output: where ``stroke_adjust`` resampled the sketch, ``"input"`` brings
            the result back to the input's size; ``"training"`` keeps it at the resampled
            size (the sketch enlarged to the training stroke width), so a thin sketch keeps
            the style's decoration at the size it was learned instead of shrinking it.
        seed_orientation: paste an exemplar sub-patch into each root's empty area.
        crop: crop the output to its ink plus ``crop_margin`` px instead of the input's canvas.
        crop_margin: see ``crop`` (reference: 4).
        record_frames: keep the canvas after each wavefront / patch (for the GIF).

    Raises:
        ConfigError: a value outside its limit (:data:`sketchpatch.inference.limits.LIMITS`),
            ``FIELD=VALUE: must be ...``, the same check as the command line's.
    """

    order: str = "bfs"
    seed: int = 0
    overlap: int = OVERLAP
    pad: int = CANVAS_PAD
    paste_keep: float = PASTE_KEEP
    seam: str = STYLIZE_SEAM
    strip: int | None = None
    strip_notch: int = STRIP_NOTCH
    strip_along: int | str = STRIP_ALONG
    defer: bool = False
    context: int = CONTEXT
    plain_gate: bool = True
    wavefront: bool = True
    max_batch: int = MAX_BATCH
    margins: bool = MARGINS
    clean_paper: float = CLEAN_PAPER
    clean_detached: float | str = "auto"
    stroke_adjust: int | str = 0
    stroke_output: str = "input"
    seed_orientation: bool = False
    crop: bool = False
    crop_margin: int = OUTPUT_MARGIN
    record_frames: bool = False

    def __post_init__(self) -> None:
        """Check every field against its limit (:data:`sketchpatch.inference.limits.LIMITS`),
        then store numbers as plain ``int`` / ``float``.

        Raises:
            ConfigError: the first bad value, ``FIELD=VALUE: must be ...``.
        """
        check_options({f.name: getattr(self, f.name) for f in fields(self)})
        for f in fields(self):  # numpy numbers too
            value = getattr(self, f.name)
            if isinstance(value, numbers.Real) and not isinstance(value, bool):
                whole = LIMITS[f.name].rule.kind == "int"
                object.__setattr__(self, f.name, int(value) if whole else float(value))

    def check_patch(self, patch_size: int, keys: bool = False) -> None:
        """Refuse an ``overlap`` above half the model's ``patch_size`` (``keys``: named by its
        ``stylize.yaml`` key).

        Raises:
            ConfigError: ``overlap=N: must be at most half the model's patch size P``.
        """
        check_relations({"overlap": self.overlap}, patch_size, keys)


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
    stroke_scale: float = 1.0
    styled_at_scale: np.ndarray | None = None
    # styled's size over the input's (stroke_output="training": the stroke scale)
    output_scale: float = 1.0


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


# stroke_adjust=scale leaves a sketch as it is when the widths differ by less than this factor
SCALE_TOLERANCE = 1.05


def stroke_match(
    sketch: np.ndarray, adjust: int | str, exemplar_width: float
) -> tuple[int, float, dict[str, float]]:
    """How to match the sketch's stroke width: ``(iterations, scale, widths)``.

    Args:
        sketch: ``(C, H, W)`` plain sketch in [0, 1], ink = 1.
        adjust: ``stroke_adjust`` (see :class:`QuiltSettings`).
        exemplar_width: the training plain stroke width, px (0: unknown).

    Returns:
        Dilation (> 0) / erosion (< 0) iterations, the resampling factor (1.0: none) and the
        widths measured (``{"sketch", "exemplar"}``, empty when none were).
    """
    if adjust in STROKE_MODES and exemplar_width > 0:
        try:
            width = estimate_stroke_width(sketch)
        except ValueError:  # no ink
            return 0, 1.0, {}
        mode = match_mode(str(adjust), width, exemplar_width)
        widths = {"sketch": width, "exemplar": exemplar_width}
        if mode == "scale":
            scale = exemplar_width / width
            if max(scale, 1.0 / scale) < SCALE_TOLERANCE:
                scale = 1.0
            logger.info(
                "stroke width: sketch %.1f px, exemplar %.1f px -> resampled x%.3f",
                width,
                exemplar_width,
                scale,
            )
            return 0, scale, widths
    n, widths = stroke_iterations(
        sketch, "auto" if adjust == "morphology" else adjust, exemplar_width
    )
    return n, 1.0, widths


def stroke_iterations(
    sketch: np.ndarray, adjust: int | str, exemplar_width: float
) -> tuple[int, dict[str, float]]:
    """Iterations of dilation (> 0) / erosion (< 0) for ``stroke_adjust`` and the widths used
    (``"auto"`` and ``"morphology"`` match the width by morphology; ``"scale"``: 0, see
    :func:`stroke_match`)."""
    if adjust in (0, "0", None, "scale"):
        return 0, {}
    if adjust not in ("auto", "morphology"):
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
    patch_size: int = PATCH_SIZE,
    exemplar_width: float = 0.0,
    seed_patch: np.ndarray | None = None,
    on_step: Callable[[np.ndarray, int], None] | None = None,
    gate_reach: int = 0,
) -> StylizeResult:
    """Restyle a whole sketch.

    Args:
        sketch: ``(C, H, W)`` float32 plain sketch in [0, 1], ink = 1.
        translate: batch translator of hybrid patches (see
            :func:`sketchpatch.inference.translator.torch_translator`).
        settings: cutting, ordering and stitching settings.
        patch_size: the translator's patch side (from the checkpoint).
        exemplar_width: the training plain stroke width (for ``stroke_adjust="auto"``).
        gate_reach: the generator's reach gate, px (``settings.plain_gate``; 0: none).
        seed_patch: ``(C, p, p)`` styled exemplar patch for orientation seeding, or None.
        on_step: extra progress callback ``(canvas, patches_done)``.

    Returns:
        A :class:`StylizeResult`; ``styled`` has the input's shape unless ``settings.crop``.
        A sketch without ink comes back unchanged (``grid`` is None). When the sketch was
        resampled (``stroke_scale != 1``), ``grid``, ``canvas``, ``frames`` and
        ``styled_at_scale`` are at the resampled size and ``styled`` is brought back to the
        input's size (``stroke_output="training"``: ``styled`` is ``styled_at_scale`` and
        ``output_scale`` the stroke scale).
    """
    settings.check_patch(patch_size)
    n_iter, scale, widths = stroke_match(sketch, settings.stroke_adjust, exemplar_width)
    if scale != 1.0:
        result = stylize_array(
            resample(sketch, scale),
            translate,
            replace(settings, stroke_adjust=0),
            patch_size,
            exemplar_width,
            seed_patch,
            on_step,
            gate_reach,
        )
        result.styled_at_scale = result.styled
        if settings.stroke_output == "training" and not result.empty:
            result.output_scale = scale
        elif result.empty:
            result.styled = sketch.copy()
        elif settings.crop:
            result.styled = resample(result.styled, 1.0 / scale)
        else:
            result.styled = resize_to(result.styled, sketch.shape[-2:])
        result.stroke_scale, result.widths = scale, widths
        return result
    plain = adjust_stroke_weight(sketch, n_iter) if n_iter else sketch
    if ink_bbox(plain) is None:  # no ink: nothing to translate
        return StylizeResult(
            styled=sketch.copy(), stroke_iterations=n_iter, widths=widths, empty=True
        )
    canvas, grid = build_canvas(plain, patch_size, settings.overlap, settings.pad)
    traversal = make_traversal(settings.order, canvas, grid, settings.seed)
    reach = detached_reach(settings.clean_detached, exemplar_width)
    if reach > 0 or settings.margins:  # drop_detached, drop_islands
        preload(SCIPY_MODULES)  # imported while the patches are translated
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
        notch=settings.strip_notch,
        along=along_px(settings.strip_along, exemplar_width),
        defer=settings.defer,
        context=min(settings.context, max_context(grid)),  # overlaps above 26 px: less
        plain_reach=gate_reach if settings.plain_gate else 0,
        wavefront=settings.wavefront,
        max_batch=settings.max_batch,
        margins=settings.margins,
        seed_patch=seed_patch if settings.seed_orientation else None,
        # no callback, no canvas copy per wavefront
        on_step=step if settings.record_frames or on_step is not None else None,
    )
    styled_canvas = clean_paper(styled_canvas, canvas, settings.clean_paper)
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
