"""Centre-line pairing: plain shapes styled in code must come back as the aligned plain."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage as ndi
from skimage.morphology import disk, skeletonize

from sketchpatch.data.centerline import PairScore, pair_glyphs, plain_from_styled
from sketchpatch.data.stroke_body import auto_close_radius, centre_line, draw_line, stroke_body
from sketchpatch.data.typeface import render_glyphs
from sketchpatch.imaging.strokes import estimate_stroke_width

SIZE = 128
WIDTH = 8.0  # plain stroke width of the synthetic shapes, px


def _stroke(dist: np.ndarray, width: float) -> np.ndarray:
    """``(1, H, W)`` antialiased ink of the pixels within ``width / 2`` of a centre line."""
    return np.clip(width / 2 + 0.5 - dist, 0, 1).astype(np.float32)[None]


def plain_ring(width: float = WIDTH) -> np.ndarray:
    yy, xx = np.mgrid[:SIZE, :SIZE].astype(np.float64)
    return _stroke(np.abs(np.hypot(yy - 64.3, xx - 63.8) - 36.0), width)


def plain_l(width: float = WIDTH) -> np.ndarray:
    line = np.zeros((SIZE, SIZE), bool)
    line[20:100, 30] = True  # the upright
    line[100, 30:100] = True  # the foot
    return _stroke(ndi.distance_transform_edt(~line), width)


@pytest.fixture(scope="module")
def plain_letters() -> dict[str, np.ndarray]:
    """Pillow's bundled font (Aileron Regular): 'A', 'H' at cap height 120 (stroke ~13 px)."""
    return render_glyphs(None, charset="AH", canvas=180, cap_height=120)


def _centre(plain: np.ndarray) -> np.ndarray:
    """Distance to the plain drawing's skeleton."""
    return ndi.distance_transform_edt(~skeletonize(plain[0] > 0.5))


def double_outline(plain: np.ndarray) -> np.ndarray:
    """Boundary (2 px) of the stroke dilated by 2 px: two rails along every stroke."""
    grown = ndi.binary_dilation(plain[0] > 0.5, disk(2))
    rim = grown & ~ndi.binary_erosion(grown, disk(2))
    return rim.astype(np.float32)[None]


def three_stripes(plain: np.ndarray) -> np.ndarray:
    """Three 3 px stripes 3 px apart, centred on the stroke (15 px wide in all)."""
    d = _centre(plain)
    return ((d <= 1.5) | ((d >= 4.5) & (d <= 7.5))).astype(np.float32)[None]


def dotted(plain: np.ndarray, pitch: int = 6, radius: float = 2.5) -> np.ndarray:
    """Round dots on the stroke's centre line where it crosses a grid of ``pitch`` px.

    Dots come 4-8.5 px apart along any line (gaps of up to 3.5 px).
    """
    centre = skeletonize(plain[0] > 0.5)
    rows, cols = np.indices(centre.shape)
    seeds = centre & ((rows % pitch == 0) | (cols % pitch == 0))
    return (ndi.distance_transform_edt(~seeds) <= radius).astype(np.float32)[None]


STYLES = {"double_outline": double_outline, "stripes": three_stripes, "dotted": dotted}


def _iou_dilated(a: np.ndarray, b: np.ndarray, grow: int = 2) -> float:
    ma = ndi.binary_dilation(a.max(axis=0) > 0.5, disk(grow))
    mb = ndi.binary_dilation(b.max(axis=0) > 0.5, disk(grow))
    return float((ma & mb).sum() / (ma | mb).sum())


@pytest.mark.parametrize("style", sorted(STYLES))
@pytest.mark.parametrize("shape", ["ring", "l", "letter"])
def test_recovered_plain_is_aligned_and_of_the_requested_width(
    style: str, shape: str, plain_letters: dict[str, np.ndarray]
) -> None:
    plain = {"ring": plain_ring(), "l": plain_l(), "letter": plain_letters["H"]}[shape]
    styled = STYLES[style](plain)
    width = estimate_stroke_width(plain)
    recovered = plain_from_styled(styled, width)
    assert recovered.shape == styled.shape and recovered.dtype == np.float32
    assert recovered.min() >= 0.0 and recovered.max() <= 1.0
    assert _iou_dilated(recovered, plain) > 0.8
    assert estimate_stroke_width(recovered) == pytest.approx(width, rel=0.15)


