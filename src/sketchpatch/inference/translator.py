"""Patch translators: a generator ``nn.Module`` as a batch function of ``[0, 1]`` ink patches.

Backends: eager PyTorch (optionally under autocast, channels-last), ``torch.compile``'d
with frozen weights, run in a few fixed batch sizes, and an AOTInductor package built once per
weights and machine (:mod:`sketchpatch.runtime.aot_backend`). Every backend translates each sample
independently of its batch mates, so quilting gives the same result whatever the batching.
"""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from sketchpatch.imaging.ink import from_net, to_net
from sketchpatch.inference.backend_choice import TORCH_BACKENDS
from sketchpatch.quilting.quilt import Translator

logger = logging.getLogger(__name__)


def batch_buckets(max_batch: int) -> list[int]:
    """Batch sizes a compiled translator runs: powers of two below ``max_batch``, then it."""
    sizes = [1]
    while sizes[-1] * 2 < max_batch:
        sizes.append(sizes[-1] * 2)
    return sorted({*sizes, max(1, max_batch)})


def split_into_buckets(n: int, buckets: list[int], call_cost: float = 1.0) -> list[int]:
    """Cheapest way to run ``n`` samples as batches whose sizes are in ``buckets``.

    A batch of bucket size ``b`` costs ``call_cost + b`` (in units of one sample's compute:
    ``call_cost`` is the fixed cost of a forward pass); a batch may hold fewer than ``b``
    samples (zero-padded). Returns the real sample counts of the batches, e.g. 9 -> [8, 1]
    and 15 -> [15] (padded to 16) with the default buckets.
    """
    best: list[float] = [0.0] + [float("inf")] * n
    choice = [0] * (n + 1)
    for m in range(1, n + 1):
        for b in buckets:
            cost = best[max(0, m - b)] + call_cost + b
            if cost < best[m]:
                best[m], choice[m] = cost, b
    out, m = [], n
    while m > 0:
        out.append(min(choice[m], m))
        m -= out[-1]
    return out


def have_cpp_compiler() -> bool:
    """Whether a C++ compiler is on PATH (``$CXX``, g++, c++ or clang++): ``torch.compile``
    builds its CPU kernels with one."""
    names = [os.environ.get("CXX", ""), "g++", "c++", "clang++"]
    return any(shutil.which(n) for n in names if n)


# Inductor settings of a compiled translator, read when a graph is built: the weights frozen
# into the graph (prepacked for oneDNN), its calls made from C++ rather than a Python wrapper.
COMPILED_INDUCTOR_CONFIG = {"freezing": True, "cpp_wrapper": True}


def compiled_guard_options() -> dict[str, Any] | None:
    """``torch.compile`` options of a compiled translator: guards on the input tensors only.

    The generator is private to its translator and its weights are frozen into the graph, so
    guarding its attributes on every call only costs time (about 1-2 ms per call); the input
    guards pick the graph of each batch size. None where this torch has no guard filters.
    """
    keep_inputs = getattr(torch.compiler, "keep_tensor_guards_unsafe", None)
    return {"guard_filter_fn": keep_inputs} if keep_inputs else None


TRANSLATOR_BACKENDS = TORCH_BACKENDS


