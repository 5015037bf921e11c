"""``backend=auto``: ONNX Runtime or torch, by what a whole call would cost.

ONNX Runtime (:mod:`sketchpatch.onnx_backend`) runs float32 only, but a process that uses it
never imports torch (about 1.4 s). Measured on an AMX CPU at one thread
(``experiments/speed/start_up``): per patch, ONNX float32 is about 1.6x faster than torch
float32 and about 2x slower than torch bf16 autocast. So:

* float32 (``precision=32``, or ``auto`` on a CPU without native bf16): ONNX, always;
* bf16 by ``auto``: ONNX while the patches' extra cost stays below the import it saves
  (zero where torch is imported already), i.e. up to ``TORCH_IMPORT_S / (FLOPs per patch x
  (ONNX - bf16 seconds per FLOP))`` patches: about 900 at the shipped size (0.16 GFLOP a
  patch), far fewer at the paper's;
* ``precision=bf16`` asked for, a GPU, no ``onnxruntime``: torch, as before.

The patch count is estimated from the inputs' pixels (``pixels / stride^2``, stride 48): an
upper bound, as patches without ink are skipped.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

# every translator backend; the torch ones are run by sketchpatch.inference.translator
TORCH_BACKENDS = ("eager", "compile", "aot")
BACKENDS = ("auto", "onnx", *TORCH_BACKENDS)
STRIDE = 48  # the default grid: 64 px patches overlapping by 16
# Measured by experiments/speed/start_up (one thread, AMX CPU): what a torch-free process
# saves (torch's import and the parts of sketchpatch that need it) and the generator's cost.
TORCH_IMPORT_S = 1.4
ONNX_FP32_S_PER_GFLOP = 0.0173
TORCH_BF16_S_PER_GFLOP = 0.0079


def onnxruntime_available() -> bool:
    """Whether ``onnxruntime`` can be imported (checked without importing it)."""
    if "onnxruntime" in sys.modules:
        return sys.modules["onnxruntime"] is not None
    try:
        return importlib.util.find_spec("onnxruntime") is not None
    except (ImportError, ValueError):
        return False


@dataclass(frozen=True)
class BackendChoice:
    """``backend``: ``"onnx"`` or ``"torch"`` (eager or AOT, as before); ``reason``: why."""

    backend: str
    reason: str


def estimate_patches(paths: Iterable[str | os.PathLike[str]], stride: int = STRIDE) -> int:
    """Patches a run over ``paths`` translates at most: ``sum(width x height) / stride^2``
    from the files' headers (SVG: its declared size); unreadable files count 0."""
    from PIL import Image

    from sketchpatch.data import io

    pixels = 0
    for path in paths:
        path = Path(path)
        try:
            if path.suffix.lower() == ".svg":
                size = io._svg_size(path.read_text(errors="replace"))
            else:
                with Image.open(path) as im:
                    size = im.size
        except (OSError, ValueError, SyntaxError):
            continue
        if size is not None:
            pixels += int(size[0]) * int(size[1])
    return -(-pixels // (stride * stride))


def choose_backend(
    *,
    onnx_available: bool,
    device_type: str,
    precision_requested: str,
    precision: str,
    torch_imported: bool,
    patches: int | None,
    flops_per_patch: int | None,
) -> BackendChoice:
    """What ``backend=auto`` runs (see the module docstring).

    Args:
        onnx_available: ``onnxruntime`` can be imported.
        device_type: ``"cpu"`` or ``"cuda"``.
        precision_requested: ``auto``, ``bf16`` or ``32`` as given.
        precision: what it resolves to here, ``bf16`` or ``32``.
        torch_imported: torch is imported already (nothing to save).
        patches: the run's estimated patch count (None: unknown).
        flops_per_patch: the generator's forward FLOPs per patch (None: unknown).
    """
    if not onnx_available:
        return BackendChoice("torch", "onnxruntime is not installed")
    if device_type != "cpu":
        return BackendChoice("torch", "a GPU run (ONNX Runtime runs here on the CPU only)")
    if precision_requested == "bf16":
        return BackendChoice("torch", "precision=bf16 asked for (ONNX runs float32)")
    if precision != "bf16":
        return BackendChoice("onnx", "float32, where ONNX Runtime is faster per patch than torch")
    if patches is None or not flops_per_patch:
        return BackendChoice("torch", "bf16 is native here and the patch count is unknown")
    saved = 0.0 if torch_imported else TORCH_IMPORT_S
    extra = patches * flops_per_patch / 1e9 * (ONNX_FP32_S_PER_GFLOP - TORCH_BF16_S_PER_GFLOP)
    costs = (
        f"~{patches} patches x {flops_per_patch / 1e9:.2f} GFLOP: ONNX float32 costs "
        f"~{extra:.2f} s more than torch bf16, against {saved:.1f} s of torch import saved"
    )
    return BackendChoice("onnx" if extra < saved else "torch", costs)