@pytest.mark.parametrize("width", [4.0, 12.0])
def test_width_follows_the_request_not_the_style(width: float) -> None:
    recovered = plain_from_styled(three_stripes(plain_ring()), width)
    assert estimate_stroke_width(recovered) == pytest.approx(width, rel=0.15)
    assert _iou_dilated(recovered, plain_ring(width)) > 0.8


@pytest.mark.parametrize("style", sorted(STYLES))
def test_ring_counter_stays_open(style: str) -> None:
    styled = STYLES[style](plain_ring())
    body = stroke_body(styled)
    centre = (64, 64)
    assert not body[centre]
    assert plain_from_styled(styled, WIDTH)[0][centre] == 0.0
    # The body is one solid ring: one component with one hole.
    assert ndi.label(body, structure=np.ones((3, 3)))[1] == 1
    assert ndi.label(ndi.binary_fill_holes(body) & ~body)[1] == 1


@pytest.mark.parametrize("style", ["stripes", "dotted"])
def test_letter_counter_stays_open(style: str, plain_letters: dict[str, np.ndarray]) -> None:
    body = stroke_body(STYLES[style](plain_letters["A"]))
    assert ndi.label(ndi.binary_fill_holes(body) & ~body)[1] == 1  # the hole of the 'A'


def test_auto_radius_closes_the_gaps_and_nothing_more() -> None:
    # Stripes 3 px apart: half gap 1.5 px, closed by a radius of 2-4 px.
    assert 2 <= auto_close_radius(three_stripes(plain_ring())[0] > 0.5) <= 4
    # A plain drawing has no decoration: the smallest radius.
    assert auto_close_radius(plain_ring()[0] > 0.5) == 1
    # Dots 9 px apart (3 px gaps): a radius of at least 2.
    assert auto_close_radius(dotted(plain_ring())[0] > 0.5) >= 2


def test_small_holes_are_filled_and_specks_dropped() -> None:
    plain = plain_ring(16.0)[0] > 0.5
    pitted = plain.copy()
    rng = np.random.default_rng(0)
    rows, cols = np.nonzero(ndi.binary_erosion(plain, disk(4)))
    pick = rng.choice(rows.size, 12, replace=False)
    for r, c in zip(rows[pick], cols[pick], strict=True):
        pitted[r - 1 : r + 2, c - 1 : c + 2] = False  # 3x3 pits inside the stroke
    pitted[5:7, 5:7] = True  # a speck far from the letter
    body = stroke_body(pitted.astype(np.float32), close_radius=1, max_hole_area=50)
    assert body[plain].all() and not body[5:7, 5:7].any()
    assert not body[64, 64]  # the counter (about 3,700 px) is no small hole


def test_spurs_are_pruned() -> None:
    # A thick square-cut L: its skeleton forks into the corners; the centre line does not.
    thick = np.zeros((SIZE, SIZE), bool)
    thick[20:110, 20:40] = True
    thick[90:110, 20:100] = True
    thick[50:56, 14:20] = True  # a nub on the outer edge, like a serif
    skeleton = skeletonize(thick)
    line = centre_line(thick, end_margin=None)
    neighbours = ndi.convolve(line.astype(int), np.ones((3, 3), int), mode="constant") - 1
    branch_points = line & (neighbours >= 3)
    skel_neighbours = ndi.convolve(skeleton.astype(int), np.ones((3, 3), int), mode="constant")
    assert (skeleton & (skel_neighbours - 1 >= 3)).any()  # the raw skeleton has spurs
    assert not branch_points.any()
    assert (line & (neighbours == 1)).sum() == 2


def test_draw_line_width_and_antialiasing() -> None:
    line = np.zeros((64, 64), bool)
    line[32, 10:54] = True
    ink = draw_line(line, 10.0)
    assert estimate_stroke_width(ink) == pytest.approx(10.0, abs=1.0)
    assert ((ink > 0) & (ink < 1)).any()  # a soft edge
    assert ink[32, 32] == 1.0 and ink[10, 32] == 0.0


