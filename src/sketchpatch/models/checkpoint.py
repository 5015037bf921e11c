"""What a checkpoint must carry so that the stylization step can rebuild a generator alone.

Every training module writes ``checkpoint["sketchpatch"]``: a dict of primitives::

    {"kind": "st" | "cyclegan", "patch_size": 64, "channels": 1,
     "generator": {...ResnetGenerator kwargs...}, "exemplar_stroke_width": 6.1,
     "style": "hatched", "version": 1}

It loads with ``torch.load(weights_only=True)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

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
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # noqa: BLE001 - any unpickling failure means a bad file
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise CheckpointError(f"{path}: not a readable checkpoint ({first[:160]})") from None
    if not isinstance(ckpt, dict) or "sketchpatch" not in ckpt or "state_dict" not in ckpt:
        raise CheckpointError(f"{path}: not a sketchpatch checkpoint (no 'sketchpatch' metadata)")
    return ckpt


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
    ckpt = read_checkpoint(path)
    meta = dict(ckpt["sketchpatch"])
    if meta.get("kind") != kind:
        raise CheckpointError(f"{path}: a {meta.get('kind')!r} checkpoint, expected {kind!r}")
    prefix = prefix or ("generator." if kind == "st" else "g_ba.")
    state = {k[len(prefix) :]: v for k, v in ckpt["state_dict"].items() if k.startswith(prefix)}
    if not state:
        raise CheckpointError(f"{path}: no weights under '{prefix}'")
    generator = ResnetGenerator(**meta["generator"])
    generator.load_state_dict(state)
    return generator.eval(), meta
