import numpy as np
import pytest
import torch

from sketchpatch.nn import GANLoss, GaussianBlur, NLayerDiscriminator, ResnetGenerator


def test_generator_shape_range_and_paper_size():
    g = ResnetGenerator(1, 1, ngf=8, n_blocks=1)
    y = g(torch.randn(2, 1, 64, 64))
    assert y.shape == (2, 1, 64, 64) and y.abs().max() <= 1
    paper = ResnetGenerator(1, 1, ngf=64, n_blocks=9)
    n_params = sum(p.numel() for p in paper.parameters())
    assert 11_000_000 < n_params < 12_000_000  # the CycleGAN ResNet-9 has ~11.4 M


def test_patchgan_output_grid():
    d = NLayerDiscriminator(1, ndf=8, n_layers=3)
    assert d(torch.randn(2, 1, 64, 64)).shape == (2, 1, 6, 6)


def test_lsgan_targets():
    loss = GANLoss("lsgan")
    ones = torch.ones(3, 1, 4, 4)
    assert loss(ones, True).item() == 0 and loss(ones, False).item() == 1


def test_gaussian_blur_normalised_and_smoothing():
    blur = GaussianBlur(1, 10, 10.0)
    const = torch.full((1, 1, 32, 32), 0.3)
    assert torch.allclose(blur(const), const, atol=1e-6)
    x = torch.zeros(1, 1, 32, 32)
    x[..., 16, 16] = 1
    y = blur(x)
    assert y.shape == x.shape and y.max() < 0.05 and abs(y.sum().item() - 1) < 1e-4


def test_paper_snap_gives_exact_paper_and_passes_gradient_through():
    from sketchpatch.nn.generators import PaperSnap

    head = PaperSnap(0.1)
    # network range: ink 0.05 (faint), 0.1 (the level), 0.55, 1.0
    y = torch.tensor([-0.9, -0.8, 0.1, 1.0], requires_grad=True)
    out = head.eval()(y)
    assert out[0].item() == -1.0 and out[1].item() == -1.0  # faint ink -> exact paper
    assert abs(out[2].item() - 0.0) < 1e-6 and abs(out[3].item() - 1.0) < 1e-6
    head.train()(y).sum().backward()
    assert torch.equal(y.grad, torch.ones(4))  # straight through, even below the level
    assert torch.allclose(head.train()(y), out)  # the same values in training


def test_reach_gate_clears_ink_far_from_the_input_only():
    from sketchpatch.nn.generators import reach_gate

    x = -torch.ones(1, 1, 32, 32)
    x[..., 10, 10] = 1.0  # one input ink pixel
    y = torch.ones(1, 1, 32, 32)  # the network inks everything
    out = reach_gate(x, y, 3)
    ink = out[0, 0] > 0
    yy, xx = torch.meshgrid(torch.arange(32), torch.arange(32), indexing="ij")
    disc = (yy - 10) ** 2 + (xx - 10) ** 2 <= 9  # the disc of radius 3 around it stays
    assert torch.equal(ink, disc) and ink.sum() == 29
    assert (out[0, 0][~ink] == -1).all()


def test_disc_max_is_the_maximum_over_a_disc_for_every_radius():
    from scipy import ndimage

    from sketchpatch.nn.generators import disc_max

    g = torch.Generator().manual_seed(1)
    for radius, height in [(r, 21) for r in range(14)] + [(6, 4), (9, 3)]:  # and past the edge
        x = (torch.rand(2, 1, height, 27, generator=g) > 0.9) * torch.rand(
            2, 1, height, 27, generator=g
        )
        r = np.arange(-radius, radius + 1)
        footprint = r[:, None] ** 2 + r[None, :] ** 2 <= radius**2
        want = np.stack(
            [ndimage.maximum_filter(a[0].numpy(), footprint=footprint, mode="constant") for a in x]
        )[:, None]
        assert np.array_equal(disc_max(x, radius).numpy(), want), radius


