"""Procedural plain drawings, the built-in paired styles and the validation-only ones."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from omegaconf import OmegaConf
from scipy import ndimage as ndi
from skimage.morphology import disk, skeletonize

from helpers import compose_cfg
from sketchpatch.app.config_check import check_config
from sketchpatch.app.methods import _style_info
from sketchpatch.assets import shipped_styles
from sketchpatch.data.procedural import (
    ALL_STYLE_NAMES,
    STYLE_NAMES,
    VALIDATION_STYLE_NAMES,
    apply_style,
    glyph_sheet,
    paired_exemplar,
    plain_exemplar,
    sample_sketches,
    stroke_library,
)
from sketchpatch.data.procedural.centerline import centreline
from sketchpatch.data.procedural.positions import resample
from sketchpatch.data.procedural.render import distance_field, polyline_segments
from sketchpatch.data.style_source import load_exemplars
from sketchpatch.imaging.strokes import estimate_stroke_width

W = 6


@pytest.fixture(scope="module")
def plain() -> np.ndarray:
    return plain_exemplar(320, W, seed=3)


@pytest.fixture(scope="module")
def styled(plain: np.ndarray) -> dict[str, np.ndarray]:
    return {s: apply_style(plain, s, stroke_width=W) for s in ALL_STYLE_NAMES}


def _line_image(length: int = 300, width: float = W) -> np.ndarray:
    """A horizontal round-capped line drawn with the library's own renderer (via a shape)."""
    img = np.zeros((1, 80, length + 60), np.float32)
    yy, xx = np.mgrid[:80, : length + 60].astype(float)
    along = np.clip(xx, 30, 30 + length)
    dist = np.hypot(yy - 40.3, xx - along)
    img[0] = np.clip(width / 2 + 0.5 - dist, 0, 1)
    return img


def _is_ink_image(img: np.ndarray) -> None:
    assert img.dtype == np.float32 and img.ndim == 3 and img.shape[0] == 1
    assert img.min() >= 0.0 and img.max() <= 1.0
    assert (img > 0.5).any()


def test_stroke_library_is_deterministic_and_seeded() -> None:
    a = stroke_library(256, W, seed=1)
    _is_ink_image(a)
    assert a.shape == (1, 256, 256)
    np.testing.assert_array_equal(a, stroke_library(256, W, seed=1))
    assert np.abs(a - stroke_library(256, W, seed=2)).mean() > 0.02


@pytest.mark.parametrize("width", [3, 6, 10])
def test_stroke_library_has_the_requested_width(width: float) -> None:
    lib = stroke_library(384, width, seed=0)
    assert estimate_stroke_width(lib) == pytest.approx(width, abs=max(1.0, 0.1 * width))


def test_stroke_library_is_antialiased_and_not_blobby() -> None:
    lib = stroke_library(384, W, seed=5)[0]
    grey = (lib > 0.05) & (lib < 0.95)
    assert grey.mean() > 0.01  # soft edges
    # Strokes stay apart: nothing is much thicker than a stroke anywhere.
    depth = ndi.distance_transform_edt(lib > 0.5)
    assert depth.max() < 1.5 * W
    # Many separate shapes with junctions and loops.
    labels, n = ndi.label(lib > 0.5)
    assert n >= 10
    holes = ndi.binary_fill_holes(lib > 0.5) & ~(lib > 0.5)
    assert holes.sum() > 200


def test_stroke_library_n_shapes_limits_components() -> None:
    few = stroke_library(384, W, seed=0, n_shapes=4)
    assert 1 <= ndi.label(few[0] > 0.5)[1] <= 8  # '#' or '=' shapes are several strokes
    assert (few > 0.5).sum() < (stroke_library(384, W, seed=0) > 0.5).sum()


def test_plain_exemplar_has_strokes_and_glyphs(plain: np.ndarray) -> None:
    _is_ink_image(plain)
    assert plain.shape == (1, 320, 320)
    np.testing.assert_array_equal(plain, plain_exemplar(320, W, seed=3))
    assert estimate_stroke_width(plain) == pytest.approx(W, abs=1.0)
    rows = np.flatnonzero((plain[0] > 0.5).any(axis=1))
    assert rows[-1] > 300  # the glyph row sits at the bottom


