"""Plain counterparts of decorated strokes by their centre line (a pairing without a CycleGAN).

For styles whose decoration follows the stroke (parallel stripes, inline cuts, double rails,
dots, hatching inside an outline), the decorated stroke has a solid *body*: the ink with the
gaps of the decoration closed. The centre line of that body, redrawn at the stroke width of
the plain domain, is a plain drawing exactly aligned with the styled one, so styled / plain
patch pairs can be cut from the same positions without the patch CycleGAN of the paper.

Pipeline (the first two in :mod:`sketchpatch.data.stroke_body`): :func:`stroke_body` (close the
decoration's gaps with a disk, fill small holes, drop specks) -> :func:`centre_line` (skeleton,
short spurs pruned, ends extended to the body's end) -> :func:`plain_from_styled` (the line
redrawn at ``plain_width`` px, antialiased). :func:`pair_glyphs` does this for a set of glyphs
and scores how well each one fits the assumption (:class:`PairScore`).

Images follow the package convention: ``float32`` ``(C, H, W)`` (or ``(H, W)``) in ``[0, 1]``,
ink = 1, paper = 0. Masks are ``(H, W)`` bool, True = ink / body / line. Pure numpy, scipy and
scikit-image.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import ndimage as ndi

from sketchpatch.data.stroke_body import (
    AUTO_MIN_RADIUS,
    BODY_THRESHOLD,
    EIGHT,
    auto_close_radius,
    body_half_width,
    centre_line,
    draw_line,
    extend_line_ends,
    ink_plane,
    stroke_body,
)

# Stroke width of the default plain domain (Pillow's bundled Aileron Regular) at cap height
# 200 px, as measured in ``sketchpatch.data.typeface.load_font``. Scale it with the cap height.
AILERON_WIDTH_AT_CAP_200 = 22.6

# Extra tolerance (px) of the consistency scores around the body's half width.
SCORE_TOLERANCE = 2.0
# A stroke is at least this many times as long as it is wide (Monoton's 'I', the stubbiest
# glyph seen, is about 3 body widths long); a blob is not.
MIN_ELONGATION = 3.0


@dataclass(frozen=True)
class PairScore:
    """How well one styled image fits the centre-line assumption (fractions in [0, 1]).

    Attributes:
        ink_near_line: fraction of styled ink within ``body_half_width + SCORE_TOLERANCE``
            px of the centre line (ink the plain stroke does not explain lowers it).
        line_supported: fraction of centre-line pixels with styled ink within
            ``max(body_half_width, close_radius) + SCORE_TOLERANCE`` px (a line through a
            filled region without ink lowers it).
        stroke_like: the smaller of the fraction of the body within
            ``body_half_width + SCORE_TOLERANCE`` px of the line (near 1 for a body of about
            constant width along its line) and
            ``min(1, line_length / (MIN_ELONGATION * 2 * body_half_width))`` (a blob is short
            for its width).
        one_piece: fraction of the body's area in its largest 8-connected part (a
            decoration that did not close into one body, e.g. dots spaced wider than the
            closing, falls apart into pieces that each look like a short stroke). Glyphs
            made of several parts (i, j, %) score below 1 here by nature.
        body_half_width: median half width of the body, px.
        close_radius: the closing radius used, px.
    """

    ink_near_line: float
    line_supported: float
    stroke_like: float
    one_piece: float
    body_half_width: float
    close_radius: int

    @property
    def score(self) -> float:
        """The weakest of the four fractions."""
        return min(self.ink_near_line, self.line_supported, self.stroke_like, self.one_piece)


@dataclass(frozen=True)
class CentreLinePair:
    """A styled image's recovered plain image and what it was made from.

    Attributes:
        plain: ``(C, H, W)`` float32 plain ink in [0, 1], ink = 1, aligned with the styled.
        body: ``(H, W)`` bool stroke body.
        line: ``(H, W)`` bool centre line.
        score: consistency of the styled image with the assumption.
    """

    plain: np.ndarray
    body: np.ndarray
    line: np.ndarray
    score: PairScore


def _score(
    ink: np.ndarray, body: np.ndarray, line: np.ndarray, half: float, radius: int
) -> PairScore:
    if not line.any() or not ink.any():
        return PairScore(0.0, 0.0, 0.0, 0.0, half, radius)
    to_line = ndi.distance_transform_edt(~line)
    to_ink = ndi.distance_transform_edt(~ink)
    near = float((to_line[ink] <= half + SCORE_TOLERANCE).mean())
    supported = float((to_ink[line] <= max(half, radius) + SCORE_TOLERANCE).mean())
    length = float(line.sum())
    constant_width = float((to_line[body] <= half + SCORE_TOLERANCE).mean())
    elongation = length / max(MIN_ELONGATION * 2.0 * half, 1.0)
    stroke_like = min(1.0, constant_width, elongation)
    labels, n = ndi.label(body, structure=EIGHT)
    one_piece = float(np.bincount(labels.ravel())[1:].max() / body.sum()) if n else 0.0
    return PairScore(near, supported, stroke_like, one_piece, half, radius)


def centre_line_pair(
    styled: np.ndarray,
    plain_width: float | Literal["body"],
    close_radius: int | Literal["auto"] = "auto",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> CentreLinePair:
    """Body, centre line, plain image and consistency score of one styled image.

    Args:
        styled: ``(C, H, W)`` or ``(H, W)`` styled ink in [0, 1], ink = 1.
        plain_width: plain stroke width in px, or ``"body"`` for twice the body's own
            median half width.
        close_radius: see :func:`stroke_body`.
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: prolong the line's ends to half the plain width from the body's end.
        threshold: ink binarisation level.

    Returns:
        The pair; ``plain`` has the shape of ``styled`` (every channel the same).
    """
    styled = np.asarray(styled, dtype=np.float32)
    ink = ink_plane(styled) > threshold
    radius = auto_close_radius(ink) if close_radius == "auto" else int(close_radius)
    body = stroke_body(styled, radius, max_hole_area, threshold=threshold)
    line = centre_line(body, spur_length, end_margin=None)
    dist = ndi.distance_transform_edt(np.pad(body, 1))[1:-1, 1:-1]
    half = float(np.median(dist[line])) if line.any() else 0.0
    width = 2.0 * half if plain_width == "body" else float(plain_width)
    width = max(width, 1.0)
    # The scores use the line prolonged to the body's very end, so they do not depend on the
    # plain width (which sets how far the drawn line is prolonged).
    reach = max(3, int(round(half)))
    full = extend_line_ends(line, dist, 0.0, skip=reach, trace=reach) if line.any() else line
    if extend_ends and line.any():  # as centre_line(end_margin=width / 2), pruned only once
        line = extend_line_ends(line, dist, width / 2, skip=reach, trace=reach)
    plane = draw_line(line, width)
    plain = np.broadcast_to(plane, styled.shape).copy() if styled.ndim == 3 else plane
    return CentreLinePair(plain, body, line, _score(ink, body, full, half, radius))


def plain_from_styled(
    styled: np.ndarray,
    plain_width: float | Literal["body"],
    close_radius: int | Literal["auto"] = "auto",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> np.ndarray:
    """The plain drawing of a decorated one: its stroke body's centre line at ``plain_width``.

    Args:
        styled: ``(C, H, W)`` or ``(H, W)`` styled ink in [0, 1], ink = 1.
        plain_width: plain stroke width in px (e.g. ``AILERON_WIDTH_AT_CAP_200`` scaled to
            the cap height), or ``"body"`` for the body's own median width.
        close_radius: see :func:`stroke_body`.
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: see :func:`centre_line_pair`.
        threshold: ink binarisation level.

    Returns:
        ``float32`` plain ink in [0, 1], ink = 1, of the shape of ``styled`` (same canvas,
        aligned pixel for pixel), with a 1 px antialiased edge.
    """
    return centre_line_pair(
        styled, plain_width, close_radius, max_hole_area, spur_length, extend_ends, threshold
    ).plain


def pair_glyphs(
    styled_images: Sequence[np.ndarray],
    plain_width: float | Literal["body", "median_body"],
    close_radius: int | Literal["auto", "font"] = "font",
    max_hole_area: float | Literal["auto"] = "auto",
    spur_length: float | Literal["auto"] = "auto",
    extend_ends: bool = True,
    threshold: float = BODY_THRESHOLD,
) -> tuple[list[np.ndarray], list[PairScore]]:
    """Plain counterparts of a set of styled images (e.g. a decorative typeface's glyphs).

    Args:
        styled_images: ``(C, H, W)`` styled ink images in [0, 1], ink = 1.
        plain_width: plain stroke width in px; ``"body"``: each glyph's own body width;
            ``"median_body"``: the median body width over all glyphs (one width per font).
        close_radius: see :func:`stroke_body`; ``"auto"`` is decided per glyph; ``"font"``
            (default): the median of the glyphs' ``"auto"`` radii, one radius for the set
            (a decoration's gaps are the same in every glyph, but a single glyph can
            mislead the rule: a few uneven gaps, or a glyph whose arms are narrower).
        max_hole_area: see :func:`stroke_body`.
        spur_length: see :func:`centre_line`.
        extend_ends: see :func:`centre_line_pair`.
        threshold: ink binarisation level.

    Returns:
        ``(plains, scores)``: one plain image (shape of its styled image) and one
        :class:`PairScore` per input, in order. Drop glyphs whose ``score.score`` is low
        (e.g. below 0.8): their decoration does not follow the stroke.
    """
    radius: int | Literal["auto"]
    if close_radius == "font":
        radii = [
            auto_close_radius(ink_plane(styled) > threshold)
            for styled in styled_images
            if (ink_plane(styled) > threshold).any()
        ]
        radius = int(np.median(radii)) if radii else AUTO_MIN_RADIUS
    else:
        radius = close_radius
    width: float | Literal["body"]
    if plain_width == "median_body":
        halves = []
        for styled in styled_images:
            body = stroke_body(styled, radius, max_hole_area, threshold=threshold)
            if body.any():
                halves.append(body_half_width(body))
        width = 2.0 * float(np.median(halves)) if halves else 1.0
    else:
        width = plain_width
    plains, scores = [], []
    for styled in styled_images:
        pair = centre_line_pair(
            styled, width, radius, max_hole_area, spur_length, extend_ends, threshold
        )
        plains.append(pair.plain)
        scores.append(pair.score)
    return plains, scores
