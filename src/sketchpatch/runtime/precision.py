"""Which float precision to run in: bf16 only where the hardware makes it fast.

bf16 autocast is 3-10x faster than fp32 on a GPU with bf16 and on CPUs with native bf16
instructions (AMX, AVX-512 BF16), but on a CPU without them (e.g. AVX2 only) PyTorch falls
back to a reference convolution that is about 16x *slower* than fp32. ``auto`` therefore
picks bf16 only where it is native. Names: inference uses ``bf16`` / ``32``, the Lightning
Trainer ``bf16-mixed`` / ``32-true`` (any other Trainer precision passes through).

On x86 (Linux) the CPU answer comes from ``/proc/cpuinfo`` alone, so a torch-free stylization
(``backend=onnx``) decides ``auto`` without importing torch; elsewhere torch's oneDNN answers.
"""

from __future__ import annotations

import functools
import logging
import os
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sketchpatch.runtime import cpuinfo

if TYPE_CHECKING:
    import torch

logger = logging.getLogger(__name__)

INFERENCE_PRECISIONS = ("auto", "bf16", "32")
# Lightning's names for the two this project tunes for; others (16-mixed, 64-true, ...)
# are passed through untouched
TRAINER_BF16, TRAINER_FP32 = "bf16-mixed", "32-true"
CPU_BF16_ENV = "SKETCHPATCH_CPU_BF16"
CPU_INT8_ENV = "SKETCHPATCH_CPU_INT8"
# stylize's precisions: int8 runs an ST model quantized for ONNX Runtime
# (sketchpatch.runtime.onnx_int8)
STYLIZE_PRECISIONS = (*INFERENCE_PRECISIONS, "int8")


@dataclass(frozen=True)
class Support:
    """Whether a precision (bf16, int8) is fast on a device, and why (one line for the log)."""

    fast: bool
    reason: str


def _cpu_flags() -> set[str] | None:
    """The CPU feature flags (:func:`sketchpatch.runtime.cpuinfo.cpu_flags`), None where
    unreadable."""
    return cpuinfo.cpu_flags()


def _mkldnn_bf16_supported() -> bool:
    """torch's own answer: does oneDNN run bf16 natively on this CPU?"""
    import torch

    try:
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    except (AttributeError, RuntimeError):
        return False


@functools.cache
def cpu_bf16_support() -> Support:
    """bf16 support of this CPU. On x86 Linux the native bf16 instructions decide (AMX or
    AVX-512 BF16 in ``/proc/cpuinfo``; AVX-512 without them only emulates bf16), no torch
    needed; elsewhere torch's oneDNN check. ``SKETCHPATCH_CPU_BF16=0`` (or ``1``) overrides
    the answer, e.g. to run fp32 anyway or to reproduce an AVX2-only machine's choice together
    with ``ONEDNN_MAX_CPU_ISA=AVX2``."""
    forced = os.environ.get(CPU_BF16_ENV, "").strip()
    if forced in ("0", "1"):
        return Support(forced == "1", f"{CPU_BF16_ENV}={forced}")
    flags = _cpu_flags()
    if flags is not None and "avx2" in flags:  # x86: the bf16 instructions decide
        native = cpuinfo.native_bf16_flags(flags)
        if not native:
            isa = cpuinfo.isa_class(flags)
            return Support(False, f"CPU ({isa}) has no native bf16 (lacks AMX / AVX-512 BF16)")
        return Support(True, f"CPU has native bf16 ({', '.join(native)})")
    import torch

    capability = torch.backends.cpu.get_cpu_capability()
    if not _mkldnn_bf16_supported():
        return Support(False, f"CPU ({capability}) has no native bf16 in torch's oneDNN")
    return Support(True, f"CPU ({capability}) has native bf16 in torch's oneDNN")


