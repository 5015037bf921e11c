"""``backend=auto``: ONNX Runtime or torch, by what a whole call would cost.

ONNX Runtime (:mod:`sketchpatch.runtime.onnx_backend`) runs float32 only, but a process that
uses it never imports torch. Measured on an AMX CPU at one thread (``experiments/speed/start_up``):
a whole call on ONNX saves about 1.25 s of start-up; per patch, ONNX float32 is 1.2-1.4x
faster than torch float32 and 1.4-2.1x slower than torch bf16 autocast, which makes
a stylization about 6.5 ms longer per GFLOP of patches translated. So:

* float32 (``precision=32``, or ``auto`` on a CPU without native bf16): ONNX, always;
* bf16 by ``auto``: ONNX while the patches' extra cost stays below the start-up it saves
  (zero where torch is imported already), i.e. up to ``TORCH_IMPORT_S / (GFLOP per patch x
  ONNX_EXTRA_S_PER_GFLOP)`` patches: about 1200 at the shipped size (0.16 GFLOP a patch,
  a 1024 px sketch has at most ~500), about 180 for ngf 32 x 6 (1.08 GFLOP), a handful at
  the paper's size;
* ``precision=bf16`` asked for, a GPU, no ``onnxruntime``: torch, as before.

ONNX runs int8 (:mod:`sketchpatch.runtime.onnx_int8`) where the CPU has int8 dot products (or
``precision=int8`` asks for it): per patch that is about as fast as torch bf16 on an AMX CPU
(``ONNX_INT8_EXTRA_S_PER_GFLOP``), so ``auto`` then takes ONNX for runs of up to ~1800
patches at ngf 32 x 6.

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
# Measured by experiments/speed/start_up (one thread, AMX CPU, 1024 px sketch): what a
# torch-free call saves (torch's import and the parts of sketchpatch that need it: 1.25 s
# and 1.31 s at the two model sizes), and how much longer stylize_ink runs on ONNX float32
# than on torch bf16, per GFLOP of translated patches (6.8 ms and 5.9 ms).
TORCH_IMPORT_S = 1.25
ONNX_EXTRA_S_PER_GFLOP = 0.0065
# the same for ONNX int8 against torch bf16 (experiments/speed/int8_onnx)
ONNX_INT8_EXTRA_S_PER_GFLOP = 0.0007


def onnxruntime_available() -> bool:
    """Whether ``onnxruntime`` can be imported (checked without importing it)."""
    if "onnxruntime" in sys.modules:
        return sys.modules["onnxruntime"] is not None
    try:
        return importlib.util.find_spec("onnxruntime") is not None
    except (ImportError, ValueError):
        return False


def require_onnxruntime() -> None:
    """Raise :class:`~sketchpatch.runtime.config_utils.ConfigError` (one line) where
    ``onnxruntime`` cannot be imported: what ``backend=onnx`` says then."""
    from sketchpatch.runtime.config_utils import ConfigError  # omegaconf only when raised

    if not onnxruntime_available():
        raise ConfigError(
            "backend=onnx: onnxruntime is not installed (pip install onnxruntime, or choose "
            "backend=auto or eager)"
        )


@dataclass(frozen=True)
class BackendChoice:
    """``backend``: ``"onnx"`` or ``"torch"`` (eager or AOT, as before); ``reason``: why."""

    backend: str
    reason: str


def estimate_patches(paths: Iterable[str | os.PathLike[str]], stride: int = STRIDE) -> int:
    """Patches a run over ``paths`` translates at most: ``sum(width x height) / stride^2``
    from the files' headers (SVG: its declared size). A file that fails here in any way (not
    a regular file, gone, a decompression bomb, a decoder's crash) counts 0: it fails again,
    named, when the run reads it, and the others run."""
    import warnings

    from PIL import Image

    from sketchpatch.data.io import require_regular_file
    from sketchpatch.data.svg_size import svg_pixel_size

    pixels = 0
    for path in paths:
        path = Path(path)
        try:
            require_regular_file(path, str(path))  # a named pipe is never opened
            if path.suffix.lower() == ".svg":
                size = svg_pixel_size(path.read_text(errors="replace"))
            else:
                with warnings.catch_warnings():  # the size is checked when it is read
                    warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                    with Image.open(path) as im:
                        size = im.size
        except Exception:  # noqa: BLE001 - see above: never the run's end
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
    onnx_precision: str = "32",
) -> BackendChoice:
    """What ``backend=auto`` runs (see the module docstring).

    Args:
        onnx_available: ``onnxruntime`` can be imported.
        device_type: ``"cpu"`` or ``"cuda"``.
        precision_requested: ``auto``, ``bf16``, ``32`` or ``int8`` as given.
        precision: what torch would run here, ``bf16`` or ``32`` (``int8`` when asked for).
        torch_imported: torch is imported already (nothing to save).
        patches: the run's estimated patch count (None: unknown).
        flops_per_patch: the generator's forward FLOPs per patch (None: unknown).
        onnx_precision: what ONNX would run, ``"32"`` or ``"int8"``.
    """
    if not onnx_available:
        return BackendChoice("torch", "onnxruntime is not installed")
    if precision_requested == "int8":
        return BackendChoice("onnx", "precision=int8 asked for (ONNX Runtime, on the CPU)")
    if device_type != "cpu":
        return BackendChoice("torch", "a GPU run (ONNX Runtime runs here on the CPU only)")
    if precision_requested == "bf16":
        return BackendChoice("torch", "precision=bf16 asked for (ONNX runs float32 or int8)")
    kind = "int8" if onnx_precision == "int8" else "float32"
    if precision != "bf16":
        return BackendChoice("onnx", f"{kind}, where ONNX Runtime is faster per patch than torch")
    if patches is None or not flops_per_patch:
        return BackendChoice("torch", "bf16 is native here and the patch count is unknown")
    saved = 0.0 if torch_imported else TORCH_IMPORT_S
    per_gflop = ONNX_INT8_EXTRA_S_PER_GFLOP if kind == "int8" else ONNX_EXTRA_S_PER_GFLOP
    extra = patches * flops_per_patch / 1e9 * per_gflop
    costs = (
        f"~{patches} patches x {flops_per_patch / 1e9:.2f} GFLOP: ONNX {kind} costs "
        f"~{extra:.2f} s more than torch bf16, against {saved:.1f} s of torch import saved"
    )
    return BackendChoice("onnx" if extra < saved else "torch", costs)
