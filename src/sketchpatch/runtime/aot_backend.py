"""Ahead-of-time compiled generator forwards: AOTInductor packages cached on disk.

``torch.compile`` rebuilds its graphs in every new process (30-50 s at the paper's size), which
never pays off for one sketch. Here the generator is exported once (``torch.export``, one
dynamic batch dimension ``1..max_batch``), compiled by AOTInductor with its weights frozen into
the shared library, and packaged as a ``.pt2`` file; later processes load that package in well
under a second and call it without Python, dynamo or inductor (the package is run by torch's
C++ loader, so ``torch._inductor`` is not even imported).

A package is named after everything it depends on: the generator's weights (their hash), the
input shape, the batch range, dtype and memory format, the torch version and the CPU's
instruction set (or the GPU), so a new checkpoint, torch or machine gets a new package and a
stale one is never loaded. Packages are written atomically (temporary file + ``os.replace``).
Where no C++ compiler is found, or exporting / compiling fails, :func:`load_or_build` logs a
warning and returns the eager forward.

On an AMX CPU at the paper's size the packaged forward is about 3x faster than eager bf16
autocast (``experiments/speed/aot_backend/``).
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import torch
from torch import nn

from sketchpatch.runtime import cache_dirs
from sketchpatch.runtime.cpuinfo import cpu_flags

logger = logging.getLogger(__name__)

# Bump when the export recipe below changes: old packages then stop matching. 2: the reach
# gate is a disc (``nn.generators.disc_max``), not a square.
RECIPE_VERSION = 2
CACHE_ENV = cache_dirs.CACHE_ENV
PACKAGE_SUFFIX = ".pt2"
# Inductor settings of a package build: weights frozen into the library (constant-folded,
# prepacked where inductor can).
BUILD_INDUCTOR_CONFIG = {"freezing": True}
_ISA_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile", "avx512_fp16", "asimd")

Forward = Callable[[torch.Tensor], torch.Tensor]


def have_cpp_compiler() -> bool:
    """Whether a C++ compiler is on PATH (``$CXX``, g++, c++ or clang++)."""
    names = [os.environ.get("CXX", ""), "g++", "c++", "clang++"]
    return any(shutil.which(n) for n in names if n)


def user_cache_dir() -> Path:
    """``$SKETCHPATCH_CACHE``, else ``~/.cache/sketchpatch``, with an ``aot`` subfolder."""
    return cache_dirs.user_cache_dir("aot")


def cache_dir_for(checkpoint: str | Path | None) -> Path:
    """Where the packages of ``checkpoint`` live: ``<its folder>/.sketchpatch-aot`` when that
    folder is writable, else :func:`user_cache_dir` (also for ``None``)."""
    return cache_dirs.cache_dir_for(checkpoint, "aot")


def weights_digest(module: nn.Module) -> str:
    """Hex digest of a module's class, parameter / buffer names, dtypes, shapes and values."""
    h = hashlib.blake2b(digest_size=16)
    h.update(type(module).__qualname__.encode())
    for name, tensor in sorted(module.state_dict().items()):
        t = tensor.detach().cpu().contiguous()
        h.update(f"{name}|{t.dtype}|{tuple(t.shape)}".encode())
        h.update(t.view(torch.uint8).numpy().tobytes() if t.numel() else b"")
    return h.hexdigest()


def _cpu_isa() -> str:
    """torch's CPU capability plus the ISA flags that change the generated kernels."""
    flags = cpu_flags() or set()
    return "+".join([torch.backends.cpu.get_cpu_capability(), *sorted(flags & set(_ISA_FLAGS))])


def machine_tag(device: torch.device) -> str:
    """The part of a package key that names the machine: torch version and CPU ISA / GPU."""
    if device.type == "cuda":
        index = device.index if device.index is not None else torch.cuda.current_device()
        major, minor = torch.cuda.get_device_capability(index)
        where = f"cuda-{torch.cuda.get_device_name(index)}-sm{major}{minor}-{torch.version.cuda}"
    else:
        where = f"cpu-{_cpu_isa()}"
    return f"torch-{torch.__version__}|{where}"


def package_key(
    generator: nn.Module,
    *,
    key: str,
    sample_shape: tuple[int, int, int],
    dtype: torch.dtype,
    max_batch: int,
    channels_last: bool,
    device: torch.device,
) -> str:
    """File stem of the package: ``<key>-<hash of weights, input, dtype, batch, machine>``."""
    parts = [
        f"recipe-{RECIPE_VERSION}",
        weights_digest(generator),
        "x".join(map(str, sample_shape)),
        str(dtype),
        f"batch-1-{max_batch}",
        "channels_last" if channels_last else "contiguous",
        machine_tag(device),
    ]
    digest = hashlib.blake2b("|".join(parts).encode(), digest_size=12).hexdigest()
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in key) or "generator"
    return f"{safe}-{digest}"


