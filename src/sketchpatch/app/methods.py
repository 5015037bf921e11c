"""Stylization methods: SketchPatch's ST quilting and the baselines the paper compares with.

``python -m sketchpatch.stylize method=<name> ...`` picks one: ``conf/method/<name>.yaml``
names one of the builders below as the ``stylizer`` node's ``_target_``.

* :func:`st`: ST checkpoint, hybrid quilting over overlapping patches (the paper's method);
* :func:`patchwise` ``pbcg``: patch CycleGAN checkpoint, its plain-to-styled ``g_ba`` on
  independent non-overlapping patches (Sec. 4.2);
* :func:`patchwise` ``pix2pix``: ST checkpoint (typically trained with
  ``data.hybrid.rule=none``) on independent non-overlapping patches (supplementary);
* :func:`fscg`: full-sketch CycleGAN checkpoint on the whole sketch (Sec. 4.2);
* :func:`image_analogies`: Hertzmann et al. 2001 with A / A' from ``image_analogies.exemplar``;
* :func:`nst`: Gatys et al. 2016, only with local VGG-19 weights (``nst.weights=PATH``).

Each builder returns a :class:`~sketchpatch.inference.predict.StylizeMethod` whose function
``(sketch (C, H, W) ink, device) -> StylizeResult`` runs per sketch; ST's is
:meth:`sketchpatch.api.Stylizer.stylize_ink`, the function of the Python API.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from hydra.utils import get_method
from omegaconf import DictConfig

from sketchpatch.api import Stylizer
from sketchpatch.assets import shipped_checkpoint, shipped_styles
from sketchpatch.data.io import InputError
from sketchpatch.data.procedural import ALL_STYLE_NAMES
from sketchpatch.imaging.ink import ink_mask
from sketchpatch.inference.limits import LIMITS
from sketchpatch.inference.predict import StylizeMethod
from sketchpatch.inference.sketch import QuiltSettings, StylizeResult
from sketchpatch.models.checkpoint import load_generator
from sketchpatch.models.checkpoint import load_st_generator as load_st_generator  # re-export
from sketchpatch.quilting.grid import CANVAS_PAD
from sketchpatch.quilting.quilt import MAX_BATCH
from sketchpatch.runtime.config_utils import to_container

if TYPE_CHECKING:  # the baselines (and torch) are imported by their builders only
    import torch
    from torch import nn

METHODS = ("st", "pbcg", "pix2pix", "fscg", "image_analogies", "nst")
# methods that read a trained checkpoint (ckpt=PATH), and its kind
CHECKPOINT_KIND = {"st": "st", "pbcg": "cyclegan", "pix2pix": "st", "fscg": "fscg"}


class MethodUnavailable(InputError):
    """A method that cannot run here (e.g. missing pretrained weights); one-line reason."""


def build_stylizer(node: DictConfig | Mapping[str, Any], **run: Any) -> StylizeMethod:
    """Call the builder named by ``node["_target_"]`` with the node's other keys.

    Unlike ``hydra.utils.instantiate`` this lets the builder's own errors (a missing
    checkpoint, an unavailable method) through unwrapped, so the command line reports them
    in one line.

    Args:
        node: the ``stylizer`` node.
        **run: facts about the run (``patches``: its estimated patch count), passed to
            builders that take them.
    """
    kwargs = dict(to_container(node))
    builder = get_method(kwargs.pop("_target_"))
    takes = inspect.signature(builder).parameters
    kwargs.update({k: v for k, v in run.items() if k in takes and k not in kwargs})
    return builder(**kwargs)


def build_method(cfg: DictConfig, patches: int | None = None) -> StylizeMethod:
    """The :class:`StylizeMethod` of a ``stylize.yaml``-shaped config (its ``stylizer`` node).

    Args:
        cfg: the config.
        patches: the run's estimated patch count (ST's ``backend=auto`` choice).

    Raises:
        InputError: missing checkpoint or exemplar.
        MethodUnavailable: the method cannot run here (its message says why).
        CheckpointError: a checkpoint of the wrong kind or unreadable.
        ConfigError: ``backend=onnx`` without ``onnxruntime``.
    """
    return build_stylizer(cfg.stylizer, patches=patches, settings=quilt_settings(cfg))


def quilt_settings(cfg: DictConfig) -> dict[str, Any]:
    """The :class:`~sketchpatch.inference.sketch.QuiltSettings` fields of a
    ``stylize.yaml``-shaped config, each read from its key in
    :data:`sketchpatch.inference.limits.LIMITS` (``grid.overlap`` -> ``overlap``, ...; keys
    the config lacks keep the field's default)."""
    from omegaconf import OmegaConf

    names = {f.name for f in fields(QuiltSettings)}
    found = {name: OmegaConf.select(cfg, LIMITS[name].key, default=_MISSING) for name in names}
    return {name: value for name, value in found.items() if value is not _MISSING}


_MISSING = object()


# -- checkpoints -----------------------------------------------------------------------------
def _require_ckpt(ckpt: str | Path | None, name: str) -> str:
    if ckpt in (None, "", "???"):
        hint = " or style=NAME of a shipped model" if name == "st" else ""
        kind = CHECKPOINT_KIND[name]
        raise InputError(f"method {name} needs ckpt=PATH (a {kind!r} checkpoint){hint}")
    return str(ckpt)


def fscg_plain(styled: list[np.ndarray], ckpt: str) -> list[np.ndarray]:
    """Plain version of each styled glyph by a full-sketch CycleGAN's ``g_ab`` (the plain grid
    of an Image Analogies / NST exemplar ``font=... fscg=CKPT``)."""
    from sketchpatch.baselines.fscg import translate_whole

    g_ab, meta = load_generator(ckpt, kind="fscg", prefix="g_ab.")
    translate = _engine(g_ab, meta).translator("cpu")
    res, fill = int(meta["resolution"]), float(meta.get("fill", 0.8))
    return [translate_whole(g, translate, res, fill).styled for g in styled]


def _engine(generator: nn.Module, meta: Mapping[str, Any]) -> Stylizer:
    """The engine around a baseline's generator: its torch translator, eager, in whatever
    autocast the caller runs (the predict loop's precision)."""
    return Stylizer(generator, dict(meta), backend="eager", precision=None, device="cpu")


def _style_info(meta: Mapping[str, Any]) -> dict[str, Any]:
    """A checkpoint's style info; a CycleGAN's records only the style name (any procedural
    style, validation-only ones included, has a ground truth)."""
    info = dict(meta.get("style_info") or {})
    if not info and meta.get("style") in ALL_STYLE_NAMES:
        info = {"kind": "procedural", "pattern": meta["style"]}
    return info


def _manifest(name: str, style: str, checkpoint: str | None, settings: dict) -> dict[str, Any]:
    """The manifest head of a baseline run (``exemplar`` is filled in by the run)."""
    return {
        "style": style,
        "method": name,
        "checkpoint": checkpoint,
        "exemplar": None,
        "settings": settings,
    }


# -- the methods -------------------------------------------------------------------------------
def shipped_or_given(ckpt: str | Path | None, style: str | None) -> str | Path | None:
    """``ckpt`` when given, else the checkpoint shipped for ``style`` (None when neither).

    Raises:
        InputError: ``style`` names no shipped model (the message lists those there are).
    """
    if ckpt not in (None, "", "???") or not style:
        return ckpt
    path = shipped_checkpoint(str(style))
    if path is None:
        have = ", ".join(shipped_styles()) or "none"
        raise InputError(
            f"style={style}: no shipped model for it (shipped: {have}); "
            "pass ckpt=PATH of a trained checkpoint instead"
        )
    return path


def st(
    ckpt: str | Path | None,
    settings: QuiltSettings | Mapping[str, Any],
    compile: bool = False,
    style: str | None = None,
    backend: str | None = None,
    device: str = "auto",
    precision: str = "auto",
    patches: int | None = None,
) -> StylizeMethod:
    """SketchPatch: hybrid quilting with an ST checkpoint (paper Sec. 3.3).

    Runs without a Trainer (``trainer=False``): each sketch goes through
    :meth:`sketchpatch.api.Stylizer.stylize_ink` under the run's autocast.

    Args:
        ckpt: the ST checkpoint (``last.ckpt`` of a training run); None with ``style``: the
            model shipped for that built-in style.
        settings: cutting, ordering and stitching settings (or their keyword arguments).
        compile: run a ``torch.compile``'d generator (overrides ``backend``).
        style: see ``ckpt``.
        backend: ``"auto"``, ``"onnx"`` (ONNX Runtime, no torch), ``"eager"``,
            ``"compile"`` or ``"aot"`` (see :meth:`sketchpatch.api.Stylizer.from_checkpoint`
            and :func:`sketchpatch.inference.translator.torch_translator`; ONNX files and AOT
            packages are cached beside the checkpoint, or in the user cache where its folder
            is read-only); None: the API's default.
        device, precision: the run's (``backend=auto`` chooses by them; the run sets the
            device and autocast of torch backends).
        patches: the run's estimated patch count (``backend=auto``'s choice).

    Raises:
        ConfigError: a setting outside its limit, or ``grid.overlap`` above half the model's
            patch size.
    """
    ckpt = _require_ckpt(shipped_or_given(ckpt, style), "st")
    if not isinstance(settings, QuiltSettings):
        settings = QuiltSettings(**settings)
    stylizer = Stylizer.from_checkpoint(
        ckpt,
        device=str(device),
        precision=None,
        backend="compile" if compile else backend,
        patches=patches,
        run_precision=str(precision),
    )
    settings.check_patch(stylizer.patch_size, keys=True)
    meta = stylizer.meta
    onnx = stylizer.onnx_model is not None

    def apply(ink: np.ndarray, device: torch.device | str) -> StylizeResult:
        return stylizer.stylize_ink(ink, settings, None if onnx else device)

    manifest = {
        "style": meta.get("style", ""),
        "method": "st",
        "order": settings.order,
        "checkpoint": ckpt,
        "exemplar": None,
    }
    return StylizeMethod(
        "st",
        apply,
        stylizer.channels,
        None,  # no Trainer moves it: stylize_ink places the generator itself
        meta.get("style_info") or {},
        manifest,
        expected_by="the checkpoint",
        cropped=settings.crop,
        trainer=False,
        needs_torch=not onnx,
    )


def patchwise(
    name: str,
    ckpt: str | Path | None,
    pad: int = CANVAS_PAD,
    max_batch: int = MAX_BATCH,
    translate_empty: bool = False,
    stroke_adjust: int | str = 0,
) -> StylizeMethod:
    """A generator on independent non-overlapping patches: ``name="pbcg"`` (the patch
    CycleGAN's ``g_ba``, Sec. 4.2) or ``"pix2pix"`` (an ST generator, supplementary)."""
    from sketchpatch.baselines.patchwise import translate_tiles

    ckpt = _require_ckpt(ckpt, name)
    generator, meta = load_generator(ckpt, kind=CHECKPOINT_KIND[name])
    engine = _engine(generator, meta)
    adjust = (
        stroke_adjust if stroke_adjust in ("auto", "scale", "morphology") else int(stroke_adjust)
    )

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        return translate_tiles(
            ink,
            engine.translator(device),
            patch=int(meta["patch_size"]),
            pad=int(pad),
            max_batch=int(max_batch),
            translate_empty=bool(translate_empty),
            stroke_adjust=adjust,
            exemplar_width=float(meta.get("exemplar_stroke_width", 0.0)),
        )

    return StylizeMethod(
        name,
        apply,
        int(meta["channels"]),
        {"generator": generator},
        _style_info(meta),
        _manifest(name, meta.get("style", ""), ckpt, {"grid_pad": int(pad)}),
    )


def fscg(ckpt: str | Path | None) -> StylizeMethod:
    """Full-sketch CycleGAN baseline (Sec. 4.2): the whole sketch at the training size."""
    from sketchpatch.baselines.fscg import translate_whole

    ckpt = _require_ckpt(ckpt, "fscg")
    generator, meta = load_generator(ckpt, kind="fscg")
    resolution, fill = int(meta["resolution"]), float(meta.get("fill", 0.8))
    engine = _engine(generator, meta)

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        return translate_whole(ink, engine.translator(device), resolution, fill)

    return StylizeMethod(
        "fscg",
        apply,
        int(meta["channels"]),
        {"generator": generator},
        _style_info(meta),
        _manifest("fscg", meta.get("style", ""), ckpt, {"resolution": resolution}),
    )


def image_analogies(options: Mapping[str, Any]) -> StylizeMethod:
    """Image Analogies (Hertzmann et al. 2001): A : A' :: sketch : output.

    Args:
        options: the ``image_analogies`` node (``exemplar``, ``channels``, ``levels``,
            ``patch``, ``coarse_patch``, ``kappa``, ``search``, ``pca_dims``, ``seed``).
    """
    from sketchpatch.baselines.image_analogies import image_analogies as run_image_analogies
    from sketchpatch.data.style_source import style_images

    opts = dict(options or {})
    channels = int(opts.get("channels", 1))
    images = style_images(opts.get("exemplar") or {}, channels, fscg_plain)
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
        return StylizeResult(
            styled=run_image_analogies(images.plain[0], images.styled[0], ink, **params)
        )

    settings = {"exemplar_source": images.source, "aligned": images.aligned, **params}
    return StylizeMethod(
        "image_analogies",
        apply,
        channels,
        style_info=images.style_info,
        manifest=_manifest("image_analogies", "", None, settings),
    )


def gpdm(options: Mapping[str, Any]) -> StylizeMethod:
    """GPDM (Elnekave and Weiss, ECCV 2022): the sketch's pixels optimised, coarse to fine, so
    that their patch distribution matches the styled exemplar's (no network, no weights).

    Args:
        options: the ``gpdm`` node (``exemplar`` as for Image Analogies, ``channels`` and the
            keyword arguments of :func:`sketchpatch.baselines.gpdm.gpdm_transfer`).
    """
    import torch

    from sketchpatch.baselines.gpdm import gpdm_transfer
    from sketchpatch.data.style_source import style_images

    opts = dict(options or {})
    channels = int(opts.pop("channels", 1))
    images = style_images(opts.pop("exemplar", None) or {}, channels, fscg_plain)
    style = images.styled[0]

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        if not ink_mask(ink).any():
            return StylizeResult(styled=ink.copy(), empty=True)
        # pixel optimisation in float32 (no autocast from the run's precision), with autograd
        with torch.autocast(device.type, enabled=False), torch.enable_grad():
            styled = gpdm_transfer(ink, style, device=str(device), **opts)
        return StylizeResult(styled=styled)

    settings = {"exemplar_source": images.source, **opts}
    return StylizeMethod(
        "gpdm", apply, channels, style_info=images.style_info,
        manifest=_manifest("gpdm", "", None, settings),
        inference_mode=False,  # it optimises pixels: autograd on
    )  # fmt: skip


def nst(options: Mapping[str, Any]) -> StylizeMethod:
    """Neural style transfer (Gatys et al. 2016) with local VGG-19 weights.

    Args:
        options: the ``nst`` node (``weights``, ``exemplar`` and :class:`NSTSettings` keys).
    """
    import torch

    from sketchpatch.baselines.nst import (
        NSTSettings,
        NSTUnavailable,
        load_vgg19_features,
        style_transfer,
    )
    from sketchpatch.data.style_source import style_images

    opts = dict(options or {})
    try:
        features = load_vgg19_features(opts.get("weights"))
    except NSTUnavailable as err:
        raise MethodUnavailable(str(err)) from None
    images = style_images(opts.get("exemplar") or {}, 1, fscg_plain)
    fields = NSTSettings.__dataclass_fields__
    settings = NSTSettings(
        **{k: (tuple(v) if k.endswith("_layers") else v) for k, v in opts.items() if k in fields}
    )

    def apply(ink: np.ndarray, device: torch.device) -> StylizeResult:
        if not ink_mask(ink).any():
            return StylizeResult(styled=ink.copy(), empty=True)
        with torch.autocast(device.type, enabled=False):
            out = style_transfer(ink, images.styled[0], features, settings, device=device)
        return StylizeResult(styled=np.repeat(out, ink.shape[0], axis=0))

    record = {"exemplar_source": images.source, "weights": str(opts.get("weights"))}
    return StylizeMethod(
        "nst",
        apply,
        1,
        {"vgg": features},
        images.style_info,
        _manifest("nst", "", None, record),
        # NST optimises pixels: it needs autograd, which inference mode would forbid
        inference_mode=False,
    )
