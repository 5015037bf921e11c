"""Each metric must tell good stylizations from bad ones on synthetic cases drawn here.

Cases (``(1, 240, 240)`` ink, ink = 1): a plain sketch of thick strokes (three lines and a
circle); a "good" output that fills the strokes with hatching at a fixed angle relative to
the stroke; a "seamed" output whose hatching phase and slant are drawn independently per
48 px grid cell (cells bounded by the seam lines); the unstyled input; a blank image; a
ground truth (the good hatching, other phase); and an exemplar (other strokes, same hatching).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from skimage.draw import line

from sketchpatch.evaluation import metrics as m

SIZE = 240
HALF_WIDTH = 6  # strokes are 2 * 6 + 1 = 13 px wide
PERIOD = 8.0  # hatching period along the stroke, px
STRIDE, OVERLAP = 48, 16

SKETCH = [
    ("line", (30, 20), (30, 220)),
    ("line", (60, 40), (210, 120)),
    ("line", (200, 20), (120, 20)),
    ("circle", (150, 160), 55),
]
EXEMPLAR = [
    ("line", (20, 30), (220, 50)),
    ("circle", (120, 120), 70),
    ("line", (210, 20), (40, 200)),
]


def _stroke_coords(prim, shape):
    """Along-stroke ``s``, across-stroke ``t`` coordinates and the thick stroke's mask."""
    yy, xx = np.mgrid[: shape[0], : shape[1]].astype(np.float64)
    if prim[0] == "line":
        (y0, x0), (y1, x1) = prim[1], prim[2]
        length = math.hypot(y1 - y0, x1 - x0)
        uy, ux = (y1 - y0) / length, (x1 - x0) / length
        s = (yy - y0) * uy + (xx - x0) * ux
        t = -(yy - y0) * ux + (xx - x0) * uy
        inside = (s >= -HALF_WIDTH) & (s <= length + HALF_WIDTH)
    else:
        (cy, cx), radius = prim[1], prim[2]
        t = np.hypot(yy - cy, xx - cx) - radius
        s = radius * np.arctan2(yy - cy, xx - cx)
        inside = np.ones(shape, bool)
    return s, t, inside & (np.abs(t) <= HALF_WIDTH)


def draw(prims, hatch=True, phase=0.0, slant=1.0, shape=(SIZE, SIZE)):
    """Plain strokes, or strokes cut into hatching ``(s + slant * t + phase) mod PERIOD``."""
    out = np.zeros(shape, np.float32)
    for prim in prims:
        s, t, mask = _stroke_coords(prim, shape)
        if hatch:
            mask = mask & (((s + slant * t + phase) % PERIOD) < PERIOD / 2)
        out = np.maximum(out, mask.astype(np.float32))
    return out[None]