def test_running_max_is_a_centred_window_maximum_for_every_radius():
    import torch.nn.functional as F

    from sketchpatch.nn.generators import running_max

    g = torch.Generator().manual_seed(0)
    for radius in range(13):
        x = (torch.rand(2, 2, 23, 30, generator=g) > 0.95) * torch.rand(2, 2, 23, 30, generator=g)
        want = F.max_pool2d(x, 2 * radius + 1, stride=1, padding=radius)
        got = running_max(running_max(x, radius, dim=2), radius, dim=3)
        assert torch.equal(got, want), radius


def test_reach_gated_generator_exports_to_onnx_with_the_same_output(tmp_path):
    pytest.importorskip("onnxruntime")
    import onnxruntime as ort

    g = ResnetGenerator(1, 1, ngf=4, n_blocks=1, reach=5).eval()
    x = -torch.ones(1, 1, 32, 32)
    x[..., 16, 4:28] = 1.0
    path = tmp_path / "g.onnx"
    torch.onnx.export(
        g, (x,), path, input_names=["x"], output_names=["y"], dynamo=False, opset_version=17
    )
    got = ort.InferenceSession(str(path)).run(None, {"x": x.numpy()})[0]
    with torch.no_grad():
        want = g(x).numpy()
    assert (want[0, 0, :8] == -1).all()  # paper more than 5 px from the stroke
    assert abs(got - want).max() < 1e-5


def test_generator_reach_and_snap_keep_paper_where_the_input_is_empty():
    g = ResnetGenerator(1, 1, ngf=4, n_blocks=1, paper_snap=0.1, reach=4).eval()
    x = -torch.ones(1, 1, 32, 32)
    x[..., 4:8, 4:8] = 1.0
    y = g(x)
    assert (y[..., 16:, 16:] == -1).all() and y.abs().max() <= 1


def test_style_reach_measures_how_far_the_style_inks():
    import numpy as np

    from sketchpatch.stages.reach import style_reach

    plain = np.zeros((64, 64), np.uint8)
    plain[:, 30:33] = 255  # a vertical stroke
    styled = np.zeros_like(plain)
    styled[:, 26:37] = 255  # ink up to 4 px beside it
    pair = np.stack([styled, plain])[:, None]
    assert style_reach(np.stack([pair] * 3)) == 6  # 4 px + the 2 px margin
    wide = np.zeros_like(plain)
    wide[:, 5:60] = 255  # ink 25 px away: beyond a quarter of the patch
    assert style_reach(np.stack([np.stack([wide, plain])[:, None]])) == 0


def test_reach_and_snap_config_values_are_checked(tmp_path):
    import pytest

    from helpers import compose_cfg
    from sketchpatch.app.config_check import ConfigError, check_config

    for ok in ("net.generator.reach=auto", "net.generator.reach=9"):
        check_config(compose_cfg("train", [ok], tmp_path / "o", tmp_path / "c"))
    for bad in ("net.generator.reach=-1", "net.generator.reach=far", "net.generator.paper_snap=1"):
        with pytest.raises(ConfigError, match=bad.split("=")[0]):
            check_config(compose_cfg("train", [bad], tmp_path / "o", tmp_path / "c"))


def test_with_reach_gives_a_trained_checkpoint_the_gate_and_keeps_its_weights(tmp_path):
    from sketchpatch.assets import CHECKPOINT_DIR
    from sketchpatch.models.checkpoint import load_st_generator, with_reach

    src = CHECKPOINT_DIR / "beads.ckpt"
    plain, _, _ = load_st_generator(src)
    gated, meta, _ = load_st_generator(with_reach(src, tmp_path / "gated.ckpt", 9))
    assert gated.reach == 9 and meta["generator"]["reach"] == 9
    weights = gated.state_dict()
    for name, a in plain.state_dict().items():
        assert torch.equal(a, weights[name]), name
    x = -torch.ones(1, 1, 64, 64)
    x[..., 30:36, 8:56] = 1.0  # one horizontal stroke
    with torch.no_grad():
        y_plain, y_gated = plain(x), gated(x)
    assert torch.equal(y_gated[..., 21:45, :], y_plain[..., 21:45, :])  # within 9 px: same
    assert (y_gated[..., :21, :] == -1).all() and (y_gated[..., 45:, :] == -1).all()
    with pytest.raises(ValueError, match="reach"):
        with_reach(src, tmp_path / "bad.ckpt", -1)
