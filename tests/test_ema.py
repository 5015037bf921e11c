"""The generator's weight average (models/ema.py) and how an ST checkpoint carries it."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from helpers import TINY
from sketchpatch.models.checkpoint import load_st_generator, write_inference_checkpoint
from sketchpatch.models.ema import ema_decay, ema_update, make_shadow
from sketchpatch.models.st_gan import SeamlessTranslationGAN


def test_decay_ramps_up_to_its_ceiling():
    assert ema_decay(0, 0.999) == pytest.approx(0.1)
    assert ema_decay(90, 0.999) == pytest.approx(0.91)
    assert ema_decay(10**6, 0.999) == 0.999


def test_update_is_the_running_average_and_copies_buffers():
    net = nn.BatchNorm1d(3)
    shadow = make_shadow(net)
    assert not any(p.requires_grad for p in shadow.parameters())
    start = shadow.weight.clone()
    with torch.no_grad():
        net.weight.fill_(5.0)
        net.running_mean.fill_(2.0)
    ema_update(shadow, net, 0.75)
    assert torch.allclose(shadow.weight, 0.75 * start + 0.25 * 5.0)
    assert torch.equal(shadow.running_mean, net.running_mean)
    for _ in range(200):
        ema_update(shadow, net, 0.75)
    assert torch.allclose(shadow.weight, net.weight)  # a constant iterate is its own average


def test_checkpoint_holds_the_average_as_the_generator_and_resumes_the_raw(tmp_path):
    torch.manual_seed(0)
    model = SeamlessTranslationGAN(**TINY, ema=0.9)
    with torch.no_grad():
        for p in model.generator.parameters():
            p.add_(torch.randn_like(p))  # the iterate moves away from the average
    raw = {k: v.clone() for k, v in model.generator.state_dict().items()}
    average = {k: v.clone() for k, v in model.generator_ema.state_dict().items()}
    checkpoint = {"state_dict": model.state_dict()}
    model.on_save_checkpoint(checkpoint)
    state = checkpoint["state_dict"]
    assert checkpoint["sketchpatch"]["ema"] == 0.9
    assert not any(k.startswith("generator_ema.") for k in state)
    for name in raw:
        assert torch.equal(state[f"generator.{name}"], average[name])
        assert torch.equal(state[f"generator_raw.{name}"], raw[name])

    # stylization loads the average
    gen_state = {k: v for k, v in state.items() if k.startswith("generator.")}
    path = write_inference_checkpoint(checkpoint["sketchpatch"], gen_state, tmp_path / "g.ckpt")
    generator, meta, _ = load_st_generator(path)
    assert meta["ema"] == 0.9
    for name, value in generator.state_dict().items():
        assert torch.equal(value, average[name])

    # resuming puts the iterate back where training continues from it
    fresh = SeamlessTranslationGAN(**TINY, ema=0.9)
    fresh.on_load_checkpoint(checkpoint)
    fresh.load_state_dict(checkpoint["state_dict"])
    for name, value in fresh.generator.state_dict().items():
        assert torch.equal(value, raw[name])
    for name, value in fresh.generator_ema.state_dict().items():
        assert torch.equal(value, average[name])


def test_without_ema_the_checkpoint_is_as_before():
    model = SeamlessTranslationGAN(**TINY)
    checkpoint = {"state_dict": model.state_dict()}
    model.on_save_checkpoint(checkpoint)
    assert "ema" not in checkpoint["sketchpatch"]
    assert not any(
        k.startswith(("generator_raw.", "generator_ema.")) for k in checkpoint["state_dict"]
    )
