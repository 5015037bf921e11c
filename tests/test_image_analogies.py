"""Tests of the Image Analogies baseline on small synthetic stroke images."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt
from skimage.draw import circle_perimeter, line

from sketchpatch.baselines import image_analogies as ia
from sketchpatch.baselines.image_analogies import image_analogies

BAND = 5.0


def _strokes(size: int, seed: int) -> np.ndarray:
    """One-pixel centrelines of a few random lines and one circle, ``(size, size)`` bool."""
    rng = np.random.default_rng(seed)
    mask = np.zeros((size, size), dtype=bool)
    lo, hi = size // 8, size - size // 8
    for _ in range(3):
        rr, cc = line(*rng.integers(lo, hi, size=4))
        mask[rr, cc] = True
    rad = size // 6
    r0, c0 = rng.integers(lo + rad, hi - rad, size=2)
    rr, cc = circle_perimeter(r0, c0, rad, shape=mask.shape)
    mask[rr, cc] = True
    return mask


def _pair(centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Plain thick strokes and a hatched-band style of them, ``(1, H, W)`` float32 ink."""
    dist = distance_transform_edt(~centre)
    plain = np.clip(2.5 - dist, 0.0, 1.0)
    yy, xx = np.mgrid[0 : centre.shape[0], 0 : centre.shape[1]]
    hatch = (np.mod(xx + yy, 4) < 2).astype(np.float64)
    inside = np.clip(BAND - 0.5 - dist, 0.0, 1.0)
    outline = np.clip(1.0 - np.abs(dist - BAND), 0.0, 1.0)
    styled = np.maximum(outline, inside * hatch)
    return plain[None].astype(np.float32), styled[None].astype(np.float32)


@pytest.fixture(scope="module")
def exemplar() -> tuple[np.ndarray, np.ndarray]:
    return _pair(_strokes(80, seed=1))


@pytest.fixture(scope="module")
def target() -> tuple[np.ndarray, np.ndarray]:
    centre = _strokes(96, seed=2)
    b, _ = _pair(centre)
    return b, distance_transform_edt(~centre)


@pytest.fixture(scope="module")
def result(exemplar, target) -> tuple[np.ndarray, float]:
    a, a_styled = exemplar
    b, _ = target
    start = time.perf_counter()
    out = image_analogies(a, a_styled, b, levels=3, seed=0)
    return out, time.perf_counter() - start


def test_shape_range_and_speed(result, target):
    out, seconds = result
    b, _ = target
    assert out.shape == b.shape
    assert out.dtype == np.float32
    assert out.min() >= 0.0 and out.max() <= 1.0
    assert seconds < 5.0


def test_pixels_are_copies_of_a_styled(exemplar, result):
    _, a_styled = exemplar
    out, _ = result
    assert np.isin(out, a_styled).all()


def test_identity_analogy_reproduces_a_styled(exemplar):
    a, a_styled = exemplar
    out = image_analogies(a, a_styled, a, levels=2, seed=0)
    assert np.abs(out - a_styled).mean() < 0.05
    assert (out == a_styled).mean() > 0.9


def test_ornament_follows_b_strokes(result, target):
    out, _ = result
    _, dist = target
    ink = out[0]
    assert ink.sum() > 0.05 * (dist <= BAND).sum()
    # The styled ink sits on a band around B's centrelines, not elsewhere.
    near = dist <= BAND + 1.5
    assert ink[near].sum() / ink.sum() > 0.95
    # Inside the band it is hatched along x + y = const: half covered, constant along the
    # anti-diagonal, alternating along the diagonal.
    core = np.zeros_like(near)
    core[1:-1, 1:-1] = dist[1:-1, 1:-1] <= BAND - 2
    inner = ink[core]
    assert 0.25 < inner.mean() < 0.75
    ys, xs = np.nonzero(core)
    along = np.abs(ink[ys, xs] - ink[ys + 1, xs - 1]).mean()
    across = np.abs(ink[ys, xs] - ink[ys + 1, xs + 1]).mean()
    assert along < 0.5 * across


