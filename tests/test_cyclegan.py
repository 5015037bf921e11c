"""Patch CycleGAN module and image pool: losses, optimiser steps, checkpoint round trips."""

from __future__ import annotations

import lightning as L
import numpy as np
import pytest
import torch

from sketchpatch.data.datamodule import UnpairedPatchDataModule
from sketchpatch.models.checkpoint import CheckpointError, load_generator
from sketchpatch.models.cyclegan import PatchCycleGAN
from sketchpatch.models.image_pool import ImagePool
from sketchpatch.runtime.files import save_npy

TINY = {
    "generator": {"ngf": 4, "n_blocks": 1},
    "discriminator": {"ndf": 4, "n_layers": 2},
    "loss": {"lambda_a": 10.0, "lambda_b": 10.0, "lambda_identity": 0.5},
    "optim": {"lr": 2e-4},
    "schedule": {"n_constant": 1, "n_decay": 1, "unit": "epoch"},
    "pool_size": 4,
    "log_images_every_n_steps": 0,
    "channels_last": False,
}


def test_image_pool_fills_then_mixes_history():
    pool = ImagePool(200, seed=0)
    first = torch.arange(200.0).view(200, 1, 1, 1)
    assert torch.equal(pool.query(first), first) and len(pool) == 200
    new = 1000 + torch.arange(40.0).view(40, 1, 1, 1)
    out = pool.query(new).flatten().tolist()
    # about half of the new images are swapped for stored ones; the pool stays full
    old = [v for v in out if v < 1000]
    assert 8 <= len(old) <= 32 and len(pool) == 200
    assert len(set(old)) == len(old) and set(out) <= set(range(200)) | set(range(1000, 1040))


def test_image_pool_zero_passes_through_and_state_round_trips():
    x = torch.randn(5, 1, 2, 2)
    assert torch.equal(ImagePool(0).query(x), x)
    a = ImagePool(2, seed=3)
    a.query(torch.randn(4, 1, 2, 2))
    b = ImagePool(2, seed=99)
    b.load_state_dict(a.state_dict())
    y = torch.randn(16, 1, 2, 2)
    assert torch.equal(a.query(y), b.query(y))
    with pytest.raises(ValueError):
        ImagePool(-1)


def test_generator_loss_terms_and_identity_switch():
    torch.manual_seed(0)
    a, b = torch.rand(2, 1, 64, 64) * 2 - 1, torch.rand(2, 1, 64, 64) * 2 - 1
    terms, images = PatchCycleGAN(**TINY).generator_losses(a, b)
    assert set(terms) == {"gan_ab", "gan_ba", "cycle_a", "cycle_b", "idt_a", "idt_b"}
    assert all(torch.isfinite(v) and v >= 0 for v in terms.values())
    assert images["fake_b"].shape == a.shape
    no_idt = PatchCycleGAN(**{**TINY, "loss": {"lambda_identity": 0.0}})
    assert set(no_idt.generator_losses(a, b)[0]) == {"gan_ab", "gan_ba", "cycle_a", "cycle_b"}


def _patches(path, value_seed):
    rng = np.random.default_rng(value_seed)
    save_npy(rng.integers(0, 256, (24, 1, 1, 64, 64), dtype=np.uint8), path)
    return str(path)


@pytest.mark.slow
def test_training_steps_both_sides_and_checkpoint_loads_each_generator(tmp_path):
    torch.manual_seed(0)
    model = PatchCycleGAN(**TINY, exemplar_stroke_width=7.5, style="test")
    before = {k: v.clone() for k, v in model.state_dict().items()}
    dm = UnpairedPatchDataModule(
        _patches(tmp_path / "a.npy", 0),
        _patches(tmp_path / "b.npy", 1),
        batch_size=8,
        num_workers=0,
        seed=0,
    )
    trainer = L.Trainer(
        accelerator="cpu",
        max_epochs=1,
        logger=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        default_root_dir=str(tmp_path),
    )
    trainer.fit(model, datamodule=dm)
    assert trainer.global_step == 6  # 3 batches, G and D steps
    after = model.state_dict()
    for net in ("g_ab.", "g_ba.", "d_a.", "d_b."):
        assert any(not torch.equal(before[k], after[k]) for k in before if k.startswith(net)), net
    ckpt = tmp_path / "cg.ckpt"
    trainer.save_checkpoint(ckpt)
    raw = torch.load(ckpt, weights_only=True)
    assert raw["sketchpatch"]["kind"] == "cyclegan"
    assert raw["image_pools"]["a"]["images"].shape[0] == 4
    g_ba, meta = load_generator(ckpt, kind="cyclegan")  # PBCG direction by default
    g_ab, _ = load_generator(ckpt, kind="cyclegan", prefix="g_ab.")
    assert meta["exemplar_stroke_width"] == 7.5
    x = torch.rand(1, 1, 64, 64) * 2 - 1
    model.eval()
    with torch.no_grad():
        assert torch.allclose(g_ba(x), model.g_ba(x)) and torch.allclose(g_ab(x), model.g_ab(x))
    with pytest.raises(CheckpointError, match="expected 'st'"):
        load_generator(ckpt, kind="st")
