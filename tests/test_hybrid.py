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


def _stroke_pair(row: int, width: int = 6, gap: int = 3):
    """A horizontal plain stroke centred at ``row`` and its double-line style: a line
    ``gap`` px above and below it (a decoration that spills past the stroke)."""
    plain = np.zeros((1, 64, 64), np.uint8)
    styled = np.zeros((1, 64, 64), np.uint8)
    top, bottom = row - width // 2, row + width // 2
    plain[0, top:bottom, 4:60] = 255
    styled[0, top - gap : top - gap + 2, 4:60] = 255
    styled[0, bottom + gap - 2 : bottom + gap, 4:60] = 255
    return styled, plain


def test_spill_scores_find_the_edge_past_a_stroke_inside_the_strip():
    from sketchpatch.data.hybrid import spill_scores

    styled, plain = _stroke_pair(12)  # plain rows 9..14, lower line rows 16..17
    scores = spill_scores(styled[0] > 0, plain[0] > 0, 4, 32)
    best = 4 + int(np.argmax(scores))
    assert 15 <= best <= 17 and scores.max() > 0  # the edge right past the plain stroke
    assert scores[40 - 4 - 10 :].sum() == 0  # edges far below the stroke spill nothing
    assert spill_scores(styled[0] > 0, np.zeros((64, 64), bool), 4, 32).sum() == 0  # no source


def test_spill_extents_move_only_bordered_sides_to_spill_edges():
    from sketchpatch.data.hybrid import spill_extents

    styled, plain = _stroke_pair(12)
    rng = np.random.default_rng(0)
    for _ in range(20):
        t, b, left, r = spill_extents(rng, styled, plain, (30, 0, 8, 0))
        assert 15 <= t <= 17  # moved to where the lower line leaves its plain source
        assert (b, r) == (0, 0)  # no border stays no border
        assert left == 8  # no spill along columns: the drawn extent stays


def test_dataset_spill_share_changes_only_bordered_hybrids():
    from sketchpatch.data.hybrid import spill_extents

    styled, plain = _stroke_pair(12)
    patches = np.stack([np.stack([styled, plain])] * 8)
    spilled = HybridPatchDataset(patches, rule="reference", flip=False, spill=1.0)
    drawn = HybridPatchDataset(patches, rule="reference", flip=False)
    moved = 0
    for seed in range(40):
        a, b = spilled[(0, seed)], drawn[(0, seed)]
        rng = np.random.default_rng(seed)
        rng.integers(len(patches))  # the real patch's draw
        extents = sample_extents(rng, 64, "reference", 8)
        if not any(extents):  # a fully plain hybrid stays fully plain
            assert not a["mask"].any() and not b["mask"].any()
            continue
        assert rng.random() < 1.0
        expected = extents_mask(spill_extents(rng, styled, plain, extents), 64)
        assert np.array_equal(a["mask"][0].numpy() > 0, expected)
        assert np.array_equal(b["mask"][0].numpy() > 0, extents_mask(extents, 64))
        moved += extents[0] > 0 and not np.array_equal(expected, extents_mask(extents, 64))
    assert moved > 0  # top borders were moved to the spill edge
    with pytest.raises(ValueError, match="spill"):
        HybridPatchDataset(patches, spill=1.5)


def test_ringed_crops_draw_window_extents_and_style_the_ring_beside_styled_sides():
    from sketchpatch.data.hybrid import ringed_extents

    assert ringed_extents((10, 0, 4, 0), 8) == (18, 0, 12, 0)
    assert ringed_extents((0, 0, 0, 0), 8) == (0, 0, 0, 0)
    rng = np.random.default_rng(0)
    patches = (rng.random((12, 2, 1, 80, 80)) > 0.5).astype(np.uint8) * 255
    ds = HybridPatchDataset(patches, rule="reference", flip=False, context=8)
    bordered = 0
    for index, seed in [(i, s) for i in range(12) for s in range(4)]:
        draw = np.random.default_rng(seed)  # the dataset's draws: the real patch, then extents
        draw.integers(len(patches))
        extents = sample_extents(draw, 64, "reference", 8)  # drawn for the 64 px window
        mask = ds[(index, seed)]["mask"][0].bool().numpy()
        assert np.array_equal(mask, extents_mask(ringed_extents(extents, 8), 80))
        bordered += any(extents)
    assert 0 < bordered < 48
    with pytest.raises(ValueError, match="context"):
        HybridPatchDataset(patches, context=40)


def test_st_losses_see_the_centre_window_only():
    import torch

    from helpers import TINY
    from sketchpatch.models.st_gan import SeamlessTranslationGAN

    model = SeamlessTranslationGAN(**TINY, context=8)
    x = torch.arange(2 * 80 * 80, dtype=torch.float32).reshape(2, 1, 80, 80)
    assert torch.equal(model.window(x), x[..., 8:72, 8:72])
    assert torch.equal(SeamlessTranslationGAN(**TINY).window(x), x)
