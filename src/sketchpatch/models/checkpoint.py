"""What a checkpoint must carry so that the stylization step can rebuild a generator alone.

Every training module writes ``checkpoint["sketchpatch"]``: a dict of primitives::

    {"kind": "st" | "cyclegan", "patch_size": 64, "channels": 1,
     "generator": {...ResnetGenerator kwargs...}, "exemplar_stroke_width": 6.1,
     "style": "hatched", "version": 1}

It loads with ``torch.load(weights_only=True)``. torch is imported by the functions that
read or write one, not by this module (:class:`CheckpointError` is needed torch-free).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import torch

    from sketchpatch.nn import ResnetGenerator

CHECKPOINT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint that is missing, corrupt or of the wrong kind (one-line message)."""


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """``torch.load`` with ``weights_only=True``; raises :class:`CheckpointError` on failure."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: checkpoint not found")
    import torch

    try:
        with warnings.catch_warnings():  # torch warns about pickle protocols: noise here
            warnings.simplefilter("ignore")
            ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # noqa: BLE001 - any unpickling failure means a bad file
        raise CheckpointError(f"{path}: not a readable checkpoint ({_load_reason(err)})") from None
    if not isinstance(ckpt, dict) or "sketchpatch" not in ckpt or "state_dict" not in ckpt:
        raise CheckpointError(f"{path}: not a sketchpatch checkpoint (no 'sketchpatch' metadata)")
    return ckpt


def _load_reason(err: Exception) -> str:
    """The gist of a ``torch.load`` failure, one short line."""
    text = str(err).strip()
    marker = "WeightsUnpickler error:"
    if marker in text:  # torch's message is a paragraph; the cause sits after the marker
        cause = " ".join(text.split(marker, 1)[1].split("Check the documentation")[0].split())
        return (
            f"refused by the weights-only loader: {cause[:120]}; a corrupt file, or pickled "
            "objects beyond weights, which are never run"
        )
    first = text.splitlines()[0] if text else type(err).__name__
    return first[:160]


def check_finite(path: str | Path, state: dict[str, torch.Tensor]) -> None:
    """Refuse weights holding NaN or infinite values (a diverged training run): a generator
    built from them paints every patch white.

    Raises:
        CheckpointError: one line naming how many tensors are bad and the first of them.
    """
    import torch

    bad = [k for k, v in state.items() if v.is_floating_point() and not torch.isfinite(v).all()]
    if bad:
        raise CheckpointError(
            f"{path}: {len(bad)} of {len(state)} weight tensors hold NaN or infinite values "
            f"(first: {bad[0]}), e.g. a training run that diverged; use an earlier checkpoint "
            "or train again"
        )


def _generator_state(ckpt: dict[str, Any], path: str | Path, prefix: str) -> dict[str, Any]:
    """The weights under ``prefix`` (without it), checked finite; CheckpointError if none."""
    state = {k[len(prefix) :]: v for k, v in ckpt["state_dict"].items() if k.startswith(prefix)}
    if not state:
        raise CheckpointError(f"{path}: no weights under '{prefix}'")
    check_finite(path, state)
    return state


def load_generator(
    path: str | Path, kind: str = "st", prefix: str | None = None
) -> tuple[ResnetGenerator, dict[str, Any]]:
    """Rebuild a trained generator from a checkpoint alone.

    Args:
        path: ``.ckpt`` written by a sketchpatch training module.
        kind: expected ``meta["kind"]`` (``"st"`` or ``"cyclegan"``).
        prefix: state-dict prefix of the generator; default ``"generator."`` for ST and
            ``"g_ba."`` (plain -> styled, the PBCG direction) for the CycleGAN.

    Returns:
        ``(generator in eval mode on CPU, metadata dict)``.
    """
    from sketchpatch.nn import ResnetGenerator

    ckpt = read_checkpoint(path)
    meta = dict(ckpt["sketchpatch"])
    if meta.get("kind") != kind:
        raise CheckpointError(f"{path}: a {meta.get('kind')!r} checkpoint, expected {kind!r}")
    prefix = prefix or ("generator." if kind == "st" else "g_ba.")
    state = _generator_state(ckpt, path, prefix)
    generator = ResnetGenerator(**meta["generator"])
    generator.load_state_dict(state)
    return generator.eval(), meta


def load_st_generator(path: str | Path) -> tuple[ResnetGenerator, dict[str, Any], np.ndarray]:
    """The generator of an ST checkpoint, its metadata and its orientation seed patch.

    Returns:
        ``(generator in eval mode on CPU, metadata dict, seed patch (C, p, p) float32 ink in
        [0, 1], all zero when the checkpoint has none)``.

    Raises:
        CheckpointError: missing, unreadable, not an ST checkpoint, or weights that do not
            fit the stored network or are not finite.
    """
    import torch

    from sketchpatch.nn import ResnetGenerator

    ckpt = read_checkpoint(path)
    meta = dict(ckpt["sketchpatch"])
    if meta.get("kind") != "st":
        raise CheckpointError(
            f"{path}: a {meta.get('kind')!r} checkpoint, not an ST "
            "generator (train one with python -m sketchpatch.train)"
        )
    channels = int(meta["channels"])
    kwargs = {
        k: v for k, v in meta["generator"].items() if k not in ("in_channels", "out_channels")
    }
    generator = ResnetGenerator(**kwargs, in_channels=channels, out_channels=channels)
    state = _generator_state(ckpt, path, "generator.")
    try:
        generator.load_state_dict(state, strict=False)
    except RuntimeError as err:
        raise CheckpointError(
            f"{path}: weights do not fit the stored network ({str(err).splitlines()[0][:160]})"
        ) from None
    patch = int(meta["patch_size"])
    seed = ckpt["state_dict"].get("seed_patch")
    if seed is None:
        seed = torch.zeros(channels, patch, patch, dtype=torch.uint8)
    return generator.eval(), meta, seed.float().div(255).cpu().numpy()


def _generator_only(src: str | Path) -> tuple[dict[str, Any], dict[str, torch.Tensor]]:
    """``(metadata, state)`` of the ST checkpoint ``src`` with only what stylization needs:
    the ``generator.*`` weights and the ``seed_patch`` (copies). Raises CheckpointError for
    another kind of checkpoint."""
    ckpt = read_checkpoint(src)
    meta = dict(ckpt["sketchpatch"])
    if meta.get("kind") != "st":
        raise CheckpointError(f"{src}: a {meta.get('kind')!r} checkpoint, not ST")
    state = {
        k: v.detach().clone().contiguous()
        for k, v in ckpt["state_dict"].items()
        if k.startswith("generator.") or k == "seed_patch"
    }
    return meta, state


def export_inference_checkpoint(
    src: str | Path, dst: str | Path, half: bool = False
) -> dict[str, Any]:
    """Write a generator-only copy of an ST checkpoint: what stylization needs and no more.

    Keeps the ``sketchpatch`` metadata, the generator weights and the orientation seed patch
    (``seed_patch``); drops the discriminator, optimiser states and training loop state, so a
    paper-size model shrinks from ~100 MB to its ~45 MB of generator weights and a CPU-size
    one to about a megabyte. The copy loads like any checkpoint (``weights_only=True``).

    Args:
        src: an ST checkpoint written by training.
        dst: where to write the copy (its folder is created).
        half: store the weights as float16 (half the size; loading casts them back to the
            model's float32, so outputs differ from the original by float16 rounding).

    Returns:
        ``{"path", "bytes", "parameters"}`` of the written file.
    """
    meta, state = _generator_only(src)
    if half:
        state = {k: v.half() if v.is_floating_point() else v for k, v in state.items()}
    dst = write_inference_checkpoint(meta, state, dst)
    n = sum(v.numel() for k, v in state.items() if k.startswith("generator."))
    return {"path": str(dst), "bytes": dst.stat().st_size, "parameters": n}


def write_inference_checkpoint(
    meta: dict[str, Any], state: dict[str, torch.Tensor], dst: str | Path
) -> Path:
    """Write ``{"sketchpatch": meta, "state_dict": state}`` (``generator.*`` weights and an
    optional uint8 ``seed_patch``) to ``dst`` atomically (its folder is created); it loads
    like any checkpoint, with ``weights_only=True``. Returns ``dst`` as a ``Path``."""
    import torch

    dst = Path(dst)
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp")
    torch.save({"sketchpatch": meta, "state_dict": state}, tmp)
    tmp.replace(dst)
    return dst


def with_reach(src: str | Path, dst: str | Path, reach: int) -> Path:
    """Write the ST checkpoint ``src`` as a generator-only file ``dst`` (may be ``src``) whose
    generator has the reach gate at ``reach`` px (0: none; ``nn.generators.reach_gate``); the
    weights, the seed patch and the other metadata are unchanged: the gate has no weights, so
    a model trained without it can be given one. Returns ``dst`` as a ``Path``."""
    if reach < 0:
        raise ValueError(f"reach must be >= 0 px, got {reach}")
    meta, state = _generator_only(src)
    meta["generator"] = {**meta["generator"], "reach": int(reach)}
    return write_inference_checkpoint(meta, state, dst)
