"""Tests of the GPDM baseline (patch-distribution matching by SWD) on tiny synthetic images."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from scipy.ndimage import distance_transform_edt
from skimage.draw import line

from sketchpatch.baselines.gpdm import (
    gpdm_transfer,
    patch_swd,
    pyramid_sizes,
    sample_patches,
    sliced_wasserstein,
)

# Tiny, fast settings shared by the runs below.
FAST = dict(patch=5, n_projections=16, n_patches=512, coarsest=24, steps=6, lr=0.05)


def _plain(shape: tuple[int, int], seed: int) -> np.ndarray:
    """A few 3 px wide random lines, ``(1, H, W)`` float32 ink."""
    rng = np.random.default_rng(seed)
    centre = np.zeros(shape, dtype=bool)
    for _ in range(3):
        r0, r1 = rng.integers(4, shape[0] - 4, size=2)
        c0, c1 = rng.integers(4, shape[1] - 4, size=2)
        rr, cc = line(r0, c0, r1, c1)
        centre[rr, cc] = True
    dist = distance_transform_edt(~centre)
    return np.clip(2.0 - dist, 0.0, 1.0)[None].astype(np.float32)


def _styled(plain: np.ndarray) -> np.ndarray:
    """A 'double line' style of a plain image: an outline band around its strokes."""
    dist = distance_transform_edt(plain[0] < 0.5)
    return np.clip(1.0 - np.abs(dist - 3.0), 0.0, 1.0)[None].astype(np.float32)


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def content() -> np.ndarray:
    return _plain((40, 48), seed=1)


@pytest.fixture(scope="module")
def style() -> np.ndarray:
    return _styled(_plain((36, 36), seed=2))


@pytest.fixture(scope="module")
def result(content, style) -> np.ndarray:
    return gpdm_transfer(content, style, seed=0, **FAST)


def test_shape_dtype_range(content, result):
    assert result.shape == content.shape
    assert result.dtype == np.float32
    assert result.min() >= 0.0 and result.max() <= 1.0


def test_deterministic_for_seed(content, style, result):
    again = gpdm_transfer(content, style, seed=0, **FAST)
    np.testing.assert_array_equal(again, result)
    other = gpdm_transfer(content, style, seed=1, **FAST)
    assert not np.array_equal(other, result)


def test_zero_steps_is_the_resized_content(content, style):
    out = gpdm_transfer(content, style, **{**FAST, "steps": 0})
    # Down and up through the pyramid blurs, but the layout is the content's.
    assert np.abs(out - content).mean() < 0.1
    assert np.corrcoef(out.ravel(), content.ravel())[0, 1] > 0.8


def test_swd_zero_for_identical_and_grows_with_difference(style):
    assert patch_swd(style, style, patch=5, n_patches=None) < 1e-10
    rng = np.random.default_rng(0)
    noise = rng.standard_normal(style.shape).astype(np.float32)
    near = patch_swd(style, np.clip(style + 0.05 * noise, 0, 1), patch=5, n_patches=None)
    far = patch_swd(style, np.clip(style + 0.3 * noise, 0, 1), patch=5, n_patches=None)
    blank = patch_swd(style, np.zeros_like(style), patch=5, n_patches=None)
    assert 1e-6 < near < far
    assert blank > near


def test_swd_of_sets_of_different_sizes():
    gen = torch.Generator().manual_seed(0)
    x = torch.rand(300, 12, generator=gen)
    # The same distribution, twice as many samples: the resampled quantiles nearly agree.
    same = sliced_wasserstein(x, torch.cat([x, x]), 32, torch.Generator().manual_seed(1))
    other = sliced_wasserstein(x, torch.cat([x, x]) * 0.5, 32, torch.Generator().manual_seed(1))
    assert float(same) < 1e-3 * float(other)
    with pytest.raises(ValueError):
        sliced_wasserstein(x, torch.rand(10, 5), 8, gen)


def test_sample_patches_are_windows():
    img = torch.arange(2 * 6 * 7, dtype=torch.float32).reshape(2, 6, 7)
    allp = sample_patches(img, 3, None)
    assert allp.shape == ((6 - 2) * (7 - 2), 2 * 9)
    np.testing.assert_array_equal(allp[0].numpy(), img[:, :3, :3].reshape(-1).numpy())
    np.testing.assert_array_equal(allp[-1].numpy(), img[:, 3:, 4:].reshape(-1).numpy())
    some = sample_patches(img, 3, 7, torch.Generator().manual_seed(0))
    assert some.shape == (7, 18)
    rows = {tuple(r) for r in allp.numpy().tolist()}
    assert all(tuple(r) in rows for r in some.numpy().tolist())
    assert len({tuple(r) for r in some.numpy().tolist()}) == 7  # without replacement


def test_steps_reduce_the_loss(content, style):
    history: list[tuple[int, float]] = []
    settings = {**FAST, "coarsest": 64, "steps": 40, "n_patches": None}  # one level
    out = gpdm_transfer(content, style, history=history, **settings)
    assert {level for level, _ in history} == {0}
    losses = np.array([loss for _, loss in history])
    assert losses[-8:].mean() < 0.5 * losses[:8].mean()
    kw = dict(patch=5, n_patches=None, n_projections=64)
    assert patch_swd(out, style, **kw) < 0.5 * patch_swd(content, style, **kw)


def test_levels_and_progress(content, style):
    calls: list[tuple[int, int]] = []
    history: list[tuple[int, float]] = []
    gpdm_transfer(
        content, style, progress=lambda k, n: calls.append((k, n)), history=history, **FAST
    )
    n = len(pyramid_sizes(content.shape[1:], coarsest=FAST["coarsest"], min_side=5))
    assert n > 1
    assert calls == [(k, n) for k in range(n)]
    assert len(history) == n * FAST["steps"]


def test_pyramid_sizes():
    sizes = pyramid_sizes((384, 460), 0.75, 192)
    assert sizes[-1] == (384, 460)
    assert min(sizes[0]) <= 192 < min(sizes[1])
    for (h0, _), (h1, _) in zip(sizes[:-1], sizes[1:], strict=True):
        assert h0 / h1 == pytest.approx(0.75, abs=0.02)
    assert pyramid_sizes((20, 30), 0.75, 32) == [(20, 30)]
    with pytest.raises(ValueError):
        pyramid_sizes((20, 30), 1.5, 8)


def test_rgb(content, style):
    rgb_c = np.concatenate([content, 0.5 * content, np.zeros_like(content)])
    rgb_s = np.concatenate([style, style[:, ::-1], 0.3 * style])
    out = gpdm_transfer(rgb_c, rgb_s, **FAST)
    assert out.shape == (3, *content.shape[1:]) and out.dtype == np.float32
    assert out.min() >= 0.0 and out.max() <= 1.0
    # Output channels follow the style.
    assert gpdm_transfer(content, rgb_s, **FAST).shape == (3, *content.shape[1:])
    assert gpdm_transfer(rgb_c, style, **FAST).shape == content.shape


@pytest.mark.parametrize(
    "c_shape, s_shape",
    [
        ((1, 0, 20), (1, 20, 20)),  # empty content
        ((1, 20, 20), (1, 20, 0)),  # empty style
        ((20, 20), (1, 20, 20)),  # no channel axis
        ((1, 20, 20), (1, 1, 20, 20)),  # a batch axis
        ((4, 20, 20), (1, 20, 20)),  # four channels
        ((1, 20, 20), (1, 3, 20)),  # style smaller than a patch
    ],
)
def test_bad_inputs_raise(c_shape, s_shape):
    with pytest.raises(ValueError):
        gpdm_transfer(np.zeros(c_shape, np.float32), np.zeros(s_shape, np.float32), **FAST)


def test_bad_settings_raise(content, style):
    bad = np.full_like(content, np.nan)
    with pytest.raises(ValueError):
        gpdm_transfer(bad, style, **FAST)
    for key, value in (("steps", -1), ("lr", 0.0), ("n_projections", 0), ("n_patches", 0)):
        with pytest.raises(ValueError):
            gpdm_transfer(content, style, **{**FAST, key: value})