class _LowPrecisionConv(nn.Module):
    """A convolution with ``dtype`` weights that casts its input to ``dtype`` (autocast's
    rule for convolutions: low-precision inputs and weights, output in ``dtype``)."""

    def __init__(self, conv: nn.Module, dtype: torch.dtype) -> None:
        super().__init__()
        self.conv, self.dtype = conv.to(dtype), dtype

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x.to(self.dtype))


class _Float32Norm(nn.Module):
    """A normalisation layer computed in float32 (autocast keeps norms there)."""

    def __init__(self, norm: nn.Module) -> None:
        super().__init__()
        self.norm = norm.float()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.norm(x.float())


NORM_TYPES = (nn.InstanceNorm2d, nn.BatchNorm2d, nn.GroupNorm, nn.LayerNorm)


def autocast_like(generator: nn.Module, dtype: torch.dtype) -> nn.Module:
    """A copy of ``generator`` that runs as it does under ``torch.autocast(dtype)``, with no
    autocast: convolutions in ``dtype`` (weights stored so), norms, activations, residual
    sums and the output in float32. ``float32``: an unchanged copy.

    Storing the whole network in bf16 instead puts the instance norms and the residual
    stream in bf16 too, which trained generators do not survive (GT SSIM 0.20 against 0.66,
    ``experiments/speed/aot_backend``).
    """
    import copy

    from sketchpatch.nn.norms import InstanceNorm2d

    module = copy.deepcopy(generator).float()
    if dtype == torch.float32:
        return module
    convs = (nn.Conv2d, nn.ConvTranspose2d)
    for child in list(module.modules()):
        for attr, sub in list(child.named_children()):
            if isinstance(sub, convs):
                setattr(child, attr, _LowPrecisionConv(sub, dtype))
            elif isinstance(sub, (*NORM_TYPES, InstanceNorm2d)):
                setattr(child, attr, _Float32Norm(sub))
    return _Float32Output(module)


class _Float32Output(nn.Module):
    """``module`` with its output cast to float32 (a final convolution ends in ``dtype``)."""

    def __init__(self, module: nn.Module) -> None:
        super().__init__()
        self.module = module

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.module(x.float()).float()


def _memory_format(channels_last: bool) -> torch.memory_format:
    return torch.channels_last if channels_last else torch.contiguous_format


def build_package(
    generator: nn.Module,
    path: Path,
    *,
    sample_shape: tuple[int, int, int],
    dtype: torch.dtype = torch.float32,
    max_batch: int = 64,
    channels_last: bool = True,
    device: torch.device | str = "cpu",
) -> None:
    """Export ``generator`` for batches ``1..max_batch`` and write its AOTInductor package.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] to the same shape; copied, not changed.
        path: the ``.pt2`` file to write (atomically: a temporary file beside it, renamed).
        sample_shape: ``(C, p, p)`` of one input.
        dtype: the convolutions' dtype in the package (``torch.bfloat16``: bf16
            convolutions, the rest float32, as under autocast: :func:`autocast_like`).
        max_batch: the largest batch the package accepts.
        channels_last: the memory format of the inputs it is fed.
        device: where it runs.

    Raises:
        Exception: whatever ``torch.export`` or AOTInductor raise (no compiler, export error).
    """
    from torch._inductor import aoti_compile_and_package  # only a build needs inductor

    device = torch.device(device)
    fmt = _memory_format(channels_last)
    wrapped = autocast_like(generator, dtype).to(device=device).eval()
    wrapped = wrapped.to(memory_format=fmt) if channels_last else wrapped
    example = torch.zeros(min(2, max_batch), *sample_shape, device=device)
    example = example.contiguous(memory_format=fmt)
    batch = torch.export.Dim("batch", min=1, max=max_batch)
    start = time.perf_counter()
    with torch.no_grad():
        program = torch.export.export(wrapped, (example,), dynamic_shapes=({0: batch},))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=PACKAGE_SUFFIX, prefix=f".{path.stem}-", dir=path.parent)
    os.close(fd)
    try:
        aoti_compile_and_package(
            program, package_path=tmp, inductor_configs=dict(BUILD_INDUCTOR_CONFIG)
        )
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide a shared cache from other users
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    logger.info("AOT package built in %.1f s: %s", time.perf_counter() - start, path)