def torch_translator(
    generator: nn.Module,
    device: torch.device | str = "cpu",
    autocast_dtype: torch.dtype | None = None,
    channels_last: bool = False,
    compile: bool = False,
    max_batch: int = 64,
    backend: str | None = None,
    aot_cache: str | os.PathLike[str] | None = None,
    aot_key: str = "generator",
    patch_size: int = 64,
) -> Translator:
    """Wrap a generator ([-1, 1] in and out) as a batch translator of ``[0, 1]`` ink patches.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] (ink = +1) to the same shape.
        device: where to run it.
        autocast_dtype: e.g. ``torch.bfloat16`` to autocast (fast on AMX CPUs and GPUs).
        channels_last: feed channels-last tensors (pair with bf16 on CPU).
        compile: ``torch.compile`` the generator for inference, its weights frozen into the
            graph (prepacked for oneDNN: the main gain at small batches), called through
            inductor's C++ wrapper and guarded on its input tensors only (later changes to
            the generator's weights or attributes are not seen). Batches run in
            sizes from :func:`batch_buckets` (zero-padded, or split, see
            :func:`split_into_buckets`), so at most a handful of graphs are built (seconds
            each, once per process; inductor caches the kernels on disk for later ones).
            Every sample is still translated independently of its batch mates.
        max_batch: the largest batch the caller sends (sets the buckets when compiling).
        backend: ``"eager"``, ``"compile"`` (as ``compile=True``) or ``"aot"``: an
            AOTInductor package of the generator, built once per weights and machine into
            ``aot_cache`` and loaded in well under a second later
            (:mod:`sketchpatch.runtime.aot_backend`; eager with a warning where it cannot be
            built).
            Its dtype is ``autocast_dtype``, else that of an autocast active at this call
            (a Trainer's bf16-mixed), else float32. ``None``: from ``compile``.
        aot_cache: the packages' folder (``None``: the user cache, see
            :func:`sketchpatch.runtime.aot_backend.user_cache_dir`).
        aot_key: readable prefix of the package file name (e.g. the checkpoint's stem).
        patch_size: the patch side ``p`` (the AOT package is built for ``(C, p, p)``).

    Returns:
        ``translate(hybrids (N, C, p, p) float32 ink) -> (N, C, p, p) float32 ink``.

    Raises:
        ValueError: an unknown ``backend``.
    """
    backend = backend or ("compile" if compile else "eager")
    if backend not in TRANSLATOR_BACKENDS:
        raise ValueError(f"backend must be one of {TRANSLATOR_BACKENDS}, got {backend!r}")
    compile = backend == "compile"
    device = torch.device(device)
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    generator = generator.to(device).eval()
    if channels_last:
        generator = generator.to(memory_format=torch.channels_last)
    if compile and device.type == "cpu" and not have_cpp_compiler():
        logger.warning("compile: no C++ compiler found (set CXX or install g++); running eager")
        compile = False
    forward: Callable[[torch.Tensor], torch.Tensor] = generator
    if autocast_dtype is None and torch.is_autocast_enabled(device.type):
        run_dtype = torch.get_autocast_dtype(device.type)  # an outer autocast decides
    else:
        run_dtype = autocast_dtype or torch.float32
    if backend == "aot":
        from sketchpatch.runtime.aot_backend import load_or_build, user_cache_dir

        dtype = run_dtype
        channels = next(m for m in generator.modules() if isinstance(m, nn.Conv2d)).in_channels
        forward = load_or_build(
            generator,
            key=aot_key,
            cache_dir=user_cache_dir() if aot_cache is None else Path(aot_cache),
            sample_shape=(channels, patch_size, patch_size),
            dtype=dtype,
            max_batch=max_batch,
            channels_last=channels_last,
            device=device,
        )
        autocast_dtype = None  # the package runs in its own dtype
    if compile:
        # imported here only: about a second of import time that eager runs need not pay
        import torch._inductor.config as inductor_config

        compiled = torch.compile(generator, dynamic=False, options=compiled_guard_options())
        buckets = batch_buckets(max_batch)

        def forward(x: torch.Tensor) -> torch.Tensor:
            outs = []
            with inductor_config.patch(**COMPILED_INDUCTOR_CONFIG):
                for chunk in x.split(split_into_buckets(len(x), buckets)):
                    n = len(chunk)
                    size = next((b for b in buckets if b >= n), n)
                    if size > n:
                        pad = chunk.new_zeros((size - n, *chunk.shape[1:]))
                        chunk = torch.cat([chunk, pad])
                    outs.append(compiled(chunk.contiguous(memory_format=fmt))[:n])
            return torch.cat(outs)

    @torch.inference_mode()
    def translate(hybrids: np.ndarray) -> np.ndarray:
        x = to_net(torch.from_numpy(np.ascontiguousarray(hybrids, dtype=np.float32)))
        x = x.to(device).contiguous(memory_format=fmt)
        # no context at all without a dtype: an outer autocast (Trainer precision) stays on
        ctx = (
            torch.autocast(device.type, dtype=autocast_dtype)
            if autocast_dtype is not None
            else contextlib.nullcontext()
        )
        with ctx:
            y = forward(x)
        return from_net(y.float()).cpu().numpy()

    return translate