def test_glyph_sheet_draws_monoline_text() -> None:
    sheet = glyph_sheet("Ab 12", width=300, stroke_width=5)
    _is_ink_image(sheet)
    assert sheet.shape[2] == 300
    assert estimate_stroke_width(sheet) == pytest.approx(5, abs=1.0)
    assert ndi.label(sheet[0] > 0.5)[1] >= 4  # A, b, 1, 2
    tall = glyph_sheet("Ab\n12", width=300, stroke_width=5, height=250)
    assert tall.shape == (1, 250, 300)
    with pytest.raises(ValueError):
        glyph_sheet(" \n ", width=100)


def test_apply_style_is_deterministic(plain: np.ndarray, styled: dict) -> None:
    for style in ALL_STYLE_NAMES:
        _is_ink_image(styled[style])
        assert styled[style].shape == plain.shape
        np.testing.assert_array_equal(styled[style], apply_style(plain, style, stroke_width=W))


def test_styles_differ_from_plain_and_from_each_other(plain: np.ndarray, styled: dict) -> None:
    for style in ALL_STYLE_NAMES:
        assert np.abs(styled[style] - plain).mean() > 0.02, style
    for a, b in itertools.combinations(ALL_STYLE_NAMES, 2):
        assert np.abs(styled[a] - styled[b]).mean() > 0.02, (a, b)


def test_styled_ink_stays_near_and_follows_the_plain_stroke(
    plain: np.ndarray, styled: dict
) -> None:
    plain_mask = plain[0] > 0.5
    to_plain = ndi.distance_transform_edt(~plain_mask)
    skel = skeletonize(plain_mask)
    for style in ALL_STYLE_NAMES:
        mask = styled[style][0] > 0.1
        assert to_plain[mask].max() <= 2 * W, style  # within a band around the stroke
        to_styled = ndi.distance_transform_edt(~mask)
        covered = (to_styled[skel] <= 1.6 * W).mean()
        assert covered > 0.97, style  # and decorates all of it


def test_estimated_width_gives_the_same_style(plain: np.ndarray, styled: dict) -> None:
    auto = apply_style(plain, "double")
    assert np.abs(auto - styled["double"]).mean() < 0.01


def test_hatched_is_an_outlined_band_with_hatching() -> None:
    line = _line_image()
    out = apply_style(line, "hatched", stroke_width=W)[0]
    col = out[:, 150:250]
    rows = np.flatnonzero((col > 0.5).any(axis=1))
    assert rows[-1] - rows[0] + 1 == pytest.approx(3 * W, abs=2)  # about 3x wider
    inner = col[rows[0] + 3 : rows[-1] - 2]
    assert 0.1 < inner.mean() < 0.5  # hatched, not filled, not empty
    # 45 degree lines: constant along one diagonal, periodic along the other
    along = np.array([out[40 + k, 150 - k] for k in range(-4, 5)])
    across = np.array([out[40 + k, 150 + k] for k in range(-4, 5)])
    assert along.std() < 0.05 and across.std() > 0.2


def test_double_is_two_thin_lines_with_an_empty_inside() -> None:
    line = _line_image()
    out = apply_style(line, "double", stroke_width=W)[0]
    profile = out[:, 200]
    runs = ndi.label(profile > 0.5)[0]
    assert runs.max() == 2  # two parallel lines
    ink_rows = np.flatnonzero(profile > 0.5)
    assert ink_rows[-1] - ink_rows[0] == pytest.approx(2 * W, abs=2)
    assert out[40, 40:320].max() < 0.05  # nothing on the centre line


