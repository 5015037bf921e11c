from dataclasses import replace

import numpy as np
import pytest

from sketchpatch.data.mining import MiningConfig, mine_exemplars, mine_patches, rotations
from sketchpatch.stages.mining import mine_cached, mining_key

FAST = MiningConfig(rotation_step=90.0, stride=16)


def test_identical_inputs_give_identical_stacks(paired_images):
    _, plain = paired_images
    patches = mine_patches([plain, plain.copy()], FAST)
    assert patches.shape[1:] == (2, 1, 64, 64) and len(patches) > 10
    assert np.array_equal(patches[:, 0], patches[:, 1])


def test_one_pixel_shift_of_styled_shifts_every_patch(paired_images):
    styled, plain = paired_images
    plain = plain.copy()  # corner dots: the crop box spans all the styled ink
    plain[0, 1:3, 1:3] = plain[0, -3:-1, -3:-1] = 1.0
    shifted = np.roll(styled, 1, axis=1)  # down by one pixel
    cfg = MiningConfig(rotation_step=360.0, stride=8)
    a = mine_patches([styled, plain], cfg)
    b = mine_patches([shifted, plain], cfg)
    assert len(a) == len(b) and np.array_equal(a[:, 1], b[:, 1])
    assert np.array_equal(a[:, 0, :, :-1], b[:, 0, :, 1:])
    assert not np.array_equal(a[:, 0], b[:, 0])


def test_ink_fraction_bounds_respected(paired_images):
    _, plain = paired_images
    cfg = MiningConfig(rotation_step=45.0, stride=8, ink_min=0.2, ink_max=0.5)
    patches = mine_patches([plain], cfg)
    frac = (patches[:, 0] > 50).mean(axis=(1, 2, 3))
    assert patches.dtype == np.uint8 and frac.min() >= 0.2 - 1e-9 and frac.max() <= 0.5 + 1e-9


def test_rotations_cover_full_turn():
    assert len(rotations(8.0)) == 45 and rotations(8.0)[-1] == 352.0


def test_cache_reused_and_keyed_by_settings(paired_images, tmp_path):
    styled, plain = paired_images
    p1 = mine_cached([(styled, plain)], FAST, tmp_path)
    mtime = p1.stat().st_mtime_ns
    assert mine_cached([(styled, plain)], FAST, tmp_path) == p1 and p1.stat().st_mtime_ns == mtime
    other = MiningConfig(rotation_step=90.0, stride=24)
    assert mining_key([(styled, plain)], other) != mining_key([(styled, plain)], FAST)
    assert not list(tmp_path.glob("*.tmp"))
    assert np.load(p1).shape[1] == 2


def test_empty_mining_raises_and_leaves_no_file(tmp_path):
    tiny = np.zeros((1, 100, 100), np.float32)
    tiny[0, 50, 50] = 1.0
    with pytest.raises(ValueError, match="no patch"):
        mine_cached([(tiny,)], FAST, tmp_path)
    assert not list(tmp_path.iterdir())


def test_max_patches_caps_the_total_over_exemplars(paired_images):
    styled, plain = paired_images
    cfg = MiningConfig(rotation_step=90.0, stride=16)
    full = mine_exemplars([[styled, plain], [styled, plain]], cfg)
    capped = mine_exemplars([[styled, plain], [styled, plain]], replace(cfg, max_patches=10))
    assert len(full) > 10 and len(capped) == 10
    again = mine_exemplars([[styled, plain], [styled, plain]], replace(cfg, max_patches=10))
    assert np.array_equal(capped, again)