def load_package(path: Path) -> Forward:
    """Load a package with torch's C++ loader (no ``torch._inductor`` import).

    Returns:
        ``forward(x (N, C, p, p) float32) -> (N, C, p, p) float32``.

    Raises:
        RuntimeError: the file is not a loadable package (truncated, foreign, corrupt).
    """
    loader_cls = getattr(getattr(torch._C, "_aoti", None), "AOTIModelPackageLoader", None)
    if loader_cls is None:  # a torch without the C++ binding: the Python API
        from torch._inductor import aoti_load_package

        return aoti_load_package(str(path))
    loader = loader_cls(str(path), "model", False, 1, -1)

    def forward(x: torch.Tensor) -> torch.Tensor:
        return loader.run([x])[0]

    return forward


def _eager_forward(
    generator: nn.Module, dtype: torch.dtype, channels_last: bool, device: torch.device
) -> Forward:
    """The fallback: the generator itself, under autocast to ``dtype`` unless float32."""
    fmt = _memory_format(channels_last)
    module = generator.to(device).eval().to(memory_format=fmt)

    def forward(x: torch.Tensor) -> torch.Tensor:
        x = x.contiguous(memory_format=fmt)
        if dtype == torch.float32:
            return module(x)
        with torch.autocast(device.type, dtype=dtype):
            return module(x).float()

    return forward


def load_or_build(
    generator: nn.Module,
    *,
    key: str,
    cache_dir: Path,
    sample_shape: tuple[int, int, int],
    dtype: torch.dtype = torch.float32,
    max_batch: int = 64,
    channels_last: bool = True,
    device: torch.device | str = "cpu",
) -> Forward:
    """The compiled forward of ``generator``: its cached package, built first if missing.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] (ink = +1) to the same shape.
        key: readable prefix of the package's file name (e.g. the checkpoint's stem); the
            rest of the name hashes the weights, shapes, dtype, batch range and machine.
        cache_dir: folder of the packages (see :func:`cache_dir_for`).
        sample_shape: ``(C, p, p)`` of one input patch.
        dtype: ``torch.float32`` or ``torch.bfloat16`` (weights and activations; bf16 only
            pays on CPUs with AMX / AVX-512 BF16 and on GPUs).
        max_batch: the package accepts ``1..max_batch``; larger batches are split.
        channels_last: feed channels-last tensors (the faster layout for oneDNN on CPU).
        device: where it runs.

    Returns:
        ``forward(x (N, C, p, p) float32 in [-1, 1]) -> (N, C, p, p) float32 in [-1, 1]``;
        the eager generator (with a logged warning) when no package can be built or loaded.
    """
    device = torch.device(device)
    fmt = _memory_format(channels_last)
    generator = generator.eval()
    path = Path(cache_dir) / (
        package_key(
            generator,
            key=key,
            sample_shape=tuple(sample_shape),
            dtype=dtype,
            max_batch=max_batch,
            channels_last=channels_last,
            device=device,
        )
        + PACKAGE_SUFFIX
    )
    run: Forward | None = None
    if path.is_file():
        try:
            run = load_package(path)
            logger.info("AOT package loaded: %s", path)
        except Exception as err:  # a broken file: rebuild it
            logger.warning("AOT package %s unreadable (%s); rebuilding it", path, err)
    if run is None:
        if device.type == "cpu" and not have_cpp_compiler():
            logger.warning("backend=aot: no C++ compiler found (set CXX or install g++); eager")
            return _eager_forward(generator, dtype, channels_last, device)
        logger.info("building the AOT package of %s (once per checkpoint and machine)", key)
        try:
            build_package(
                generator,
                path,
                sample_shape=tuple(sample_shape),
                dtype=dtype,
                max_batch=max_batch,
                channels_last=channels_last,
                device=device,
            )
            run = load_package(path)
        except Exception as err:
            logger.warning("backend=aot: building the package failed (%s); eager", err)
            return _eager_forward(generator, dtype, channels_last, device)

    def forward(x: torch.Tensor) -> torch.Tensor:
        # an outer autocast (a Trainer's bf16-mixed) must not touch the package's fallbacks
        with torch.autocast(device.type, enabled=False):
            chunks = [
                run(chunk.to(device, torch.float32).contiguous(memory_format=fmt))
                for chunk in x.split(max_batch)
            ]
        return chunks[0] if len(chunks) == 1 else torch.cat(chunks)

    return forward
