"""Which device a run will use, decided without importing torch where no GPU can be there.

``device=auto`` means "a GPU if torch sees one". Asking torch costs its import (about 1.4 s);
on a machine without a GPU driver the answer is known without it, which lets a torch-free
stylization (``backend=onnx``) stay torch-free.
"""

from __future__ import annotations

import platform
import shutil
from pathlib import Path

# files whose presence means a GPU driver is loaded (NVIDIA; AMD ROCm's kernel driver)
_GPU_DRIVER_FILES = ("/proc/driver/nvidia/version", "/dev/nvidiactl", "/dev/nvidia0", "/dev/kfd")


def gpu_driver_present() -> bool:
    """Whether a GPU that torch could use may be here: a GPU driver on Linux, ``nvidia-smi``
    on Windows; never on macOS (this project runs no MPS)."""
    system = platform.system()
    if system == "Darwin":
        return False
    if system == "Linux":
        return any(Path(p).exists() for p in _GPU_DRIVER_FILES)
    return shutil.which("nvidia-smi") is not None


def device_type(device: object) -> str:
    """``"cuda"`` or ``"cpu"`` for ``device`` (``auto``, ``cpu``, ``gpu``, ``cuda[:i]`` or a
    ``torch.device``). ``auto`` imports torch only where :func:`gpu_driver_present`."""
    kind = getattr(device, "type", None) or str(device).split(":", 1)[0]
    if kind == "auto":
        if not gpu_driver_present():
            return "cpu"
        import torch

        return "cuda" if torch.cuda.is_available() else "cpu"
    return "cuda" if kind in ("cuda", "gpu") else "cpu"
