"""Neural style transfer (Gatys, Ecker and Bethge, CVPR 2016) as a stylization baseline.

The paper compares with Gatys et al. using a 6x6 grid of the style's 36 glyphs as the style
image (Sec. 4.2, "Style transfer"). The output image ``x`` minimises

    content_weight * sum_l ||F_l(x) - F_l(c)||^2 / N_l
    + style_weight * sum_l ||G_l(x) - G_l(s)||^2

over the pixels of ``x`` (initialised with the content image ``c``), with ``F_l`` the VGG-19
activations at layer ``l`` (``N_l`` their number), ``G_l = F_l F_l^T / N_l`` their Gram
matrix and ``s`` the style image; L-BFGS (or Adam) on the pixels.

Pretrained VGG-19 weights cannot be downloaded here: :func:`load_vgg19_features` reads a local
file with a torchvision-layout ``vgg19`` state dict (``features.<i>.weight`` / ``.bias``).
:func:`vgg_features` builds the same layer stack for any channel plan, so the optimisation can
be tested with a tiny random-weight network. Images cross the boundary as the package's ink
convention (``float32`` ``(C, H, W)`` in [0, 1], ink = 1); inside, they are black-on-white
RGB normalised with the ImageNet statistics, as VGG was trained.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

# torchvision's VGG-19 ("E") channel plan: ints are 3x3 convs (each followed by a ReLU),
# "M" is a 2x2 max pool.
VGG19_CFG: tuple[int | str, ...] = (
    64, 64, "M", 128, 128, "M", 256, 256, 256, 256, "M",
    512, 512, 512, 512, "M", 512, 512, 512, 512, "M",
)  # fmt: skip
# Gatys et al. 2016: style from relu1_1 ... relu5_1, content from relu4_2.
STYLE_LAYERS = ("relu1_1", "relu2_1", "relu3_1", "relu4_1", "relu5_1")
CONTENT_LAYERS = ("relu4_2",)
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class NSTUnavailable(RuntimeError):
    """Neural style transfer cannot run (no usable VGG-19 weights); a one-line reason."""


def vgg_features(cfg: Sequence[int | str] = VGG19_CFG, in_channels: int = 3) -> nn.Sequential:
    """The ``features`` stack of a VGG net with torchvision's layer indices.

    Args:
        cfg: channel plan (ints: conv 3x3 + ReLU; ``"M"``: max pool 2x2), VGG-19 by default.
        in_channels: input channels (3, RGB).

    Returns:
        ``nn.Sequential`` of Conv2d / ReLU / MaxPool2d (random init).
    """
    layers: list[nn.Module] = []
    c = in_channels
    for v in cfg:
        if v == "M":
            layers.append(nn.MaxPool2d(2, 2))
        else:
            layers += [nn.Conv2d(c, int(v), 3, padding=1), nn.ReLU(inplace=False)]
            c = int(v)
    return nn.Sequential(*layers)


def layer_names(cfg: Sequence[int | str] = VGG19_CFG) -> list[str]:
    """Names of the layers of :func:`vgg_features` in order: ``conv1_1, relu1_1, ..., pool1``."""
    names, block, k = [], 1, 0
    for v in cfg:
        if v == "M":
            names.append(f"pool{block}")
            block, k = block + 1, 0
        else:
            k += 1
            names += [f"conv{block}_{k}", f"relu{block}_{k}"]
    return names


def load_vgg19_features(path: str | Path | None) -> nn.Sequential:
    """VGG-19 ``features`` with pretrained weights from a local torchvision-layout state dict.

    Args:
        path: a ``.pth`` file holding ``vgg19().state_dict()`` (``features.<i>.*`` keys; the
            classifier keys are ignored), or a dict of just the features.

    Raises:
        NSTUnavailable: no path, a missing or unreadable file, or weights of another shape.
    """
    if path in (None, ""):
        raise NSTUnavailable(
            "method nst is unavailable: it needs pretrained VGG-19 weights, which cannot be "
            "downloaded here; pass nst.weights=PATH (a torchvision-layout vgg19 state_dict)"
        )
    path = Path(str(path))
    if not path.is_file():
        raise NSTUnavailable(f"method nst is unavailable: {path}: VGG-19 weights not found")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # noqa: BLE001 - any unpickling failure means a bad file
        first = str(err).strip().splitlines()[0][:160] if str(err).strip() else type(err).__name__
        raise NSTUnavailable(f"method nst is unavailable: {path}: unreadable ({first})") from None
    if isinstance(state, dict) and "state_dict" in state:
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise NSTUnavailable(f"method nst is unavailable: {path}: not a state dict")
    features = {k[len("features.") :]: v for k, v in state.items() if k.startswith("features.")}
    net = vgg_features()
    try:
        net.load_state_dict(features or state)
    except RuntimeError as err:
        first = str(err).splitlines()[0][:160]
        raise NSTUnavailable(
            f"method nst is unavailable: {path}: not VGG-19 features ({first})"
        ) from None
    return net.eval().requires_grad_(False)


class FeatureExtractor(nn.Module):
    """Run a VGG ``features`` stack and return the activations of named layers.

    Args:
        features: from :func:`vgg_features` / :func:`load_vgg19_features`.
        layers: names from :func:`layer_names` (``cfg`` must match ``features``).
        cfg: the channel plan of ``features``.
    """

    def __init__(
        self,
        features: nn.Sequential,
        layers: Sequence[str],
        cfg: Sequence[int | str] = VGG19_CFG,
    ) -> None:
        super().__init__()
        names = layer_names(cfg)
        unknown = [n for n in layers if n not in names]
        if unknown:
            raise ValueError(f"unknown VGG layers {unknown}; choose from {names}")
        self.index = {names.index(n): n for n in layers}
        self.features = features[: max(self.index) + 1]

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        """``(N, 3, H, W)`` normalised RGB -> ``{layer: (N, C_l, H_l, W_l)}``."""
        out = {}
        for i, layer in enumerate(self.features):
            x = layer(x)
            if i in self.index:
                out[self.index[i]] = x
        return out


def gram(f: torch.Tensor) -> torch.Tensor:
    """Gram matrix ``F F^T / (C H W)`` of ``(N, C, H, W)`` activations, ``(N, C, C)``."""
    n, c, h, w = f.shape
    flat = f.reshape(n, c, h * w)
    return flat @ flat.transpose(1, 2) / (c * h * w)


def ink_to_vgg(ink: torch.Tensor) -> torch.Tensor:
    """``(C, H, W)`` ink (ink = 1) -> ``(1, 3, H, W)`` black-on-white RGB, ImageNet-normalised."""
    paper = 1.0 - (ink.max(dim=0, keepdim=True).values if ink.shape[0] != 3 else ink)
    rgb = paper.expand(3, -1, -1) if paper.shape[0] == 1 else paper
    mean = torch.tensor(IMAGENET_MEAN, device=ink.device).view(3, 1, 1)
    std = torch.tensor(IMAGENET_STD, device=ink.device).view(3, 1, 1)
    return ((rgb - mean) / std)[None]


def vgg_to_ink(x: torch.Tensor) -> torch.Tensor:
    """Inverse of :func:`ink_to_vgg`: ``(1, 3, H, W)`` -> ``(1, H, W)`` grey ink in [0, 1]."""
    mean = torch.tensor(IMAGENET_MEAN, device=x.device).view(3, 1, 1)
    std = torch.tensor(IMAGENET_STD, device=x.device).view(3, 1, 1)
    paper = (x[0] * std + mean).clamp(0.0, 1.0).mean(dim=0, keepdim=True)
    return 1.0 - paper


@dataclass(frozen=True)
class NSTSettings:
    """Settings of :func:`style_transfer` (defaults follow Gatys et al. 2016).

    Attributes:
        steps: optimiser iterations.
        optimizer: ``"lbfgs"`` (Gatys et al.) or ``"adam"``.
        lr: learning rate (L-BFGS: 1; Adam: about 0.02 on normalised pixels).
        content_weight, style_weight: weights of the two losses (ratio 1e-6 in the paper's
            alpha / beta; here the style loss is on normalised Gram matrices).
        content_layers, style_layers: layer names (:func:`layer_names`).
        init: ``"content"`` (start from the sketch) or ``"noise"``.
        max_side: the sketch is optimised at most this large (px) and resized back.
        seed: seed of the noise initialisation.
    """

    steps: int = 300
    optimizer: str = "lbfgs"
    lr: float = 1.0
    content_weight: float = 1.0
    style_weight: float = 1.0e6
    content_layers: tuple[str, ...] = CONTENT_LAYERS
    style_layers: tuple[str, ...] = STYLE_LAYERS
    init: str = "content"
    max_side: int = 512
    seed: int = 0


def _fit(ink: torch.Tensor, max_side: int) -> torch.Tensor:
    """Downscale ``(C, H, W)`` so that its longer side is at most ``max_side`` (area filter)."""
    h, w = ink.shape[1:]
    scale = max_side / max(h, w)
    if scale >= 1:
        return ink
    size = (max(1, round(h * scale)), max(1, round(w * scale)))
    return F.interpolate(ink[None], size=size, mode="area")[0]


def style_transfer(
    content: np.ndarray,
    style: np.ndarray,
    features: nn.Sequential,
    settings: NSTSettings = NSTSettings(),
    cfg: Sequence[int | str] = VGG19_CFG,
    device: torch.device | str = "cpu",
    history: list[float] | None = None,
) -> np.ndarray:
    """Gatys et al. neural style transfer of a sketch.

    Args:
        content: ``(C, H, W)`` plain sketch, ink in [0, 1] (ink = 1).
        style: ``(C', H', W')`` style image (e.g. a glyph grid), same polarity.
        features: VGG ``features`` stack matching ``cfg`` (weights frozen).
        settings: optimisation settings.
        cfg: the channel plan of ``features`` (VGG-19 by default).
        device: where to optimise.
        history: if given, the total loss after each optimiser step is appended.

    Returns:
        ``(1, H, W)`` float32 grey ink in [0, 1], the input's size.
    """
    device = torch.device(device)
    layers = tuple(dict.fromkeys((*settings.content_layers, *settings.style_layers)))
    extract = FeatureExtractor(features, layers, cfg).to(device).eval().requires_grad_(False)
    c = torch.from_numpy(np.ascontiguousarray(content, dtype=np.float32)).to(device)
    s = torch.from_numpy(np.ascontiguousarray(style, dtype=np.float32)).to(device)
    c_small = _fit(c, settings.max_side)
    s_small = _fit(s, max(settings.max_side, 1))
    with torch.no_grad():
        target_c = {k: v for k, v in extract(ink_to_vgg(c_small)).items()}
        target_s = {k: gram(v) for k, v in extract(ink_to_vgg(s_small)).items()}
    start = ink_to_vgg(c_small)
    if settings.init == "noise":
        gen = torch.Generator().manual_seed(settings.seed)
        start = torch.randn(start.shape, generator=gen).to(device)
    elif settings.init != "content":
        raise ValueError(f"unknown init {settings.init!r}: choose content or noise")
    x = start.clone().requires_grad_(True)

    def loss_fn() -> torch.Tensor:
        feats = extract(x)
        loss_c = sum(F.mse_loss(feats[k], target_c[k]) for k in settings.content_layers)
        loss_s = sum(F.mse_loss(gram(feats[k]), target_s[k]) for k in settings.style_layers)
        return settings.content_weight * loss_c + settings.style_weight * loss_s

    if settings.optimizer == "lbfgs":
        opt: torch.optim.Optimizer = torch.optim.LBFGS([x], lr=settings.lr, max_iter=1)
    elif settings.optimizer == "adam":
        opt = torch.optim.Adam([x], lr=settings.lr)
    else:
        raise ValueError(f"unknown optimizer {settings.optimizer!r}: choose lbfgs or adam")

    def closure() -> torch.Tensor:
        opt.zero_grad(set_to_none=True)
        loss = loss_fn()
        loss.backward()
        return loss

    with torch.enable_grad():
        for _ in range(settings.steps):
            loss = opt.step(closure)
            if history is not None:
                history.append(float(loss.detach()))
    with torch.no_grad():
        ink = vgg_to_ink(x.detach())
        ink = F.interpolate(ink[None], size=content.shape[1:], mode="bilinear")[0]
    return ink.clamp(0.0, 1.0).cpu().numpy().astype(np.float32)
