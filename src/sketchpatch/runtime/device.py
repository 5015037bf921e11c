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


def missing_gpu(device: object) -> str | None:
    """Why ``device`` cannot run here: None where it names no GPU (``auto``, ``cpu``) or
    torch can use the GPU it names; else one line (a CPU-only torch, no GPU found, no such
    GPU number). Imports torch only for a GPU device."""
    kind = getattr(device, "type", None) or str(device).split(":", 1)[0]
    if kind not in ("cuda", "gpu"):
        return None
    import torch

    if not torch.cuda.is_available():
        if torch.version.cuda is None and torch.version.hip is None:
            return f"this torch ({torch.__version__}) is built without GPU support"
        return "torch finds no GPU here (no GPU driver or device)"
    index = getattr(device, "index", None)
    if index is None and ":" in str(device):
        index = int(str(device).split(":", 1)[1])
    if index is not None and index >= torch.cuda.device_count():
        return f"no GPU number {index} (torch finds {torch.cuda.device_count()})"
    return None
