"""Independent, non-overlapping patch translation (the PBCG / pix2pix baselines and the
paper table's independent-patch cells): tiling, blank tiles, clean-up."""

from __future__ import annotations

import numpy as np

from sketchpatch.baselines.patchwise import translate_tiles


def _sketch() -> np.ndarray:
    ink = np.zeros((1, 150, 170), np.float32)
    ink[0, 30:36, 20:150] = 1.0  # a horizontal bar
    ink[0, 30:120, 100:106] = 0.8  # a vertical bar
    return ink


def test_identity_reproduces_the_sketch():
    sketch = _sketch()
    calls = []

    def identity(batch: np.ndarray) -> np.ndarray:
        calls.append(batch.shape[0])
        return batch.copy()

    result = translate_tiles(sketch, identity, patch=64, pad=40, blank_empty=True)
    assert result.styled.shape == sketch.shape and result.styled.dtype == np.float32
    np.testing.assert_array_equal(result.styled, sketch)
    assert tuple(result.grid.origin) == (30 - 40, 20 - 40)
    # ink box 90 x 130 + 2 * 40 pad -> 3 x 4 tiles; only the tiles holding ink are translated
    assert sum(calls) < 12 and all(n <= 64 for n in calls)


def test_whole_tiles_are_pasted_without_stitching():
    sketch = _sketch()

    def solid(batch: np.ndarray) -> np.ndarray:
        return np.ones_like(batch)

    result = translate_tiles(sketch, solid, patch=64, pad=40, blank_empty=True)
    out, (y0, x0) = result.styled, result.grid.origin
    ys, xs = np.nonzero(out[0])
    # every inked pixel lies on a tile that is all ink, tiles start on the 64 px lattice
    assert (out[0][sketch[0] > 0.5] == 1).all()
    assert set(np.unique((ys - y0) // 64)) <= {0, 1, 2}
    tiles = {((y - y0) // 64, (x - x0) // 64) for y, x in zip(ys, xs, strict=True)}
    for r, c in tiles:
        window = out[
            0, max(y0 + 64 * r, 0) : y0 + 64 * (r + 1), max(x0 + 64 * c, 0) : x0 + 64 * (c + 1)
        ]
        assert (window == 1).all()
    blank = translate_tiles(np.zeros_like(sketch), solid)
    assert not blank.styled.any() and blank.grid is None and blank.empty


def test_blank_empty_drops_faint_ink_of_untranslated_tiles():
    sketch = _sketch()
    sketch[0, 140, 160] = 0.1  # below the ink threshold, on a tile without ink

    def invert(batch: np.ndarray) -> np.ndarray:
        return 1.0 - batch

    kept = translate_tiles(sketch, invert, patch=64, pad=40)
    blank = translate_tiles(sketch, invert, patch=64, pad=40, blank_empty=True)
    assert kept.styled[0, 140, 160] == np.float32(0.1) and blank.styled[0, 140, 160] == 0
    inked = blank.styled > 0
    np.testing.assert_array_equal(blank.styled[inked], kept.styled[inked])


def test_clean_level_removes_faint_grey_on_paper_only():
    sketch = _sketch()

    def greyish(batch: np.ndarray) -> np.ndarray:
        return np.maximum(batch, 0.1)

    raw = translate_tiles(sketch, greyish, blank_empty=True).styled
    clean = translate_tiles(sketch, greyish, blank_empty=True, clean_level=0.15).styled
    assert (raw[sketch == 0] > 0).any()  # inked tiles left faint grey on the paper
    assert not clean[sketch == 0].any()
    np.testing.assert_array_equal(clean[sketch > 0], raw[sketch > 0])
