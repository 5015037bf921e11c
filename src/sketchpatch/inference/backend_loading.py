"""Loading the translator backend a :class:`~sketchpatch.api.Stylizer` runs from a checkpoint.

:func:`requested_backend` reads the request (argument, ``$SKETCHPATCH_BACKEND``, ``auto``);
:func:`auto_onnx` resolves ``backend="auto"`` for a checkpoint with the pure decision of
:func:`sketchpatch.inference.backend_choice.choose_backend` (it reads the generator only where
its FLOPs decide) and opens the ONNX model it picks; :func:`load_onnx` opens (exporting or
quantizing first where missing) a checkpoint's ONNX file. torch is imported only where a
generator has to be read.
"""

from __future__ import annotations

import logging
import os
import sys
from typing import TYPE_CHECKING, Any

import numpy as np

from sketchpatch.inference.backend_choice import BACKENDS, choose_backend, onnxruntime_available
from sketchpatch.runtime.device import device_type
from sketchpatch.runtime.precision import inference_precision, onnx_precision

if TYPE_CHECKING:
    import torch

    from sketchpatch.runtime.onnx_backend import Calibrate, OnnxModel

logger = logging.getLogger(__name__)

# the translator backend when none is given: the command line's default too (conf/stylize.yaml)
BACKEND_ENV = "SKETCHPATCH_BACKEND"
DEFAULT_BACKEND = "auto"

Loaded = tuple[Any, dict[str, Any], np.ndarray]  # (generator, meta, seed patch)


def torch_is_imported() -> bool:
    """Whether this process has imported torch already (then ONNX saves no import time)."""
    return "torch" in sys.modules


def requested_backend(backend: str | None) -> str:
    """``backend``, else ``$SKETCHPATCH_BACKEND``, else ``"auto"``.

    Raises:
        ValueError: not one of :data:`~sketchpatch.inference.backend_choice.BACKENDS`.
    """
    backend = backend or os.environ.get(BACKEND_ENV) or DEFAULT_BACKEND
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return backend


def load_onnx(
    path: str | os.PathLike[str],
    loaded: Loaded | None = None,
    precision: str = "32",
    calibrate: Calibrate | None = None,
) -> OnnxModel | None:
    """The checkpoint's ONNX model in ``precision`` (``"32"`` or ``"int8"``; exported or
    quantized first if missing, calibrated on ``calibrate(float32 model)``); float32 where
    int8 fails, None where the export fails (the caller runs torch), each with a warning."""
    from sketchpatch.runtime.onnx_backend import OnnxExportError, load_or_export

    if precision == "int8":
        try:
            return load_or_export(path, loaded=loaded, precision="int8", calibrate=calibrate)
        except OnnxExportError as err:
            logger.warning("precision int8: %s; running ONNX float32", err)
    try:
        return load_or_export(path, loaded=loaded)
    except OnnxExportError as err:
        logger.warning("backend=onnx: %s; running torch (eager)", err)
        return None


def auto_onnx(
    path: str | os.PathLike[str],
    device: str | torch.device,
    precision: str,
    patches: int | None,
    torch_imported: bool,
    calibrate: Calibrate | None = None,
) -> tuple[OnnxModel | None, Loaded | None]:
    """``backend="auto"`` from a checkpoint: (the ONNX model where ONNX is chosen, else None;
    the torch generator where it had to be read to count its FLOPs, else None).
    ``calibrate``: as for :func:`load_onnx`."""
    from sketchpatch.runtime.onnx_backend import load_cached

    available, kind = onnxruntime_available(), device_type(device)
    candidate = available and kind == "cpu" and precision not in ("bf16", "int8")
    resolved = inference_precision(precision, kind, log=False) if candidate else precision
    on_onnx = onnx_precision(precision)
    model, loaded, flops = None, None, None
    if candidate:
        model = load_cached(path, precision=on_onnx)
        known = model or (load_cached(path) if on_onnx != "32" else None)
        if known is not None:
            flops = known.flops_per_patch
        elif resolved == "bf16" and patches is not None:  # its FLOPs decide: read it
            import torch

            from sketchpatch.models.checkpoint import load_st_generator
            from sketchpatch.runtime.perf import model_flops

            loaded = load_st_generator(path)
            c, p = int(loaded[1]["channels"]), int(loaded[1]["patch_size"])
            flops = model_flops(loaded[0], torch.zeros(1, c, p, p))
    choice = choose_backend(
        onnx_available=available,
        device_type=kind,
        precision_requested=precision,
        precision=resolved,
        torch_imported=torch_imported,
        patches=patches,
        flops_per_patch=flops,
        onnx_precision=on_onnx,
    )
    if available:  # without onnxruntime auto stays silent: torch, as ever
        chosen = f"onnx ({'int8' if on_onnx == 'int8' else 'float32'})"
        shown = chosen if choice.backend == "onnx" else choice.backend
        logger.info("backend=auto -> %s: %s", shown, choice.reason)
    if choice.backend != "onnx":
        return None, loaded
    return (model or load_onnx(path, loaded, on_onnx, calibrate)), loaded
