"""Clean-up of quilted canvases: faint paper grey and invented islands."""

from __future__ import annotations

import numpy as np

from sketchpatch.quilting.cleanup import clean_paper, drop_detached, drop_islands


def test_clean_paper_only_touches_faint_pixels_on_paper():
    plain = np.zeros((1, 8, 8), np.float32)
    plain[0, 2, 2] = 0.05  # faint antialiased input pixel
    styled = np.full((1, 8, 8), 0.1, np.float32)
    styled[0, 4, 4] = 0.9
    styled[0, 2, 2] = 0.05
    out = clean_paper(styled, plain, 0.15)
    assert out[0, 4, 4] == 0.9 and out[0, 2, 2] == 0.05
    assert np.count_nonzero(out) == 2
    assert clean_paper(styled, plain, 0.0) is styled


def test_drop_islands_keeps_extensions_and_drops_inventions():
    before = np.zeros((1, 20, 20), np.float32)
    before[0, 5, 2:8] = 1.0  # a stroke
    after = before.copy()
    after[0, 5, 8:12] = 1.0  # the stroke continued by a margin patch: kept
    after[0, 15:18, 15] = 1.0  # a line drawn from nothing: dropped
    out = drop_islands(after, before)
    assert out[0, 5, 2:12].min() == 1.0
    assert out[0, 15:18, 15].max() == 0.0
    assert np.array_equal(drop_islands(before, before), before)


def test_drop_detached_clears_stray_fragments_and_keeps_ornaments():
    plain = np.zeros((1, 80, 80), np.float32)
    plain[0, 38:42, 10:70] = 1.0  # one horizontal stroke
    styled = np.zeros_like(plain)
    styled[0, 34:36, 10:70] = 1.0  # an outline 2-4 px off the stroke: kept
    styled[0, 44:46, 10:70] = 1.0
    styled[0, 20:34, 30:32] = 1.0  # a spike attached to the outline, reaching far out: kept
    styled[0, 70:74, 60:64] = 1.0  # a fragment 28 px from the stroke: cleared
    styled[0, 5, 5] = 0.1  # faint haze far away: cleared
    styled[0, 33, 40] = 0.1  # faint rim of the kept outline: kept
    out = drop_detached(styled, plain, reach=12)
    assert out[0, 70:74, 60:64].max() == 0.0 and out[0, 5, 5] == 0.0
    kept = np.ones((80, 80), bool)
    kept[70:74, 60:64] = kept[5, 5] = False
    np.testing.assert_array_equal(out[0][kept], styled[0][kept])
    assert drop_detached(styled, plain, reach=0) is styled
    assert drop_detached(styled, np.zeros_like(plain), reach=12) is styled