def per_cell(values: np.ndarray, shape=(SIZE, SIZE)) -> np.ndarray:
    """A field constant on each grid cell between seam lines (origin 0: cuts at 8 + 48 k)."""
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    cy, cx = (yy - OVERLAP // 2) // STRIDE + 1, (xx - OVERLAP // 2) // STRIDE + 1
    return values[cy, cx]


def shift_per_cell(image: np.ndarray, seed: int) -> np.ndarray:
    """Each grid cell's content moved by its own random shift of up to 3 px."""
    rng = np.random.default_rng(seed)
    out = np.zeros_like(image)
    h, w = image.shape[1:]
    rows = [0, *range(OVERLAP // 2 + STRIDE, h, STRIDE), h]
    cols = [0, *range(OVERLAP // 2 + STRIDE, w, STRIDE), w]
    for y0, y1 in zip(rows[:-1], rows[1:], strict=True):
        for x0, x1 in zip(cols[:-1], cols[1:], strict=True):
            dy, dx = rng.integers(-3, 4, 2)
            moved = np.roll(image, (int(dy), int(dx)), axis=(1, 2))
            out[:, y0:y1, x0:x1] = moved[:, y0:y1, x0:x1]
    return out


@pytest.fixture(scope="module")
def cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(0)
    phase = per_cell(rng.uniform(0, PERIOD, (8, 8)))
    slant = per_cell(rng.choice([-1.0, 1.0], (8, 8)))
    good = draw(SKETCH, phase=1.0)
    return {
        "plain": draw(SKETCH, hatch=False),
        "good": good,
        "seamed": draw(SKETCH, phase=1.0 + phase, slant=slant),
        "shifted": shift_per_cell(good, seed=1),
        "truth": draw(SKETCH),
        "exemplar": draw(EXEMPLAR),
        "blank": np.zeros((1, SIZE, SIZE), np.float32),
    }


# --------------------------------------------------------------------------- helpers


def test_to_grey_takes_the_channel_maximum():
    rgb = np.zeros((3, 4, 4), np.float32)
    rgb[1, 0, 0], rgb[2, 0, 0] = 0.3, 0.8
    assert m.to_grey(rgb)[0, 0] == pytest.approx(0.8)
    assert m.to_grey(rgb[1]).shape == (4, 4)


def test_stroke_width_matches_drawn_strokes(cases):
    assert m.stroke_width(cases["plain"]) == pytest.approx(2 * HALF_WIDTH + 1, abs=2)
    thin = np.zeros((1, 40, 40), np.float32)
    rr, cc = line(5, 5, 35, 30)
    thin[0, rr, cc] = 1.0
    assert m.stroke_width(thin) == pytest.approx(1.0, abs=0.5)
    assert math.isnan(m.stroke_width(np.zeros((1, 8, 8))))


# --------------------------------------------------------------------------- seams


def test_seam_positions_follow_the_grid():
    assert m.seam_positions(240).tolist() == [56, 104, 152, 200]
    assert m.seam_positions(240, origin=-10).tolist() == [46, 94, 142, 190, 238]
    assert m.seam_positions(240, cut=0).tolist() == [48, 96, 144, 192]
    assert m.seam_positions(200, stride=64, overlap=0).tolist() == [64, 128, 192]
    assert m.seam_positions(40).size == 0


def test_seam_visibility_ranks_seamed_above_seamless(cases):
    good = m.seam_visibility(cases["good"])
    assert 0.7 < good < 1.2
    assert 0.6 < m.seam_visibility(cases["plain"]) < 1.3
    assert m.seam_visibility(cases["seamed"]) > 1.6 * good
    assert m.seam_visibility(cases["shifted"]) > 1.6 * good


def test_seam_visibility_looks_at_the_given_grid(cases):
    # The same seams measured on a grid offset by half a stride are not seams any more.
    assert m.seam_visibility(cases["seamed"], origin=(24, 24)) < 1.2
    # With an extra patch row / column before the image, line 8 becomes a seam as well.
    assert m.seam_visibility(cases["seamed"], origin=(-48, -48)) > 1.6


def test_seam_profile_peaks_at_the_phase_of_the_defect_wherever_the_grid_is_put(cases):
    # "shifted" moves each cell bounded by the reference cuts (phase 8) by its own offset
    good, shifted = m.seam_profile(cases["good"]), m.seam_profile(cases["shifted"])
    assert int(np.argmax(shifted)) == OVERLAP // 2
    moved = m.seam_profile(cases["shifted"], origin=(OVERLAP // 2, OVERLAP // 2))
    assert int(np.argmax(moved)) == 0  # the same defect, seen from a grid 8 px further on
    assert m.profile_peak(moved) == pytest.approx(m.profile_peak(shifted))
    assert m.seam_excess(shifted, good) > 1.0
    assert m.seam_excess(good, good) == 0.0


def test_seam_visibility_of_blank_or_tiny_image_is_one(cases):
    assert m.seam_visibility(cases["blank"]) == 1.0
    assert m.seam_visibility(np.ones((1, 30, 30), np.float32)) == 1.0


# --------------------------------------------------------------------------- content


def test_content_preservation_ranks_outputs(cases):
    good = m.content_preservation(cases["good"], cases["plain"])
    plain = m.content_preservation(cases["plain"], cases["plain"])
    blank = m.content_preservation(cases["blank"], cases["plain"])
    assert good["coverage"] > 0.95 and good["spurious"] == 0.0 and good["score"] > 0.95
    assert plain == {"coverage": 1.0, "spurious": 0.0, "score": 1.0}
    assert blank == {"coverage": 0.0, "spurious": 0.0, "score": 0.0}


def test_content_preservation_tolerates_flanking_decoration_but_not_moved_strokes(cases):
    plain = cases["plain"]
    # "double": two thin lines 9 px either side of the centre of the top stroke instead of it.
    double = plain.copy()
    double[0, 15:46, :] = 0.0
    double[0, 21, 20:221] = double[0, 39, 20:221] = 1.0
    assert m.content_preservation(double, plain)["coverage"] > 0.95
    # On a larger sheet: the drawing moved far away, or a stray blob added far from it.
    sheet = np.zeros((1, 400, 400), np.float32)
    sheet[:, :SIZE, :SIZE] = plain
    moved = m.content_preservation(np.roll(sheet, (150, 150), axis=(1, 2)), sheet)
    assert moved["coverage"] < 0.3 and moved["spurious"] > 0.5 and moved["score"] < 0.15
    blob = sheet.copy()
    blob[0, 330:390, 330:390] = 1.0
    stray = m.content_preservation(blob, sheet)
    expected = 60 * 60 / (blob > 0.5).sum()
    assert stray["coverage"] == 1.0 and stray["spurious"] == pytest.approx(expected)


def test_content_preservation_of_blank_sketch_is_nan(cases):
    result = m.content_preservation(cases["good"], cases["blank"])
    assert all(math.isnan(v) for v in result.values())
    with pytest.raises(ValueError, match="sizes differ"):
        m.content_preservation(cases["good"], cases["plain"][:, :100])


# --------------------------------------------------------------------------- style


def test_style_distance_ranks_styled_over_plain_over_blank(cases):
    ex = cases["exemplar"]
    good = m.style_distance(cases["good"], ex)
    plain = m.style_distance(cases["plain"], ex)
    assert good < 0.5 * plain
    assert m.style_distance(cases["blank"], ex) == math.inf
    assert m.style_distance(ex, ex) < good


def test_style_distance_is_seeded(cases):
    ex = cases["exemplar"]
    kw = {"n_patches": 500, "n_projections": 16}
    a = m.style_distance(cases["good"], ex, seed=3, **kw)
    assert a == m.style_distance(cases["good"], ex, seed=3, **kw)
    assert a != m.style_distance(cases["good"], ex, seed=4, **kw)
    with pytest.raises(ValueError, match="exemplar"):
        m.style_distance(cases["good"], cases["blank"])


# --------------------------------------------------------------------------- ground truth


def test_ground_truth_similarity_ranks_good_over_seamed_over_blank(cases):
    truth = cases["truth"]
    good = m.ground_truth_similarity(cases["good"], truth)
    seamed = m.ground_truth_similarity(cases["seamed"], truth)
    blank = m.ground_truth_similarity(cases["blank"], truth)
    assert good["blur_l1"] < seamed["blur_l1"] < blank["blur_l1"]
    assert good["ssim"] > seamed["ssim"] > blank["ssim"]
    same = m.ground_truth_similarity(truth, truth)
    assert same["blur_l1"] == 0.0 and same["ssim"] == pytest.approx(1.0)


# --------------------------------------------------------------------------- orientation


def test_orientation_consistency_ranks_fixed_angle_over_random_flips(cases):
    good = m.orientation_consistency(cases["good"], cases["plain"])
    seamed = m.orientation_consistency(cases["seamed"], cases["plain"])
    assert good > 0.9
    assert seamed < 0.5
    # A pattern at one *global* angle is not at one angle relative to curved strokes.
    global_angle = cases["plain"] * ((np.add.outer(np.arange(SIZE), np.arange(SIZE)) % 8) < 4)
    assert m.orientation_consistency(global_angle, cases["plain"]) < good
    # ... but it is in image coordinates, unlike the stroke-relative hatching.
    absolute = {"relative": False}
    assert m.orientation_consistency(global_angle, cases["plain"], **absolute) > 0.9
    assert m.orientation_consistency(cases["good"], cases["plain"], **absolute) < 0.5
    assert math.isnan(m.orientation_consistency(cases["blank"], cases["plain"]))


# --------------------------------------------------------------------------- all


def test_score_all_keys(cases):
    base = m.score_all(cases["good"], cases["plain"])
    assert set(base) == {
        "seam_visibility",
        "seam_peak",
        "content_coverage",
        "content_spurious",
        "content_score",
        "orientation_consistency",
        "orientation_global",
    }
    full = m.score_all(
        cases["good"],
        cases["plain"],
        exemplar=cases["exemplar"],
        truth=cases["truth"],
        style_kwargs={"n_patches": 300, "n_projections": 8},
    )
    assert {"style_distance", "gt_blur_l1", "gt_ssim", "seam_excess"} <= set(full)
    assert all(isinstance(v, float) for v in full.values())


# --------------------------------------------------------------------------- built-in styles


def test_metrics_on_procedural_styles():
    procedural = pytest.importorskip("sketchpatch.data.procedural")
    styles = ("hatched", "beads", "double", "barbed")
    sketch = procedural.sample_sketches(size=256)["house"]
    exemplars = {s: procedural.paired_exemplar(s, size=256, seed=1)[0] for s in styles}
    blank = np.zeros_like(sketch)
    for style in styles:
        styled = procedural.apply_style(sketch, style, seed=0)
        shifted = shift_per_cell(styled, seed=2)
        seamless = m.seam_visibility(styled)
        assert seamless < 1.7, style
        assert m.seam_visibility(shifted) > max(2.0, 1.5 * seamless), style
        content = m.content_preservation(styled, sketch)
        assert content["coverage"] > 0.9 and content["spurious"] < 0.02, style
        assert m.content_preservation(blank, sketch)["score"] == 0.0
        to_own = m.style_distance(styled, exemplars[style])
        assert to_own < m.style_distance(sketch, exemplars[style]), style
        for other in styles:
            if other != style:
                assert to_own < m.style_distance(styled, exemplars[other]), (style, other)
        truth = m.ground_truth_similarity(shifted, styled)
        assert truth["blur_l1"] < m.ground_truth_similarity(blank, styled)["blur_l1"]
        assert truth["ssim"] < 1.0
    # Hatching whose phase changes from grid cell to grid cell.
    phases = np.stack([procedural.apply_style(sketch, "hatched", seed=k)[0] for k in range(1, 5)])
    pick = per_cell(np.random.default_rng(0).integers(0, 4, (8, 8)), sketch.shape[1:])
    mixed = np.take_along_axis(phases, pick[None], axis=0)
    assert m.seam_visibility(mixed) > 2.0
