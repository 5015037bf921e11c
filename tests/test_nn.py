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
