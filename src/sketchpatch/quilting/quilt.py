"""Hybrid stitching: translate the patches of a canvas in a traversal order.

Each patch is translated as a *hybrid* (paper, Sec. 3.3 "Inference time", Figs. 4-5): its own plain
content, except in the ``overlap``-wide strips it shares with 4-neighbours translated before it,
where it takes the current styled canvas. The output is pasted into the styled canvas, except
that on every side whose 4-neighbour was translated before it the outer
``round(paste_keep * overlap)`` px keep the canvas (reference behaviour: 8 of 16 px). At a
corner with two finished sides the two kept bands simply add up (their union is kept);
a corner shared only with a finished *diagonal* neighbour is overwritten.

Images are ``float32`` ``(C, H, W)`` arrays in ``[0, 1]``, ink = 1, paper = 0.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD, ink_mask
from sketchpatch.imaging.sides import side_unview, side_view
from sketchpatch.quilting.cleanup import drop_islands
from sketchpatch.quilting.grid import Patch, PatchGrid
from sketchpatch.quilting.orders import Traversal
from sketchpatch.quilting.seams import min_cut_keep_mask

# Maps a batch of hybrid patches (N, C, p, p) float32 ink in [0, 1] to styled patches of the
# same shape (ink = 1). Must treat every sample independently.
Translator = Callable[[np.ndarray], np.ndarray]
# Called with a copy of the styled canvas (C, H, W) and the number of patches translated so far.
StepCallback = Callable[[np.ndarray, int], None]

# Reference behaviour ("Inference (full sketch)"): about half the overlap (8 of 16 px) of a
# side whose neighbour was styled first keeps the neighbour's pixels.
PASTE_KEEP = 0.5
# How a patch is cut into the strips of finished neighbours: "straight" (the reference: a
# straight line ``paste_keep`` of the way in) or "mincut" (a minimum-error boundary cut,
# see :mod:`sketchpatch.quilting.seams`).
SEAMS = ("straight", "mincut")
SEAM = "straight"  # quilt()'s own default: the reference stitching
# Stylization's default: the minimum-error cut, measured to remove the knots that a straight
# cut leaves where the new output and the canvas disagree (experiments/quality/knots).
STYLIZE_SEAM = "mincut"
# Most hybrids per translate call; the reference implementation's batch size (64), chosen here
# to bound memory, it never changes the result.
MAX_BATCH = 64
# Orientation seeding (paper, Sec. 5, future work; no value given there): the exemplar sub-patch
# is pasted only on root-patch pixels farther than this many px from the plain stroke.
SEED_CLEARANCE = 8
# Complete, after the traversal, the empty patches that ornaments spilled into (ink they draw
# unconnected to the strokes is dropped). Off by default: on the validation split it added no
# recalled truth ink on any built-in style, only stray ink (experiments/quality/fragments).
MARGINS = False
# Stylization's default notch (px) of the styled strips (see :func:`strip_mask`): a plain
# stroke that ends this close inside a strip's inner edge stays plain in the hybrid, so the
# network sees the source of the decoration that spills past the edge. Without it, strokes
# along a patch row lose that decoration (the lower line of a double stroke: 10x the missing
# ink 2 px past the strip edge); 3 px chosen on the validation split
# (experiments/quality/lost_lines).
STRIP_NOTCH = 3
# Stylization's default run (see :func:`strip_mask`), in training stroke widths: a plain
# stroke that crosses a strip's inner edge along this many widths in a row runs along the
# patch row, mostly under the strip, and stays plain in the hybrid, so the later patch sees
# all of it, not a sliver (the double line's dashes along the umbrella's rim in BFS order).
# A stroke crossing the edge at a right angle meets it over one width, so the run is counted
# in widths: 8 px at the built-in styles' 6 px, chosen on their validation split over 0, 16
# and 24 px (fragments 0.31 -> 0.06 per sketch on double, 2.97 -> 2.75 on barbed, hatched's
# element error 7.2 -> 6.1; beads 1.84 -> 2.03 fragments; experiments/quality/validation/
# along_*); as a fixed 8 px it notched every stroke of the 22 px typeface strokes.
STRIP_ALONG_WIDTHS = 4.0 / 3.0
STRIP_ALONG = "auto"
# the run when the training stroke width is unknown (px)
STRIP_ALONG_PX = 8


def along_px(setting: int | str, stroke_width: float) -> int:
    """The ``strip_along`` run in px: a number as given, ``"auto"``
    :data:`STRIP_ALONG_WIDTHS` training stroke widths (``stroke_width`` px, 0 when unknown:
    :data:`STRIP_ALONG_PX`)."""
    if setting != "auto":
        return int(setting)
    return int(round(STRIP_ALONG_WIDTHS * stroke_width)) if stroke_width > 0 else STRIP_ALONG_PX


# Stylization's default context (px): the network also sees this much of the canvas around
# each window and its output there is dropped. Stray fragments crowd at the windows' edges,
# where a stroke ends abruptly in what the network sees; 8 px chosen on the validation split
# over 0 and 16 (fragments 38 -> 26 per sketch on hatched, 9.3 -> 3.9 on barbed, knot peak
# 1.33 -> 1.26 on double; experiments/quality/validation/context_*, ../fragments).
CONTEXT = 8


def ring_room(grid: PatchGrid) -> int:
    """The widest ring (px) around a window that reaches no window of its own wavefront
    (so that wavefront batching stays exact): ``2 * stride - patch - 1``, at least 0."""
    return max(2 * grid.stride - grid.patch - 1, 0)


def near_ink(canvas: np.ndarray, reach: int, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """``(H, W)`` bool: pixels within ``reach`` px (Euclidean, a disc) of ``canvas``' ink.

    ``canvas``: ``(C, H, W)`` in [0, 1], ink = 1; the same disc as the generator's reach gate
    (:func:`sketchpatch.nn.generators.disc_max`)."""
    from scipy import ndimage

    ink = ink_mask(canvas, threshold)
    if not ink.any():
        return ink
    return ndimage.distance_transform_edt(~ink) <= reach


def max_context(grid: PatchGrid) -> int:
    """The widest ring a network can be given on ``grid``: :func:`ring_room` rounded down to
    an even number (the generator halves its input twice, so window and ring must stay a
    multiple of 4 px); 6 px at ``overlap=28``, 0 at 32."""
    room = ring_room(grid)
    return room - room % 2


@dataclass
class QuiltInfo:
    """What a :func:`quilt` run did.

    Attributes:
        translated: patches translated (traversal plus margins).
        levels: wavefronts run (one per patch when sequential).
        calls: ``translate`` calls made.
        margin_patches: empty patches translated by margin completion, in order.
        seeded: root patches that received the orientation seed.
        level_map: ``(rows, cols)`` int wavefront level of each patch, -1 if not translated.
    """

    translated: int = 0
    levels: int = 0
    calls: int = 0
    margin_patches: list[Patch] = field(default_factory=list)
    seeded: list[Patch] = field(default_factory=list)
    level_map: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))


def wavefront_levels(order: Sequence[Patch], grid: PatchGrid, base: int = 0) -> list[int]:
    """Wavefront level of each patch of ``order``.

    ``level = base + 1 + max(level of the 8-neighbours earlier in order)``, or ``base`` when no
    8-neighbour comes earlier (diagonals count: they share an ``overlap x overlap`` corner).
    """
    level: dict[Patch, int] = {}
    out = []
    for rc in order:
        earlier = [level[nb] for nb in grid.neighbours8(rc) if nb in level]
        level[rc] = max(earlier) + 1 if earlier else base
        out.append(level[rc])
    return out


def _strip(side: str, width: int, p: int) -> tuple[slice, slice]:
    """Patch-local ``(rows, cols)`` slices of the ``width`` px band along ``side``."""
    full = slice(0, p)
    if side == "top":
        return slice(0, width), full
    if side == "bottom":
        return slice(p - width, p), full
    if side == "left":
        return full, slice(0, width)
    return full, slice(p - width, p)


def runs_at_least(row: np.ndarray, length: int) -> np.ndarray:
    """``(n,)`` bool: the ``True`` entries of ``row`` that lie in runs of at least ``length``."""
    edges = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    long = stops - starts >= length
    change = np.zeros(row.size + 1, dtype=np.int64)  # runs are disjoint: no index twice
    change[starts[long]] += 1
    change[stops[long]] -= 1
    return np.cumsum(change[:-1]) > 0


def strip_mask(
    side: str, width: int, plain_ink: np.ndarray, notch: int = 0, along: int = 0
) -> np.ndarray:
    """The pixels of a patch that take a finished neighbour's styled strip along ``side``.

    The ``width`` px band along ``side``, less a notch wherever a plain stroke *ends* within
    ``notch`` px inside the band's inner edge (ink in the last ``notch`` rows of the band,
    none in the first row past it): there the band stops short of that stroke's whole run,
    so the hybrid shows the plain stroke and the network draws the decoration it spills past
    the edge (the network sees no source for it under a styled strip). Strokes that cross
    the edge keep the band: the interior shows their plain source anyway, except, with
    ``along``, a stroke that crosses it along at least ``along`` px in a row (ink on both
    sides of the edge): one that runs along the patch row, whose interior part is a sliver;
    there the band also stops short of that stroke's run, as for a notch.

    Args:
        side: ``"top"``, ``"bottom"``, ``"left"`` or ``"right"``.
        width: band width (px), at most half the patch.
        plain_ink: ``(p, p)`` bool, the patch's plain ink.
        notch: px; 0: the whole band (the paper).
        along: px; 0: strokes that cross the edge keep the band.

    Returns:
        ``(p, p)`` bool mask.
    """
    ink = side_view(plain_ink, side)
    p = ink.shape[0]
    band = np.zeros_like(ink)
    band[:width] = True
    if (notch <= 0 and along <= 0) or width >= p:
        return side_unview(band, side)
    near = np.zeros(p, dtype=bool)
    if notch > 0:
        near |= ink[max(0, width - notch) : width].any(axis=0) & ~ink[width]
    if along > 0:
        near |= runs_at_least(ink[width - 1] & ink[width], along)
    if near.any():
        # the top row of the ink run that holds each column's lowest ink row in the band
        start = np.zeros(ink.shape, dtype=np.int64)
        for y in range(1, width):
            start[y] = np.where(ink[y - 1], start[y - 1], y)
        rows = np.arange(width)[:, None]
        lowest = np.where(ink[:width], rows, -1).max(axis=0)
        top = start[np.maximum(lowest, 0), np.arange(p)]
        cut = near[None, :] & (rows >= top[None, :])
        band[:width] &= ~cut
    return side_unview(band, side)


def seed_area(
    plain: np.ndarray,
    styled_strips: np.ndarray,
    clearance: int = SEED_CLEARANCE,
    threshold: float = INK_THRESHOLD,
) -> np.ndarray:
    """Pixels of a root hybrid that receive the orientation seed.

    Args:
        plain: ``(C, p, p)`` plain patch, ink = 1.
        styled_strips: ``(p, p)`` bool, True in strips taken from the styled canvas.
        clearance: the seed stays more than this many px (Euclidean) away from plain ink.
        threshold: a pixel is ink above this.

    Returns:
        ``(p, p)`` bool mask: far from the stroke and outside the styled strips.
    """
    return ~near_ink(plain, clearance, threshold) & ~styled_strips


class _Quilter:
    """Mutable state of one :func:`quilt` run (plain canvas is read-only)."""

    def __init__(
        self,
        plain: np.ndarray,
        grid: PatchGrid,
        translate: Translator,
        paste_keep: float,
        max_batch: int,
        seed_patch: np.ndarray | None,
        seed_clearance: int,
        threshold: float,
        on_step: StepCallback | None,
        seam: str = "straight",
        strip: int | None = None,
        notch: int = 0,
        defer: bool = False,
        context: int = 0,
        plain_reach: int = 0,
        along: int = 0,
    ) -> None:
        self.plain = plain
        self.context = context
        # where a translated patch may keep ink: within plain_reach px of the plain sketch
        self.near_plain = near_ink(plain, plain_reach, threshold) if plain_reach > 0 else None
        self.seam = seam
        self.notch = notch
        self.along = along
        self.defer = defer
        # px of a finished neighbour's pixels given to the hybrid (default: the whole overlap)
        self.strip = grid.overlap if strip is None else strip
        self.grid = grid
        self.translate = translate
        self.keep = int(round(paste_keep * self.strip))
        self.max_batch = max_batch
        self.seed_patch = seed_patch
        self.seed_clearance = seed_clearance
        self.threshold = threshold
        self.on_step = on_step
        notched = notch > 0 or along > 0
        self.plain_ink = ink_mask(plain, threshold) if notched else None  # (H, W)
        self.styled = np.zeros_like(plain)
        # canvas pixels some patch has written (a deferred band stays unwritten until the
        # later neighbour writes it; a hybrid takes styled strips only where written)
        self.written = np.zeros(plain.shape[1:], dtype=bool)
        self.pending: set[Patch] = set()  # patches of the current run not yet translated
        self.done = np.zeros((grid.rows, grid.cols), dtype=bool)
        self.info = QuiltInfo(level_map=np.full((grid.rows, grid.cols), -1, dtype=np.int64))

    def finished_sides(self, rc: Patch) -> list[str]:
        return [side for side, nb in self.grid.neighbours4(rc) if self.done[nb]]

    def with_context(self, rc: Patch, hybrid: np.ndarray) -> np.ndarray:
        """``hybrid`` inside a ring of ``context`` px of the canvas around its window: styled
        where some patch wrote, plain elsewhere, paper beyond the canvas; ``(C, p+2m, p+2m)``."""
        m = self.context
        rows, cols = self.grid.window(*rc)
        h, w = self.plain.shape[1:]
        y0, y1 = max(rows.start - m, 0), min(rows.stop + m, h)
        x0, x1 = max(cols.start - m, 0), min(cols.stop + m, w)
        p = self.grid.patch
        out = np.zeros((hybrid.shape[0], p + 2 * m, p + 2 * m), dtype=hybrid.dtype)
        dst = (slice(None), slice(y0 - rows.start + m, y1 - rows.start + m),
               slice(x0 - cols.start + m, x1 - cols.start + m))  # fmt: skip
        src = (slice(None), slice(y0, y1), slice(x0, x1))
        out[dst] = np.where(self.written[src[1:]], self.styled[src], self.plain[src])
        out[:, m : m + p, m : m + p] = hybrid
        return out

    def hybrid(self, rc: Patch, seed: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """Hybrid ``(C, p, p)`` of ``rc`` and, when seeded, the seeded pixel mask."""
        win = (slice(None), *self.grid.window(*rc))
        p, o = self.grid.patch, self.strip
        out = self.plain[win].copy()
        styled = self.styled[win]
        strips = np.zeros((p, p), dtype=bool)
        plain_ink = None if self.plain_ink is None else self.plain_ink[win[1:]]
        for side in self.finished_sides(rc):
            if plain_ink is None:
                strips[_strip(side, o, p)] = True
            else:
                strips |= strip_mask(side, o, plain_ink, self.notch, self.along)
        strips &= self.written[win[1:]]
        out[:, strips] = styled[:, strips]
        mask = None
        if seed:
            mask = seed_area(self.plain[win], strips, self.seed_clearance, self.threshold)
            out[:, mask] = self.seed_patch[:, mask]
        return out, mask

    def paste(self, rc: Patch, result: np.ndarray, mask: np.ndarray | None) -> None:
        """Paste a translated ``(C, p, p)`` patch, keeping the outer bands of finished sides."""
        win = (slice(None), *self.grid.window(*rc))
        p = self.grid.patch
        if self.near_plain is not None:  # paper beyond the reach of the plain strokes
            result[:, ~self.near_plain[win[1:]]] = 0.0
        if mask is not None:
            # Remove the orientation seed: seeded pixels go back to the plain content (paper),
            # so only the styled stroke, grown under the seed's guidance, remains.
            result[:, mask] = self.plain[win][:, mask]
        sides = set(self.finished_sides(rc))
        written = self.written[win[1:]]
        if self.seam == "mincut" and sides:
            keep = min_cut_keep_mask(self.styled[win], result, sides, self.strip) & written
        else:  # the kept bands run along whole sides
            k = self.keep
            keep = np.ones((p, p), dtype=bool)
            rows = slice(k if "top" in sides else 0, p - k if "bottom" in sides else p)
            cols = slice(k if "left" in sides else 0, p - k if "right" in sides else p)
            keep[rows, cols] = False
            keep &= written
        write = ~keep
        if self.defer:  # leave to each later neighbour the band it overwrites anyway
            band = self.grid.overlap - self.keep
            for side, nb in self.grid.neighbours4(rc):
                if nb in self.pending and band > 0:
                    write[_strip(side, band, p)] = False
        self.styled[win][:, write] = result[:, write]
        written |= write

    def run(self, groups: list[list[Patch]], levels: dict[Patch, int], seeds: set[Patch]) -> None:
        """Translate ``groups`` one after the other; patches of one group must be disjoint."""
        self.pending = set(levels)
        for group in groups:
            hybrids, masks = [], []
            for rc in group:
                h, m = self.hybrid(rc, rc in seeds)
                hybrids.append(self.with_context(rc, h) if self.context else h)
                masks.append(m)
                if m is not None:
                    self.info.seeded.append(rc)
            results = []
            for start in range(0, len(group), self.max_batch):
                batch = np.stack(hybrids[start : start + self.max_batch]).astype(np.float32)
                out = np.asarray(self.translate(batch))
                self.info.calls += 1
                if out.shape != batch.shape:
                    raise ValueError(f"translator returned {out.shape}, expected {batch.shape}")
                if self.context:  # the patch's own window of each output
                    c, p = self.context, self.grid.patch
                    out = out[..., c : c + p, c : c + p]
                results.extend(np.clip(out.astype(np.float32), 0.0, 1.0))
            for rc, res, m in zip(group, results, masks, strict=True):
                self.paste(rc, res, m)
            for rc in group:
                self.done[rc] = True
                self.pending.discard(rc)
                self.info.level_map[rc] = levels[rc]
            self.info.translated += len(group)
            self.info.levels += 1
            if self.on_step is not None:
                self.on_step(self.styled.copy(), self.info.translated)


def _groups(order: Sequence[Patch], levels: list[int], wavefront: bool) -> list[list[Patch]]:
    """One group per level (traversal order inside) or one group per patch."""
    if not wavefront:
        return [[rc] for rc in order]
    by_level: dict[int, list[Patch]] = {}
    for rc, lvl in zip(order, levels, strict=True):
        by_level.setdefault(lvl, []).append(rc)
    return [by_level[k] for k in sorted(by_level)]


def margin_candidates(
    styled: np.ndarray, done: np.ndarray, grid: PatchGrid, threshold: float = INK_THRESHOLD
) -> list[Patch]:
    """Untranslated patches 4-adjacent to translated ones whose styled window holds ink.

    Args:
        styled: ``(C, *grid.canvas_shape)`` styled canvas, ink = 1.
        done: ``(rows, cols)`` bool, True for translated patches.
        grid: the patch grid.
        threshold: a pixel is ink above this.

    Returns:
        The candidates in raster order.
    """
    out = []
    for rc in grid.positions():
        if done[rc] or not any(done[nb] for _, nb in grid.neighbours4(rc)):
            continue
        if ink_mask(styled[(slice(None), *grid.window(*rc))], threshold).any():
            out.append(rc)
    return out


def quilt(
    canvas: np.ndarray,
    grid: PatchGrid,
    traversal: Traversal,
    translate: Translator,
    *,
    paste_keep: float = PASTE_KEEP,
    wavefront: bool = True,
    max_batch: int = MAX_BATCH,
    margins: bool = MARGINS,
    seed_patch: np.ndarray | None = None,
    seed_clearance: int = SEED_CLEARANCE,
    threshold: float = INK_THRESHOLD,
    on_step: StepCallback | None = None,
    seam: str = SEAM,
    strip: int | None = None,
    notch: int = 0,
    defer: bool = False,
    context: int = 0,
    plain_reach: int = 0,
    along: int = 0,
) -> tuple[np.ndarray, QuiltInfo]:
    """Stylize a canvas patch by patch, each patch a hybrid of plain and already styled pixels.

    Wavefront batching (``wavefront=True``) translates all patches of one level (see
    :func:`wavefront_levels`) in one call and is bit-identical to one patch per call in
    traversal order for any translator that treats samples independently and
    deterministically, because:

    * patches of one level are never 8-neighbours (of two 8-neighbours the later one has a
      higher level), so their windows are disjoint (``2 * stride >= patch``) and their reads
      and pastes cannot interfere;
    * a patch reads (hybrid) and writes (paste) only inside its own window; the patches that
      wrote into that window before it in sequential order are exactly its earlier
      8-neighbours, all of lower level, hence all pasted before its wavefront; later
      8-neighbours have higher levels, hence are not pasted yet: it reads the same pixels;
    * "finished 4-neighbour" (strips, kept bands) means lower level, which is the same as
      earlier in the traversal, so hybrids and paste masks are the same;
    * two patches whose pastes overlap are 8-neighbours, so the earlier one has the lower
      level and is pasted first: every pixel receives the same pastes in the same order.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` plain canvas in ``[0, 1]``, ink = 1; not modified.
        grid: its patch grid.
        traversal: the order (see :mod:`sketchpatch.quilting.orders`); patches not in it stay
            paper unless margin completion translates them.
        translate: batch of hybrids ``(N, C, p, p)`` -> styled ``(N, C, p, p)``, ink = 1.
        paste_keep: fraction of the overlap, on sides whose 4-neighbour was done first, that
            keeps the canvas pixels (outer band); the inner rest takes the new output.
            Straight seams only.
        wavefront: batch patches by wavefront level instead of one patch per call.
        max_batch: most hybrids per ``translate`` call.
        margins: afterwards translate, in wavefronts of their own, the untranslated patches
            4-adjacent to translated ones whose styled window holds ink (decorations that
            spilled out), as hybrids of their plain content and the styled strips.
        seed_patch: ``(C, p, p)`` styled exemplar patch, ink = 1, or None. Orientation
            seeding (paper, Sec. 5, future work): in the hybrid of every root patch of the
            traversal, pixels farther than ``seed_clearance`` px from the plain stroke and
            outside styled strips take the seed; after translation those same pixels are
            reset to the plain content before pasting, so the seed itself never reaches the
            canvas, only its influence on the root's stroke does. Non-root patches and the
            None case are untouched.
        seed_clearance: see ``seed_patch``.
        threshold: a pixel is ink above this (margin test, seed clearance).
        on_step: called with a copy of the styled canvas and the number of translated patches
            after every wavefront (every patch when sequential), e.g. to record GIF frames.
        seam: ``"straight"`` (cut ``paste_keep`` of the way into each finished strip) or
            ``"mincut"`` (a minimum-error cut through each finished strip, where the new output
            and the canvas agree best; the pixels a patch writes stay inside its window, so
            wavefront batching stays exact).
        strip: width (px) of the band of a finished neighbour's pixels that the hybrid takes,
            at most the overlap; ``None``: the whole overlap (the paper). A narrower strip
            leaves out the neighbour's outermost pixels, those it drew nearest its own border.
            ``paste_keep`` and the minimum-error cut then apply within this band.
        notch: px: the styled strips leave plain a stroke that ends this close inside their
            inner edge (:func:`strip_mask`); 0 (this function's default): whole bands.
        along: px: the styled strips also leave plain a stroke that crosses their inner edge
            along this many px in a row (:func:`strip_mask`); 0 (this function's default): off.
        defer: a patch leaves unwritten the band of its window that a 4-neighbour still to
            come overwrites anyway (``overlap - round(paste_keep * strip)`` px along that
            side), so that neighbour's hybrid shows it plain instead of drawn with the little
            context a window's edge has; hybrids take styled strips only where written.
        context: px of the canvas around each window that the translator also sees (styled
            where written, plain elsewhere; its output there is dropped), so that no stroke
            ends at the window's edge: the translator must be fully convolutional. At most
            :func:`ring_room` px, so that wavefront batching stays exact.
        plain_reach: > 0: each translated patch keeps ink only within this many px (a disc)
            of the plain sketch's ink (:func:`near_ink`); the generator's own reach gate
            measures from the hybrid, whose styled strips reach past the plain strokes.
            0: off.

    Returns:
        ``(styled, info)``: the float32 styled canvas (same shape, ink = 1, in ``[0, 1]``) and
        a :class:`QuiltInfo`.
    """
    plain = np.asarray(canvas, dtype=np.float32)
    if plain.ndim != 3 or plain.shape[1:] != grid.canvas_shape:
        raise ValueError(f"canvas shape {plain.shape} does not match grid {grid.canvas_shape}")
    if not 0.0 <= paste_keep <= 1.0:
        raise ValueError(f"paste_keep must be in [0, 1], got {paste_keep}")
    if strip is not None and not 1 <= strip <= grid.overlap:
        raise ValueError(f"strip must be in [1, overlap={grid.overlap}], got {strip}")
    if notch < 0 or along < 0:
        raise ValueError(f"notch and along must be >= 0, got {notch} and {along}")
    if not 0 <= context <= ring_room(grid):
        raise ValueError(f"context must be in [0, {ring_room(grid)}] px, got {context}")
    if seam not in SEAMS:
        raise ValueError(f"seam must be one of {SEAMS}, got {seam!r}")
    if max_batch < 1:
        raise ValueError(f"max_batch must be >= 1, got {max_batch}")
    order = list(traversal.order)
    if len(set(order)) != len(order) or not all(grid.contains(rc) for rc in order):
        raise ValueError("traversal must list distinct patches of the grid")
    if seed_patch is not None:
        seed_patch = np.asarray(seed_patch, dtype=np.float32)
        expected = (plain.shape[0], grid.patch, grid.patch)
        if seed_patch.shape != expected:
            raise ValueError(f"seed_patch shape {seed_patch.shape}, expected {expected}")

    q = _Quilter(
        plain, grid, translate, paste_keep, max_batch, seed_patch, seed_clearance, threshold,
        on_step, seam, strip, notch, defer, context, plain_reach, along,
    )  # fmt: skip
    seeds = set(traversal.roots) if seed_patch is not None else set()
    levels = wavefront_levels(order, grid)
    q.run(_groups(order, levels, wavefront), dict(zip(order, levels, strict=True)), seeds)

    if margins:
        before = q.styled.copy()
        extra = margin_candidates(q.styled, q.done, grid, threshold)
        base = max(levels) + 1 if levels else 0
        extra_levels = wavefront_levels(extra, grid, base=base)
        q.info.margin_patches = list(extra)
        q.run(
            _groups(extra, extra_levels, wavefront),
            dict(zip(extra, extra_levels, strict=True)),
            set(),
        )
        q.styled = drop_islands(q.styled, before, threshold)
    return q.styled, q.info