def test_beads_are_regular_discs_on_a_thread() -> None:
    line = _line_image(length=300)
    out = apply_style(line, "beads", stroke_width=W)[0]
    beads = ndi.binary_opening(out > 0.5, structure=disk(int(0.6 * W)))
    labels, n = ndi.label(beads)
    assert 14 <= n <= 17  # 300 px at 3.3 w (19.8 px) per bead, both ends included
    areas = ndi.sum(beads, labels, range(1, n + 1))
    radius = np.sqrt(areas / np.pi)
    assert np.median(radius) == pytest.approx(1.3 * W, rel=0.15)
    centres = np.array(ndi.center_of_mass(beads, labels, range(1, n + 1)))
    gaps = np.diff(np.sort(centres[:, 1]))
    assert gaps.std() < 0.1 * gaps.mean()  # evenly spaced
    assert (out[40, 30:330] > 0.5).mean() > 0.95  # threaded: the centre line is inked


def test_barbed_keeps_the_stroke_and_adds_regular_barbs() -> None:
    line = _line_image(length=300)
    out = apply_style(line, "barbed", stroke_width=W)[0]
    assert (out >= line[0] - 1e-6).all()
    above = out[: 40 - W, :] > 0.5  # barb tips stick out of the stroke
    cols = np.flatnonzero(above.any(axis=0))
    clusters = np.split(cols, np.flatnonzero(np.diff(cols) > 2) + 1)
    assert 2 * 12 <= len(clusters) <= 2 * 15  # every 3.5 w along 300 px, two tips per X
    reach = 40 - np.flatnonzero(above.any(axis=1))[0]
    assert W < reach <= 1.6 * W + 1


def test_unknown_style_lists_the_names(plain: np.ndarray) -> None:
    with pytest.raises(ValueError, match="hatched, beads, double, barbed, ticks, rope"):
        apply_style(plain, "sparkly")


def test_blank_input_gives_blank_output() -> None:
    out = apply_style(np.zeros((1, 40, 50), np.float32), "beads")
    assert out.shape == (1, 40, 50) and out.max() == 0.0


def test_paired_exemplar_is_aligned() -> None:
    styled, plain = paired_exemplar("barbed", size=256, stroke_width=W, seed=2)
    assert styled.shape == plain.shape == (1, 256, 256)
    np.testing.assert_array_equal(plain, plain_exemplar(256, W, seed=2))
    np.testing.assert_array_equal(styled, apply_style(plain, "barbed", W, seed=2))


def test_sample_sketches_are_varied_plain_drawings() -> None:
    sketches = sample_sketches()
    assert 4 <= len(sketches) <= 6
    shapes = set()
    several_components = 0
    for name, img in sketches.items():
        _is_ink_image(img)
        h, w = img.shape[1:]
        assert 300 <= h <= 600 and 300 <= w <= 600, name
        shapes.add((h, w))
        assert estimate_stroke_width(img) == pytest.approx(W, abs=1.0), name
        several_components += ndi.label(img[0] > 0.5)[1] >= 3
    assert any(h != w for h, w in shapes)
    assert len(shapes) >= 3
    assert several_components >= 1
    assert sample_sketches(300, 4)["spiral"].shape == (1, 300, 300)


# -- the validation-only styles (ticks, rope) --------------------------------------------------


def _line_at(
    degrees: float, length: float = 300, size: int = 400
) -> tuple[np.ndarray, np.ndarray]:
    """A round-capped line of width W through the canvas centre at ``degrees`` (counter-
    clockwise from the x axis): its ``(1, H, W)`` ink and the exact distance to its centre
    line."""
    t = math.radians(degrees)
    d = np.array([-math.sin(t), math.cos(t)])  # (y, x), y down
    a = np.array([size / 2 + 0.3, size / 2 - 0.2]) - d * length / 2
    yy, xx = np.mgrid[:size, :size].astype(float)
    py, px = yy - a[0], xx - a[1]
    along = np.clip(py * d[0] + px * d[1], 0.0, length)
    dist = np.hypot(py - along * d[0], px - along * d[1])
    return np.clip(W / 2 + 0.5 - dist, 0, 1).astype(np.float32)[None], dist


