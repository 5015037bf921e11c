"""Stroke width estimation and stroke weight adjustment on drawn lines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage as ndi

from sketchpatch.imaging.strokes import (
    adjust_stroke_weight,
    estimate_stroke_width,
    iterations_to_match,
)


def drawn_line(width: float, angle: float, size: int = 160, offset: float = 0.3) -> np.ndarray:
    """``(1, size, size)`` antialiased round-capped straight line (ink = 1), ~0.7 size long."""
    yy, xx = np.mgrid[:size, :size].astype(np.float64)
    c = size / 2 + offset
    a = math.radians(angle)
    across = np.abs(-(xx - c) * math.sin(a) + (yy - c) * math.cos(a))
    along = np.abs((xx - c) * math.cos(a) + (yy - c) * math.sin(a))
    half_len = 0.35 * size
    dist = np.where(along < half_len, across, np.hypot(across, along - half_len))
    return np.clip(width / 2 + 0.5 - dist, 0, 1).astype(np.float32)[None]


@pytest.mark.parametrize("width", [3, 4, 5, 6, 8, 10, 13, 16, 20])
@pytest.mark.parametrize("angle", [0, 17, 45, 72, 90])
def test_estimate_matches_drawn_width(width: int, angle: int) -> None:
    est = estimate_stroke_width(drawn_line(width, angle))
    assert est == pytest.approx(width, abs=max(1.0, 0.1 * width))


def test_estimate_is_unbiased_over_angles_and_offsets() -> None:
    errors = [
        estimate_stroke_width(drawn_line(w, a, offset=o)) - w
        for w in (4, 7, 12)
        for a in (0, 30, 60)
        for o in (0.0, 0.5)
    ]
    assert abs(np.mean(errors)) < 0.3


def test_estimate_accepts_2d_and_multichannel() -> None:
    line = drawn_line(6, 30)
    assert estimate_stroke_width(line[0]) == pytest.approx(estimate_stroke_width(line))
    rgb = np.repeat(line, 3, axis=0)
    assert estimate_stroke_width(rgb) == pytest.approx(estimate_stroke_width(line))


def test_estimate_on_strokes_leaving_the_image() -> None:
    line = drawn_line(8, 0)[:, :, :100]  # runs out of the right edge
    assert estimate_stroke_width(line) == pytest.approx(8, abs=1.0)
    edge = drawn_line(8, 0)[:, 80:, :]  # cut lengthwise: half a stroke along the top edge
    assert estimate_stroke_width(edge) < 6  # the border counts as paper


def test_estimate_without_ink_raises() -> None:
    with pytest.raises(ValueError, match="no ink"):
        estimate_stroke_width(np.zeros((1, 32, 32), np.float32))


def test_adjust_zero_returns_a_copy() -> None:
    line = drawn_line(5, 20)
    out = adjust_stroke_weight(line, 0)
    assert out is not line
    np.testing.assert_array_equal(out, line)
    out[...] = 0
    assert line.max() == 1.0


@pytest.mark.parametrize("angle", [0, 45, 80])
@pytest.mark.parametrize("iterations", [1, 2, 3, 4])
def test_dilation_grows_about_two_px_per_iteration(angle: int, iterations: int) -> None:
    line = drawn_line(4, angle, size=128)
    out = adjust_stroke_weight(line, iterations)
    assert out.shape == line.shape and out.dtype == np.float32
    grown = estimate_stroke_width(out) - estimate_stroke_width(line)
    assert grown == pytest.approx(2 * iterations, abs=0.35 * iterations + 0.6)


@pytest.mark.parametrize("angle", [0, 45])
def test_erosion_thins_and_can_erase(angle: int) -> None:
    line = drawn_line(12, angle, size=128)
    thinner = adjust_stroke_weight(line, -2)
    assert estimate_stroke_width(thinner) == pytest.approx(8, abs=1.0)
    assert adjust_stroke_weight(line, -8).max() < 0.5  # a 12 px stroke cannot survive 16 px


def test_soft_morphology_thresholds_like_binary_morphology() -> None:
    line = drawn_line(5, 33, size=96)
    cross = ndi.generate_binary_structure(2, 1)
    square = ndi.generate_binary_structure(2, 2)
    for level in (0.25, 0.5, 0.75):
        mask = line[0] > level
        grown = ndi.binary_dilation(ndi.binary_dilation(mask, cross), square)
        np.testing.assert_array_equal(adjust_stroke_weight(line, 2)[0] > level, grown)
        shrunk = ndi.binary_erosion(mask, cross, border_value=0)
        np.testing.assert_array_equal(adjust_stroke_weight(line, -1)[0] > level, shrunk)


def test_soft_keeps_antialiasing_and_binary_mode_does_not() -> None:
    line = drawn_line(5, 33, size=96)
    soft = adjust_stroke_weight(line, 2)
    hard = adjust_stroke_weight(line, 2, soft=False)
    grey = (soft > 0.05) & (soft < 0.95)
    assert grey.sum() > 50
    assert set(np.unique(hard)) <= {0.0, 1.0}
    assert soft.min() >= 0.0 and soft.max() <= 1.0


def test_iterations_to_match_rounding() -> None:
    assert iterations_to_match(4, 10) == 3
    assert iterations_to_match(10, 4) == -3
    assert iterations_to_match(6, 6) == 0
    assert iterations_to_match(6, 7) == 0  # half an iteration: the smaller change wins
    assert iterations_to_match(6, 5) == 0
    assert iterations_to_match(6, 9) == 1
    assert iterations_to_match(6, 9.2) == 2
    assert iterations_to_match(9, 6) == -1
    with pytest.raises(ValueError):
        iterations_to_match(0, 5)


@pytest.mark.parametrize(("start", "target"), [(3, 9), (4, 12), (14, 6), (10, 5)])
def test_matching_then_adjusting_reaches_the_target(start: int, target: int) -> None:
    line = drawn_line(start, 25, size=128)
    n = iterations_to_match(estimate_stroke_width(line), target)
    out = adjust_stroke_weight(line, n)
    assert estimate_stroke_width(out) == pytest.approx(target, abs=1.5)
