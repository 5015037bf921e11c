import numpy as np
import pytest

from sketchpatch.data.datasets import HybridPatchDataset, SeededSampler
from sketchpatch.data.hybrid import extents_mask, make_hybrid, sample_extents


@pytest.mark.parametrize("rule", ["paper", "reference"])
def test_extents_in_bounds_and_plain_fraction(rule):
    rng = np.random.default_rng(0)
    draws = np.array([sample_extents(rng, 64, rule, delta=8) for _ in range(4000)])
    assert draws.min() >= 0
    if rule == "paper":
        assert draws.max() <= 24
        zero_fraction = (draws == 0).mean()  # each integer is 0 with probability 0.5
        assert abs(zero_fraction - 0.5) < 0.03
    else:
        nonzero = draws[draws > 0]
        assert nonzero.min() >= 4 and nonzero.max() <= 32
        all_plain = (draws.sum(axis=1) == 0).mean()  # 0.5 + 0.5 * (1/2)^4
        assert abs(all_plain - (0.5 + 0.5 / 16)) < 0.03


def test_hybrid_is_styled_inside_mask_plain_outside():
    rng = np.random.default_rng(1)
    styled = rng.random((1, 64, 64)).astype(np.float32)
    plain = rng.random((1, 64, 64)).astype(np.float32)
    mask = extents_mask((5, 0, 12, 3), 64)
    hybrid = make_hybrid(styled, plain, mask)
    assert np.array_equal(hybrid[:, mask], styled[:, mask])
    assert np.array_equal(hybrid[:, ~mask], plain[:, ~mask])
    assert mask[:5].all() and mask[:, :12].all() and mask[:, -3:].all() and not mask[30, 30]


def _patches(n=20, seed=0):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, size=(n, 2, 1, 64, 64), dtype=np.uint8)


def test_dataset_sample_consistency_and_determinism():
    ds = HybridPatchDataset(_patches(), rule="reference")
    sampler = SeededSampler(len(ds), seed=3)
    items = list(sampler)
    a, b = ds[items[0]], ds[items[0]]
    for k in a:
        assert np.array_equal(a[k].numpy(), b[k].numpy())
    for item in items:
        s = ds[item]
        m = s["mask"][0].bool().numpy()
        assert np.array_equal(s["hybrid"].numpy()[:, m], s["styled"].numpy()[:, m])
        assert np.array_equal(s["hybrid"].numpy()[:, ~m], s["plain"].numpy()[:, ~m])


def test_sampler_changes_across_epochs_not_runs():
    s1, s2 = SeededSampler(50, seed=0), SeededSampler(50, seed=0)
    first = list(s1)
    assert first == list(s2)
    s1.set_epoch(1)
    assert list(s1) != first
    assert sorted(i for i, _ in first) == list(range(50))


def test_self_strips_put_the_generators_own_output_in_the_styled_border():
    import torch

    from helpers import TINY
    from sketchpatch.models.st_gan import SeamlessTranslationGAN

    torch.manual_seed(0)
    plain = torch.rand(6, 1, 64, 64) * 2 - 1
    styled = torch.rand(6, 1, 64, 64) * 2 - 1
    mask = torch.zeros(6, 1, 64, 64)
    mask[:, :, :16] = 1.0  # the top strip is styled
    hybrid = torch.where(mask > 0, styled, plain)
    border = mask.to(torch.uint8) > 0  # the batch's mask as the dataset yields it (uint8 0/1)
    off = SeamlessTranslationGAN(**TINY)
    assert torch.equal(off.own_strip_hybrids(hybrid, plain, border), hybrid)  # the true style
    model = SeamlessTranslationGAN(**TINY, self_strips=1.0)
    mixed = model.own_strip_hybrids(hybrid, plain, border)
    with torch.no_grad():
        own = model.generator(plain)
    assert torch.allclose(mixed[:, :, :16], own[:, :, :16])  # the border: G's own output
    assert torch.equal(mixed[:, :, 16:], plain[:, :, 16:])  # the inside stays plain
    half = SeamlessTranslationGAN(**TINY, self_strips=0.5)
    big = [t.repeat(10, 1, 1, 1) for t in (hybrid, plain, border)]  # 60 hybrids
    mixed = half.own_strip_hybrids(*big)
    picked = [not torch.equal(a, b) for a, b in zip(mixed, big[0], strict=True)]
    assert 15 <= sum(picked) <= 45
