"""Which float precision to run in: bf16 only where the hardware makes it fast.

bf16 autocast is 3-10x faster than fp32 on a GPU with bf16 and on CPUs with native bf16
instructions (AMX, AVX-512 BF16), but on a CPU without them (e.g. AVX2 only) PyTorch falls
back to a reference convolution that is about 16x *slower* than fp32. ``auto`` therefore
picks bf16 only where it is native. Names: inference uses ``bf16`` / ``32``, the Lightning
Trainer ``bf16-mixed`` / ``32-true`` (any other Trainer precision passes through).
"""

from __future__ import annotations

import functools
import logging
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import torch

logger = logging.getLogger(__name__)

INFERENCE_PRECISIONS = ("auto", "bf16", "32")
# Lightning's names for the two this project tunes for; others (16-mixed, 64-true, ...)
# are passed through untouched
TRAINER_BF16, TRAINER_FP32 = "bf16-mixed", "32-true"
_NATIVE_BF16_FLAGS = ("amx_bf16", "avx512_bf16")
CPU_BF16_ENV = "SKETCHPATCH_CPU_BF16"


@dataclass(frozen=True)
class BF16Support:
    """Whether bf16 is fast on a device, and why (one line for the log)."""

    fast: bool
    reason: str


def _cpu_flags() -> set[str] | None:
    """The CPU feature flags of ``/proc/cpuinfo`` (Linux), or ``None`` where unreadable."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith(("flags", "Features")):
            return set(line.split(":", 1)[1].split())
    return None


def _mkldnn_bf16_supported() -> bool:
    """torch's own answer: does oneDNN run bf16 natively on this CPU?"""
    try:
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    except (AttributeError, RuntimeError):
        return False


@functools.cache
def cpu_bf16_support() -> BF16Support:
    """bf16 support of this CPU: torch's oneDNN check, and on x86 Linux also the native
    bf16 instructions (AVX-512 without AVX-512 BF16 / AMX only emulates bf16).
    ``SKETCHPATCH_CPU_BF16=0`` (or ``1``) overrides the answer, e.g. to run fp32 anyway or
    to reproduce an AVX2-only machine's choice together with ``ONEDNN_MAX_CPU_ISA=AVX2``."""
    forced = os.environ.get(CPU_BF16_ENV, "").strip()
    if forced in ("0", "1"):
        return BF16Support(forced == "1", f"{CPU_BF16_ENV}={forced}")
    capability = torch.backends.cpu.get_cpu_capability()
    if not _mkldnn_bf16_supported():
        return BF16Support(False, f"CPU ({capability}) has no native bf16 in torch's oneDNN")
    flags = _cpu_flags()
    if flags is not None and "avx2" in flags:  # x86: ask for the bf16 instructions too
        native = [f for f in _NATIVE_BF16_FLAGS if f in flags]
        if not native:
            return BF16Support(False, f"CPU ({capability}) lacks AMX / AVX-512 BF16")
        return BF16Support(True, f"CPU has native bf16 ({', '.join(native)})")
    return BF16Support(True, f"CPU ({capability}) has native bf16 in torch's oneDNN")


def bf16_support(device: str | torch.device) -> BF16Support:
    """bf16 support of ``device`` (``cpu``, ``cuda[:i]``; anything else counts as CPU)."""
    device = torch.device(device)
    if device.type == "cuda":
        if torch.cuda.is_available() and torch.cuda.is_bf16_supported():
            return BF16Support(True, f"GPU {torch.cuda.get_device_name(device)} supports bf16")
        return BF16Support(False, "GPU without bf16 support")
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


def inference_precision(requested: str, device: str | torch.device) -> str:
    """``bf16`` or ``32`` for ``requested`` in ``auto | bf16 | 32`` on ``device``; logs the
    choice of ``auto`` and warns once when bf16 is asked for where it is slow."""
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
    if accelerator == "auto" and torch.cuda.is_available():
        return "cuda"
    return "cpu"
