"""Stylization methods: SketchPatch's ST quilting and the baselines the paper compares with.

``python -m sketchpatch.stylize method=<name> ...`` picks one (``conf/method/<name>.yaml``):

* ``st``: ST checkpoint, hybrid quilting over overlapping patches (the paper's method);
* ``pbcg``: patch CycleGAN checkpoint, its plain-to-styled ``g_ba`` on independent
  non-overlapping patches (Sec. 4.2);
* ``pix2pix``: ST checkpoint (typically trained with ``data.hybrid.rule=none``) on
  independent non-overlapping patches (supplementary);
* ``fscg``: full-sketch CycleGAN checkpoint on the whole sketch (Sec. 4.2);
* ``image_analogies``: Hertzmann et al. 2001 with A / A' from ``image_analogies.exemplar``;
* ``nst``: Gatys et al. 2016, only with local VGG-19 weights (``nst.weights=PATH``).

Every non-ST method is a :class:`MethodModule` whose ``predict_step`` runs a pure function
``(sketch (C, H, W) ink, device) -> StylizeResult`` per sketch, so ``Trainer.predict`` and
:class:`sketchpatch.stylize.StylizedWriter` write all methods in one format.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import lightning as L
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from torch import nn

from sketchpatch.data.io import InputError
from sketchpatch.ink import ink_mask
from sketchpatch.stylization import StylizeResult

METHODS = ("st", "pbcg", "pix2pix", "fscg", "image_analogies", "nst")
# methods that read a trained checkpoint (ckpt=PATH), and its kind
CHECKPOINT_KIND = {"st": "st", "pbcg": "cyclegan", "pix2pix": "st", "fscg": "fscg"}

ApplyFn = Callable[[np.ndarray, torch.device], StylizeResult]


class MethodUnavailable(InputError):
    """A method that cannot run here (e.g. missing pretrained weights); one-line reason."""


class MethodModule(L.LightningModule):
    """Inference-only module running one stylization function per sketch.

    Args:
        name: the method's name (recorded in the manifest).
        apply: ``(sketch (C, H, W) float32 ink, device) -> StylizeResult`` (output of the
            input's size).
        channels: channels the method expects.
        networks: modules ``apply`` uses (moved to the device by the Trainer).
        style_info: ``{"kind", "pattern"}``; procedural styles give ground truth.
        meta: what to record in the manifest (checkpoint, exemplar, settings).
    """

    def __init__(
        self,
        name: str,
        apply: ApplyFn,
        channels: int = 1,
        networks: Mapping[str, nn.Module] | None = None,
        style_info: Mapping[str, Any] | None = None,
        meta: Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__()
        # not "apply": that is nn.Module.apply (recursive init), which Lightning may call
        self.name, self.stylize_fn, self.channels = name, apply, channels
        self.networks = nn.ModuleDict(dict(networks or {}))
        self.style_info = dict(style_info or {})
        self.meta = dict(meta or {})
        self.predict_truth = False

    def predict_step(self, batch: list[dict[str, Any]], batch_idx: int) -> list[dict[str, Any]]:
        """Stylize every item ``{"stem", "path", "ink" (C, H, W)}`` (or pass its ``error`` on).

        Returns one ``{"result": StylizeResult, "cropped": False}`` (plus ``"truth"`` for
        procedural styles when asked) or ``{"error": message}`` per item.
        """
        from sketchpatch.stylization import predict_items

        return predict_items(
            batch,
            self.channels,
            f"method {self.name}",
            lambda ink: self.stylize_fn(ink, self.device),
            self.style_info,
            self.predict_truth,
        )


# -- builders ------------------------------------------------------------------------------------
def _node(cfg: DictConfig, key: str) -> dict[str, Any]:
    node = cfg.get(key)
    return OmegaConf.to_container(node, resolve=True) if node is not None else {}


def _style_info(meta: Mapping[str, Any]) -> dict[str, Any]:
    """A checkpoint's style info; a CycleGAN's records only the style name."""
    from sketchpatch.data.procedural import STYLE_NAMES

    info = dict(meta.get("style_info") or {})
    if not info and meta.get("style") in STYLE_NAMES:
        info = {"kind": "procedural", "pattern": meta["style"]}
    return info


def _require_ckpt(cfg: DictConfig, name: str) -> str:
    ckpt = cfg.get("ckpt")
    if ckpt in (None, "", "???"):
        kind = CHECKPOINT_KIND[name]
        raise InputError(f"method {name} needs ckpt=PATH (a {kind!r} checkpoint)")
    return str(ckpt)


def _patchwise(cfg: DictConfig, name: str) -> MethodModule:
    """PBCG / pix2pix: a generator on independent non-overlapping patches."""
    from sketchpatch.baselines.patchwise import translate_tiles
    from sketchpatch.models.checkpoint import load_generator
    from sketchpatch.stylization import torch_translator

    ckpt = _require_ckpt(cfg, name)
    generator, meta = load_generator(ckpt, kind=CHECKPOINT_KIND[name])
    opts = _node(cfg, name)
    pad = int(opts.get("pad", cfg.grid.pad))
    adjust = cfg.stroke.adjust if cfg.stroke.adjust == "auto" else int(cfg.stroke.adjust)

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        return translate_tiles(
            ink,
            torch_translator(generator, device),
            patch=int(meta["patch_size"]),
            pad=pad,
            max_batch=int(cfg.batch),
            translate_empty=bool(opts.get("translate_empty", False)),
            stroke_adjust=adjust,
            exemplar_width=float(meta.get("exemplar_stroke_width", 0.0)),
        )

    return MethodModule(
        name,
        apply,
        int(meta["channels"]),
        {"generator": generator},
        _style_info(meta),
        {"style": meta.get("style", ""), "checkpoint": ckpt, "grid_pad": pad},
    )


def _fscg(cfg: DictConfig) -> MethodModule:
    from sketchpatch.baselines.fscg import translate_whole
    from sketchpatch.models.checkpoint import load_generator
    from sketchpatch.stylization import torch_translator

    ckpt = _require_ckpt(cfg, "fscg")
    generator, meta = load_generator(ckpt, kind="fscg")
    resolution, fill = int(meta["resolution"]), float(meta.get("fill", 0.8))

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        return translate_whole(ink, torch_translator(generator, device), resolution, fill)

    return MethodModule(
        "fscg",
        apply,
        int(meta["channels"]),
        {"generator": generator},
        _style_info(meta),
        {"style": meta.get("style", ""), "checkpoint": ckpt, "resolution": resolution},
    )


def _image_analogies(cfg: DictConfig) -> MethodModule:
    from sketchpatch.baselines.image_analogies import image_analogies
    from sketchpatch.baselines.style_images import style_images

    opts = _node(cfg, "image_analogies")
    channels = int(opts.get("channels", 1))
    images = style_images(opts.get("exemplar") or {}, channels)
    if images.plain is None:
        raise InputError(
            "method image_analogies needs A and A': image_analogies.exemplar.plain=FILE "
            "(the styled exemplar's aligned plain version), or a built-in / font exemplar"
        )
    params = {
        k: opts[k]
        for k in ("levels", "patch", "coarse_patch", "kappa", "search", "pca_dims", "seed")
        if k in opts
    }

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        if not ink_mask(ink).any():
            return StylizeResult(styled=ink.copy(), empty=True)
        return StylizeResult(styled=image_analogies(images.plain, images.styled, ink, **params))

    return MethodModule(
        "image_analogies",
        apply,
        channels,
        style_info=images.style_info,
        meta={"exemplar_source": images.source, "aligned": images.aligned, **params},
    )


def _nst(cfg: DictConfig) -> MethodModule:
    from sketchpatch.baselines.nst import (
        NSTSettings,
        NSTUnavailable,
        load_vgg19_features,
        style_transfer,
    )
    from sketchpatch.baselines.style_images import style_images

    opts = _node(cfg, "nst")
    try:
        features = load_vgg19_features(opts.get("weights"))
    except NSTUnavailable as err:
        raise MethodUnavailable(str(err)) from None
    images = style_images(opts.get("exemplar") or {}, 1)
    fields = NSTSettings.__dataclass_fields__
    settings = NSTSettings(
        **{k: (tuple(v) if k.endswith("_layers") else v) for k, v in opts.items() if k in fields}
    )

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        if not ink_mask(ink).any():
            return StylizeResult(styled=ink.copy(), empty=True)
        with torch.autocast(device.type, enabled=False):
            out = style_transfer(ink, images.styled, features, settings, device=device)
        return StylizeResult(styled=np.repeat(out, ink.shape[0], axis=0))

    return MethodModule(
        "nst",
        apply,
        1,
        {"vgg": features},
        images.style_info,
        {"exemplar_source": images.source, "weights": str(opts.get("weights"))},
    )


def build_method(cfg: DictConfig) -> MethodModule:
    """The :class:`MethodModule` of ``cfg.method`` (any method but ``st``).

    Args:
        cfg: a ``stylize.yaml``-shaped config (``method``, ``ckpt``, ``grid``, ``batch``,
            ``stroke`` and the method's own node).

    Raises:
        InputError: unknown method, missing checkpoint or exemplar.
        MethodUnavailable: the method cannot run here (its message says why).
        CheckpointError: a checkpoint of the wrong kind or unreadable.
    """
    name = str(cfg.get("method", "st"))
    if name in ("pbcg", "pix2pix"):
        return _patchwise(cfg, name)
    if name == "fscg":
        return _fscg(cfg)
    if name == "image_analogies":
        return _image_analogies(cfg)
    if name == "nst":
        return _nst(cfg)
    raise InputError(f"unknown method {name!r}: choose one of {', '.join(METHODS)}")
