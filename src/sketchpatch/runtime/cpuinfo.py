"""What ``/proc/cpuinfo`` says about this CPU, read without torch.

The one reader of that file: the precision choice (:mod:`sketchpatch.runtime.precision`:
native bf16 instructions), the AOT package key (:mod:`sketchpatch.runtime.aot_backend`) and the
machine records of the benchmarks (:mod:`sketchpatch.runtime.perf`) all ask here.
"""

from __future__ import annotations

import platform
from pathlib import Path

CPUINFO = Path("/proc/cpuinfo")
# x86 flags of native bf16 arithmetic (AVX-512 without them only emulates bf16)
NATIVE_BF16_FLAGS = ("amx_bf16", "avx512_bf16")
# x86 flags of int8 dot products (what makes ONNX Runtime's quantized convolutions fast)
INT8_DOT_FLAGS = ("amx_int8", "avx512_vnni", "avx_vnni")


def cpuinfo_value(*keys: str) -> str | None:
    """The value of the first ``/proc/cpuinfo`` line starting with one of ``keys``, or None
    (no such line, or no readable file: not Linux)."""
    try:
        text = CPUINFO.read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith(keys):
            return line.split(":", 1)[1].strip()
    return None


def cpu_flags() -> set[str] | None:
    """The CPU's feature flags (x86 ``flags``, ARM ``Features``), or None where unreadable."""
    value = cpuinfo_value("flags", "Features")
    return None if value is None else set(value.split())


def cpu_model() -> str:
    """The CPU's ``model name`` (else :func:`platform.processor`, else the machine type)."""
    return cpuinfo_value("model name") or platform.processor() or platform.machine()


def isa_class(flags: set[str] | None = None) -> str:
    """``"AMX"``, ``"AVX-512"``, ``"AVX2"`` or ``"other"``: the widest matrix / vector unit.

    Args:
        flags: CPU flags (default: this CPU's, :func:`cpu_flags`).
    """
    flags = (cpu_flags() or set()) if flags is None else flags
    if "amx_bf16" in flags or "amx_tile" in flags:
        return "AMX"
    if "avx512f" in flags:
        return "AVX-512"
    if "avx2" in flags:
        return "AVX2"
    return "other"


def native_bf16_flags(flags: set[str]) -> list[str]:
    """Which of :data:`NATIVE_BF16_FLAGS` are in ``flags``."""
    return [f for f in NATIVE_BF16_FLAGS if f in flags]


def int8_dot_flags(flags: set[str]) -> list[str]:
    """Which of :data:`INT8_DOT_FLAGS` are in ``flags``."""
    return [f for f in INT8_DOT_FLAGS if f in flags]