def test_deterministic_for_seed(exemplar, target, result):
    a, a_styled = exemplar
    b, _ = target
    again = image_analogies(a, a_styled, b, levels=3, seed=0)
    np.testing.assert_array_equal(again, result[0])


def test_colour_and_progress(exemplar):
    a, a_styled = exemplar
    a3 = np.repeat(a[:, :48, :48], 3, axis=0)
    as3 = np.stack([a_styled[0, :48, :48], a_styled[0, :48, :48] * 0.5, a[0, :48, :48]])
    b3 = np.repeat(a[:, 8:48, 4:44], 3, axis=0)
    calls: list[tuple[int, float]] = []
    out = image_analogies(
        a3,
        as3,
        b3,
        levels=2,
        search="static",
        progress=lambda lev, frac: calls.append((lev, frac)),
    )
    assert out.shape == b3.shape
    assert {lev for lev, _ in calls} == {0, 1}
    assert all(0.0 < frac <= 1.0 for _, frac in calls)
    assert [frac for lev, frac in calls if lev == 1][-1] == 1.0
    # Channels are copied together from one pixel of A'.
    flat = as3.reshape(3, -1).T
    got = out.reshape(3, -1).T
    assert all((flat == px).all(axis=1).any() for px in got[::37])


@pytest.mark.parametrize("noisy", [False, True])
def test_wavefront_order_equals_scanline_order(noisy: bool):
    """The vectorised wavefront sweep gives the sequential scan-line result (exact search)."""
    rng = np.random.default_rng(3)
    a, a_styled = _pair(_strokes(20, seed=4))
    b, _ = _pair(_strokes(18, seed=5))
    a_g, as_g, b_g = a[0], a_styled[0], b[0]
    if noisy:
        a_g = np.clip(a_g + 0.1 * rng.random(a_g.shape, dtype=np.float32), 0, 1)
    ker = ia._make_kernels(5, 3)
    a_feat = np.concatenate(
        [ia._static_features(a_g, None, None, ker), ia._causal_features(as_g, ker)], axis=1
    )
    b_static = ia._static_features(b_g, None, None, ker)
    index = ia._Index(a_feat, "brute", 25, np.random.default_rng(0))
    factor = 3.0
    fast = ia._synthesise_level(
        a_feat, as_g, a_g.shape, b_static, b_g.shape, index, None, factor, ker, None
    )

    # Plain sequential scan-line loop over the same features.
    hb, wb = b_g.shape
    ha, wa = a_g.shape
    src = np.full((hb, wb), -1)
    styled = np.zeros((hb, wb), dtype=np.float32)
    w_c = ker.fine_w[ker.causal_idx]
    for y in range(hb):
        for x in range(wb):
            causal = np.zeros(len(ker.causal_off), dtype=np.float32)
            cands = []
            for j, (dy, dx) in enumerate(ker.causal_off):
                ry, rx = y + dy, x + dx
                if 0 <= ry < hb and 0 <= rx < wb:
                    causal[j] = styled[ry, rx]
                    sy, sx = divmod(int(src[ry, rx]), wa)
                    cy, cx = sy - dy, sx - dx
                    if 0 <= cy < ha and 0 <= cx < wa:
                        cands.append(cy * wa + cx)
            fq = np.concatenate([b_static[y * wb + x], causal * w_c])[None]
            p_app = int(index.query(fq)[0])
            d_app = ((a_feat[p_app] - fq[0]) ** 2).sum()
            p = p_app
            if cands:
                d = ((a_feat[np.array(cands)] - fq) ** 2).sum(axis=1)
                if d.min() <= d_app * factor:
                    p = cands[int(np.argmin(d))]
            src[y, x] = p
            styled[y, x] = as_g.ravel()[p]
    np.testing.assert_array_equal(fast, src.ravel())


def test_rejects_bad_arguments(exemplar):
    a, a_styled = exemplar
    with pytest.raises(ValueError):
        image_analogies(a, a_styled[:, :10], a)
    with pytest.raises(ValueError):
        image_analogies(a, a_styled, a, patch=4)
    with pytest.raises(ValueError):
        image_analogies(a, a_styled, a, search="nope")