def test_scores_high_for_styled_plain_and_low_for_a_texture_blob() -> None:
    styled = [f(plain_ring()) for f in STYLES.values()] + [f(plain_l()) for f in STYLES.values()]
    rng = np.random.default_rng(1)
    yy, xx = np.mgrid[:SIZE, :SIZE]
    blob = (np.hypot(yy - 64, xx - 64) < 40) & (rng.random((SIZE, SIZE)) < 0.5)
    plains, scores = pair_glyphs(styled + [blob.astype(np.float32)[None]], WIDTH)
    assert len(plains) == len(scores) == len(styled) + 1
    assert all(isinstance(s, PairScore) for s in scores)
    assert min(s.score for s in scores[:-1]) > 0.8
    assert scores[-1].score < 0.5


def test_pair_glyphs_median_body_width_is_one_width_for_all() -> None:
    styled = [three_stripes(plain_ring()), three_stripes(plain_l())]
    plains, scores = pair_glyphs(styled, "median_body")
    widths = [estimate_stroke_width(p) for p in plains]
    assert widths[0] == pytest.approx(widths[1], abs=1.5)
    # The body of three stripes of 3 px with 3 px gaps is 15 px wide.
    assert widths[0] == pytest.approx(15.0, rel=0.15)
    assert all(s.body_half_width > 0 for s in scores)


def test_accepts_2d_and_multichannel() -> None:
    styled = three_stripes(plain_ring())
    one = plain_from_styled(styled, WIDTH)
    assert np.array_equal(plain_from_styled(styled[0], WIDTH), one[0])
    rgb = plain_from_styled(np.repeat(styled, 3, axis=0), WIDTH)
    assert rgb.shape == (3, SIZE, SIZE) and np.array_equal(rgb[1], one[0])


def test_empty_image_gives_empty_plain_and_zero_score() -> None:
    plains, scores = pair_glyphs([np.zeros((1, 32, 32), np.float32)], WIDTH)
    assert not plains[0].any() and scores[0].score == 0.0


def test_ragged_holes_are_filled_and_convex_counters_kept() -> None:
    # A solid 60 px bar (no decoration) with two pockets of the same area: a ragged cross and
    # a square; radius 1 so that only the solidity rule can fill.
    bar = np.zeros((SIZE, SIZE), bool)
    bar[30:90, 10:118] = True
    cross = np.zeros_like(bar)
    cross[52:68, 30:34] = cross[58:62, 24:40] = True  # plus sign, 88 px, solidity ~0.5
    square = np.zeros_like(bar)
    square[56:66, 80:89] = True  # 90 px, solidity 1
    body = stroke_body((bar & ~cross & ~square).astype(np.float32), 1, max_hole_area=20)
    assert body[cross].all()
    assert body[square].mean() < 0.1  # only the corners round off under the closing


def test_font_radius_is_shared_by_all_glyphs() -> None:
    styled = [three_stripes(plain_ring()), three_stripes(plain_l()), dotted(plain_ring())]
    _, scores = pair_glyphs(styled, WIDTH)
    per_glyph = [auto_close_radius(s[0] > 0.5) for s in styled]
    assert {s.close_radius for s in scores} == {int(np.median(per_glyph))}
    _, own = pair_glyphs(styled, WIDTH, close_radius="auto")
    assert [s.close_radius for s in own] == per_glyph


def test_body_width_is_the_styled_body_width() -> None:
    recovered = plain_from_styled(three_stripes(plain_ring()), "body")
    assert estimate_stroke_width(recovered) == pytest.approx(15.0, rel=0.15)


def test_a_decoration_that_does_not_close_scores_low() -> None:
    # Dots 9-12 px apart closed with too small a radius stay apart: many short "strokes".
    styled = dotted(plain_ring(), pitch=12, radius=2.0)
    _, scores = pair_glyphs([styled], WIDTH, close_radius=1)
    assert scores[0].one_piece < 0.5 and scores[0].score < 0.5