def cpu_int8_support() -> Support:
    """Whether this CPU runs ONNX Runtime's int8 convolutions fast: int8 dot-product
    instructions (AVX-512 VNNI, AVX-VNNI, AMX int8) in ``/proc/cpuinfo``.
    ``SKETCHPATCH_CPU_INT8=0`` (or ``1``) overrides the answer (``0``: float32 ONNX)."""
    forced = os.environ.get(CPU_INT8_ENV, "").strip()
    if forced in ("0", "1"):
        return Support(forced == "1", f"{CPU_INT8_ENV}={forced}")
    flags = _cpu_flags()
    if flags is None:
        return Support(False, "CPU flags unreadable")
    found = cpuinfo.int8_dot_flags(flags)
    if found:
        return Support(True, f"CPU has int8 dot products ({', '.join(found)})")
    isa = cpuinfo.isa_class(flags)
    return Support(False, f"CPU ({isa}) has no int8 dot products (VNNI / AMX int8)")


def onnx_precision(requested: str) -> str:
    """``"int8"`` or ``"32"``: what an ONNX Runtime stylization runs for ``requested``
    (``auto``: int8 where :func:`cpu_int8_support` says it is fast; ``int8``; ``32``)."""
    requested = str(requested)
    if requested == "int8":
        return "int8"
    if requested == "auto":
        return "int8" if cpu_int8_support().fast else "32"
    return "32"


def bf16_support(device: str | torch.device) -> Support:
    """bf16 support of ``device`` (``cpu``, ``cuda[:i]``; anything else counts as CPU)."""
    kind = getattr(device, "type", None) or str(device).split(":", 1)[0]
    if kind in ("cuda", "gpu"):
        import torch

        device = torch.device("cuda" if str(device) == "gpu" else device)
        if torch.cuda.is_available() and torch.cuda.is_bf16_supported():
            return Support(True, f"GPU {torch.cuda.get_device_name(device)} supports bf16")
        return Support(False, "GPU without bf16 support")
    return cpu_bf16_support()


@functools.cache
def _warn_slow_bf16(reason: str) -> None:
    """Warn once per process and reason that an explicit bf16 will be slow."""
    warnings.warn(
        f"bf16 was asked for, but {reason}: bf16 runs many times slower than fp32 here "
        "(precision=auto or 32 avoids this)",
        RuntimeWarning,
        stacklevel=3,
    )


def inference_precision(requested: str, device: str | torch.device, log: bool = True) -> str:
    """``bf16`` or ``32`` for ``requested`` in ``auto | bf16 | 32`` on ``device``; logs the
    choice of ``auto`` (unless ``log`` is false) and warns once when bf16 is asked for where
    it is slow."""
    requested = str(requested)
    if requested in ("32", "fp32", "32-true"):
        return "32"
    support = bf16_support(device)
    if requested in ("bf16", "bf16-mixed"):
        if not support.fast:
            _warn_slow_bf16(support.reason)
        return "bf16"
    if requested != "auto":
        raise ValueError(f"precision={requested!r}: expected one of {INFERENCE_PRECISIONS}")
    chosen = "bf16" if support.fast else "32"
    if log:
        logger.info("precision=auto -> %s: %s", chosen, support.reason)
    return chosen


def trainer_precision(requested: str | int, accelerator: str) -> str | int:
    """The Lightning ``Trainer(precision=...)`` for ``requested`` on ``accelerator``
    (``cpu``, ``gpu``, ``cuda``, ``auto``): ``auto`` becomes ``bf16-mixed`` where bf16 is
    native, else ``32-true``; other values pass through (bf16 warns once where slow)."""
    device = _accelerator_device(accelerator)
    if str(requested) == "auto":
        return TRAINER_BF16 if inference_precision("auto", device) == "bf16" else TRAINER_FP32
    if str(requested).startswith("bf16"):
        inference_precision("bf16", device)  # the warning only
    return requested


def _accelerator_device(accelerator: str) -> str:
    """The torch device type Lightning will pick for ``accelerator``."""
    if accelerator in ("gpu", "cuda"):
        return "cuda"
    if accelerator == "auto":
        import torch

        return "cuda" if torch.cuda.is_available() else "cpu"
    return "cpu"