def _ring(radius: float = 60.0, size: int = 160) -> np.ndarray:
    yy, xx = np.mgrid[:size, :size].astype(float)
    dist = np.abs(np.hypot(yy - size / 2 + 0.3, xx - size / 2 - 0.2) - radius)
    return np.clip(W / 2 + 0.5 - dist, 0, 1).astype(np.float32)[None]


def _orientation(ink: np.ndarray, mask: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Principal direction of the ink under ``mask`` (degrees in [0, 180), counter-clockwise
    from the x axis), its extent along that direction (px) and its centroid ``(y, x)``."""
    ys, xs = np.nonzero(mask)
    wt = ink[ys, xs]
    my, mx = np.average(ys, weights=wt), np.average(xs, weights=wt)
    cyy = np.average((ys - my) ** 2, weights=wt)
    cxx = np.average((xs - mx) ** 2, weights=wt)
    cxy = np.average((ys - my) * (xs - mx), weights=wt)
    ang = 0.5 * math.atan2(-2 * cxy, cxx - cyy)
    proj = (xs - mx) * math.cos(ang) - (ys - my) * math.sin(ang)
    return math.degrees(ang) % 180, float(proj.max() - proj.min() + 1), np.array([my, mx])


def _relative(angle: float, line: float) -> float:
    """Angle between two undirected directions, degrees in [0, 180)."""
    return (angle - line) % 180


def test_validation_styles_are_kept_apart_from_the_shipped_ones() -> None:
    assert STYLE_NAMES == ("hatched", "beads", "double", "barbed")  # what is trained, shipped
    assert VALIDATION_STYLE_NAMES == ("ticks", "rope")
    assert ALL_STYLE_NAMES == STYLE_NAMES + VALIDATION_STYLE_NAMES
    for style in VALIDATION_STYLE_NAMES:
        styled, plain = paired_exemplar(style, size=192, stroke_width=W, seed=1)
        _is_ink_image(styled)
        np.testing.assert_array_equal(styled, apply_style(plain, style, W, seed=1))


@pytest.mark.parametrize("style", VALIDATION_STYLE_NAMES)
def test_validation_style_is_a_procedural_config_but_no_shipped_model(style, tmp_path) -> None:
    """``style=ticks`` composes, passes the config check and loads its exemplar pair like a
    built-in style (ground truth included), but no model is shipped for it."""
    cfg = compose_cfg("train", [f"style={style}"], tmp_path / "out", tmp_path / "cache")
    check_config(cfg)
    assert (cfg.style.kind, cfg.style.pattern, cfg.style.name) == ("procedural", style, style)
    source = load_exemplars(OmegaConf.to_container(cfg.style), channels=1)
    assert source.style_info == {"kind": "procedural", "pattern": style}
    styled, plain = paired_exemplar(style, size=512, stroke_width=6, seed=0)
    np.testing.assert_array_equal(source.styled[0], styled)
    np.testing.assert_array_equal(source.plain[0], plain)
    # a CycleGAN checkpoint records only the style's name: still a procedural ground truth
    assert _style_info({"style": style}) == {"kind": "procedural", "pattern": style}
    assert style not in shipped_styles()


@pytest.mark.parametrize("style", VALIDATION_STYLE_NAMES)
def test_validation_style_is_deterministic_and_changes_with_the_seed(style: str) -> None:
    ring = _ring()
    a = apply_style(ring, style, stroke_width=W, seed=0)
    _is_ink_image(a)
    np.testing.assert_array_equal(a, apply_style(ring, style, stroke_width=W, seed=0))
    # the seed's phase moves the marks along closed loops (as for beads and barbs)
    assert np.abs(a - apply_style(ring, style, stroke_width=W, seed=5)).mean() > 0.01


@pytest.mark.parametrize("style", VALIDATION_STYLE_NAMES)
def test_validation_style_ink_stays_within_1_9_w_of_the_centre_line(style: str) -> None:
    for degrees in (0, 30, -70):
        line, dist = _line_at(degrees)
        out = apply_style(line, style, stroke_width=W)[0]
        assert dist[out > 0.05].max() <= 1.9 * W, degrees
    for name, sketch in sample_sketches().items():  # against the smoothed centre line used
        p0, p1 = polyline_segments(resample(centreline(sketch[0], W), 3.0))
        dist = distance_field(sketch.shape[1:], p0, p1, 3 * W)
        out = apply_style(sketch, style, stroke_width=W)[0]
        assert dist[out > 0.05].max() <= 1.9 * W, name


@pytest.mark.parametrize("degrees", [0, 30, -70])
def test_ticks_are_regular_discrete_and_perpendicular(degrees: float) -> None:
    length, spacing = 300, 2.6 * W
    line, dist = _line_at(degrees, length)
    out = apply_style(line, "ticks", stroke_width=W)[0]
    assert (out >= line[0] - 1e-6).all()  # the stroke itself is kept
    plain_mask = line[0] > 0.5
    # what sticks out of the stroke: two tips per tick, one on each side
    tips = (out > 0.5) & (ndi.distance_transform_edt(~plain_mask) > 0.6 * W)
    labels, n = ndi.label(tips)
    centres = np.array(ndi.center_of_mass(tips, labels, range(1, n + 1)))
    t = math.radians(degrees)
    along_dir, normal = np.array([-math.sin(t), math.cos(t)]), np.array([math.cos(t), math.sin(t)])
    rel = centres - np.array(line.shape[1:]) / 2
    side = rel @ normal > 0
    for half in (side, ~side):
        assert half.sum() == pytest.approx(length / spacing, rel=0.15)
        gaps = np.diff(np.sort(rel[half] @ along_dir))
        assert gaps.std() < 0.1 * gaps.mean()  # evenly spaced
        assert gaps.mean() == pytest.approx(spacing, rel=0.1)
    # each tip on one side has its partner straight across the stroke: ticks at 90 degrees
    a, b = centres[side], centres[~side]
    for c in a:
        partner = b[np.argmin(np.hypot(*(b - c).T))]
        v = partner - c
        angle = math.degrees(math.atan2(-v[0], v[1])) % 180
        assert abs(_relative(angle, degrees) - 90) < 4
        assert np.hypot(*v) < 3.2 * W  # (and not the next tick's: 2.6 w along)
    assert dist[out > 0.5].max() == pytest.approx(1.6 * W + max(1.0, 0.35 * W) / 2, abs=1.0)


@pytest.mark.parametrize("degrees", [0, 30, -70])
def test_rope_is_slanted_strokes_across_the_line_without_a_centre_stroke(degrees: float) -> None:
    length, spacing = 300, 1.3 * W
    line, dist = _line_at(degrees, length)
    out = apply_style(line, "rope", stroke_width=W)[0]
    on_centre = (out > 0.5)[dist < 0.5]
    assert 0.15 < on_centre.mean() < 0.6  # crossed by the strokes, not drawn along
    # the strokes are separate: about length / spacing of them, all at 45 degrees (one
    # handedness) to the line, 2.8 w long (plus their round caps)
    labels, n = ndi.label(out > 0.5)
    assert n == pytest.approx(length / spacing, rel=0.15)
    slants, extents = [], []
    for i in range(1, n + 1):
        angle, extent, _ = _orientation(out, labels == i)
        slants.append(_relative(angle, degrees))
        extents.append(extent)
    assert np.ptp(slants) < 10
    assert min(abs(np.median(slants) - 45), abs(np.median(slants) - 135)) < 3
    assert np.median(extents) == pytest.approx(2.8 * W + max(1.2, 0.3 * W), abs=2.0)
    # ink on both sides of the line, all along it
    t = math.radians(degrees)
    normal = np.array([math.cos(t), math.sin(t)])
    yy, xx = np.mgrid[: out.shape[0], : out.shape[1]].astype(float)
    offset = (yy - out.shape[0] / 2) * normal[0] + (xx - out.shape[1] / 2) * normal[1]
    ink = out > 0.5
    for half in (offset > 0.5 * W, offset < -0.5 * W):
        assert (ink & half).sum() > 0.25 * (ink.sum() / 2)
