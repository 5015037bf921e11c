"""How close to the machine's limit a workload runs: measured peaks, FLOP counts, fractions.

A benchmark's patches/s says how fast we are; this module says how fast the machine could be.

- :func:`measure_peak` times a large square GEMM (``"matmul"``) or a 3x3 convolution shaped
  like the generator's residual blocks (``"conv"``: 256 channels at 16x16 for ngf 64, batch 64)
  and reports the best GFLOP/s of several timed repeats after a warm-up: the *achievable* peak
  of this machine for that precision, not the datasheet's.
- :func:`model_flops` / :func:`count_flops` count FLOPs with
  :class:`torch.utils.flop_counter.FlopCounterMode`, which counts the matrix products and
  convolutions (forward and backward) at **2 FLOPs per multiply-add**; norms, activations and
  other elementwise work are not counted (they are a few percent of this generator's work).
- :func:`fraction_of_peak` divides the two.
- :func:`cpu_info` names the CPU, its ISA class (AMX / AVX-512 / AVX2 / other), threads and
  torch version, so a number can be read next to the machine it came from.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any, Literal

import torch
from torch.utils.flop_counter import FlopCounterMode

from sketchpatch.runtime.cpuinfo import cpu_flags as cpu_flag_set
from sketchpatch.runtime.cpuinfo import cpu_model, isa_class
from sketchpatch.runtime.precision import bf16_support

PeakKind = Literal["matmul", "conv"]

# measure_peak's default shapes. conv: the paper generator's residual-block convolution
# (ngf 64 -> 4 * ngf = 256 channels after two stride-2 convs of a 64 px patch -> 16x16),
# batch 64 like a training step; matmul: a square GEMM big enough to leave the caches.
CONV_SHAPE = {"batch": 64, "channels": 256, "spatial": 16, "kernel": 3}
MATMUL_SIZE = 2048
# the flags that decide bf16 / fp32 speed on x86, in the order bench reports them
BENCH_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_bf16")


# -- which machine ----------------------------------------------------------------------------
def all_cpu_flags() -> set[str]:
    """Every CPU feature flag of ``/proc/cpuinfo`` (empty where unreadable)."""
    return cpu_flag_set() or set()


def cpu_flags(wanted: tuple[str, ...] = BENCH_FLAGS) -> list[str]:
    """Which of the ``wanted`` instruction-set flags (bf16 speed depends on them) the CPU has."""
    have = all_cpu_flags()
    return [f for f in wanted if f in have]


def cpu_info() -> dict[str, Any]:
    """This CPU: ``model``, ``isa``, bench ``flags``, ``cpu_count``, ``cpus_usable``,
    ``threads`` (torch intra-op), ``torch`` version."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {
        "model": cpu_model(),
        "isa": isa_class(),
        "flags": cpu_flags(),
        "cpu_count": os.cpu_count(),
        "cpus_usable": usable,
        "threads": torch.get_num_threads(),
        "torch": torch.__version__,
    }


# -- counting FLOPs ---------------------------------------------------------------------------
def count_flops(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> int:
    """FLOPs of the matmuls and convolutions that ``fn(*args, **kwargs)`` runs (forward and
    backward alike), 2 FLOPs per multiply-add, counted by ``FlopCounterMode``."""
    counter = FlopCounterMode(display=False)
    with counter:
        fn(*args, **kwargs)
    return int(counter.get_total_flops())


def model_flops(module: torch.nn.Module, example_input: torch.Tensor) -> int:
    """Forward FLOPs of ``module`` on ``example_input`` (2 per multiply-add; no gradients).

    FLOPs scale with the batch: divide by ``example_input.shape[0]`` for a per-sample count.
    """
    with torch.no_grad():
        return count_flops(module, example_input)


def forward_backward_flops(
    module: torch.nn.Module,
    example_input: torch.Tensor,
    loss: Callable[[torch.Tensor], torch.Tensor] | None = None,
) -> int:
    """FLOPs of one forward and backward pass of ``module``, counted directly.

    The backward computes the gradient of ``loss(output)`` (default: the output's mean)
    with respect to the parameters, not the input: about 2x the forward for the parameters
    of every layer but the first, which needs no input gradient (so slightly under 3x in all).
    Gradients are left in ``.grad``; a training step with several networks is counted the
    same way with :func:`count_flops` around the whole step.
    """
    loss = loss or (lambda out: out.float().mean())

    def step() -> None:
        loss(module(example_input)).backward()

    return count_flops(step)


def fraction_of_peak(achieved_gflops: float | None, peak_gflops: float | None) -> float | None:
    """``achieved / peak`` (0.25 = a quarter of the peak), or None where either is unknown."""
    if achieved_gflops is None or peak_gflops is None or peak_gflops <= 0:
        return None
    return achieved_gflops / peak_gflops


def gflops(flops: float, seconds: float) -> float:
    """GFLOP/s of ``flops`` done in ``seconds``."""
    return flops / seconds / 1e9


# -- measuring the peak -----------------------------------------------------------------------
def _peak_workload(
    kind: PeakKind, dtype: torch.dtype, device: torch.device, size: int | None, batch: int | None
) -> tuple[Callable[[], Any], int, dict[str, Any]]:
    """The timed callable, its FLOPs per call (formula) and the shape it works on."""
    if kind == "matmul":
        n = size or MATMUL_SIZE
        a = torch.randn(n, n, device=device).to(dtype)
        b = torch.randn(n, n, device=device).to(dtype)
        return (lambda: torch.mm(a, b)), 2 * n**3, {"m": n, "n": n, "k": n}
    if kind == "conv":
        c, hw, k = CONV_SHAPE["channels"], size or CONV_SHAPE["spatial"], CONV_SHAPE["kernel"]
        nb = batch or CONV_SHAPE["batch"]
        # bf16: channels-last, the layout oneDNN's (and cuDNN's) fast bf16 kernels want
        fmt = torch.channels_last if dtype == torch.bfloat16 else torch.contiguous_format
        conv = torch.nn.Conv2d(c, c, k, padding=k // 2, bias=False).to(device, dtype)
        conv = conv.to(memory_format=fmt)
        x = torch.randn(nb, c, hw, hw, device=device).to(dtype).contiguous(memory_format=fmt)
        flops = 2 * nb * c * hw * hw * c * k * k  # per output element: C_in * k * k MACs
        shape = {"batch": nb, "channels": c, "spatial": hw, "kernel": k}
        shape["channels_last"] = fmt == torch.channels_last
        return (lambda: conv(x)), flops, shape
    raise ValueError(f"kind={kind!r}: expected 'matmul' or 'conv'")


def measure_peak(
    kind: PeakKind,
    dtype: torch.dtype = torch.float32,
    threads: int | None = None,
    seconds: float = 3.0,
    repeats: int = 5,
    device: str | torch.device = "cpu",
    size: int | None = None,
    batch: int | None = None,
) -> dict[str, Any]:
    """This machine's achievable GFLOP/s for ``kind`` in ``dtype``: best of timed repeats.

    Args:
        kind: ``"matmul"`` (square GEMM of side ``size``, default 2048) or ``"conv"`` (3x3,
            256 -> 256 channels at ``size`` x ``size``, default 16, ``batch`` default 64;
            channels-last for bf16).
        dtype: ``torch.float32`` or ``torch.bfloat16``. bf16 is measured only where it is
            native (:func:`sketchpatch.runtime.precision.bf16_support`); elsewhere ``gflops`` is
            None and ``reason`` says why.
        threads: torch intra-op threads for the measurement (restored afterwards; CPU only).
        seconds: total timed time, split over ``repeats``; each repeat runs whole calls
            until its share is spent (at least one call).
        repeats: timed repeats after a warm-up of two calls; the fastest repeat counts.
        device: ``"cpu"`` or ``"cuda[:i]"`` (synchronised around every repeat).
        size, batch: smaller shapes for tests (see ``kind``).

    Returns:
        ``{"kind", "dtype", "device", "threads", "shape", "flops_per_call", "gflops"
        (best repeat, or None), "gflops_repeats" (every repeat), "gflops_cpu",
        "gflops_cpu_repeats", "calls", "reason"}``. ``gflops_cpu`` (CPU only) divides the
        FLOPs by the CPU time the process received per thread instead of the wall time: on a
        machine shared with other jobs it estimates what ``gflops`` would be if it were idle
        (OpenMP spin-waits count as CPU time, so it errs low). Where the two differ much, the
        machine was busy and ``gflops`` understates the peak.
    """
    device = torch.device(device)
    result: dict[str, Any] = {
        "kind": kind,
        "dtype": str(dtype).removeprefix("torch."),
        "device": str(device),
        "threads": None,
        "shape": None,
        "flops_per_call": None,
        "gflops": None,
        "gflops_repeats": [],
        "gflops_cpu": None,
        "gflops_cpu_repeats": [],
        "calls": 0,
        "reason": None,
    }
    if dtype == torch.bfloat16:
        support = bf16_support(device)
        if not support.fast:
            result["reason"] = f"bf16 not native: {support.reason}"
            return result
    elif dtype != torch.float32:
        raise ValueError(f"dtype={dtype}: expected torch.float32 or torch.bfloat16")
    old_threads = torch.get_num_threads()
    if threads and device.type == "cpu":
        torch.set_num_threads(threads)
    result["threads"] = torch.get_num_threads()
    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)
    try:
        with torch.inference_mode():
            fn, flops, shape = _peak_workload(kind, dtype, device, size, batch)
            result["shape"], result["flops_per_call"] = shape, flops
            for _ in range(2):  # warm-up: kernel selection, caches, lazy allocations
                fn()
            sync()
            budget = seconds / repeats
            for _ in range(repeats):
                calls, start, cpu_start = 0, time.perf_counter(), time.process_time()
                while True:
                    fn()
                    calls += 1
                    sync()  # every call, so that the clock sees finished work only
                    elapsed = time.perf_counter() - start
                    if elapsed >= budget:
                        break
                cpu = time.process_time() - cpu_start
                result["gflops_repeats"].append(gflops(calls * flops, elapsed))
                if device.type == "cpu" and cpu > 0:
                    # the rate per CPU-second received, times the threads: the wall rate an
                    # otherwise idle machine would give (spin-waits count as CPU: a lower bound)
                    core_seconds = cpu / result["threads"]
                    result["gflops_cpu_repeats"].append(gflops(calls * flops, core_seconds))
                result["calls"] += calls
    finally:
        torch.set_num_threads(old_threads)
    result["gflops"] = max(result["gflops_repeats"])
    result["gflops_cpu"] = max(result["gflops_cpu_repeats"], default=None)
    return result


def measure_peaks(
    threads: int | None = None,
    seconds: float = 3.0,
    device: str | torch.device = "cpu",
    matmul_size: int | None = None,
    conv_size: int | None = None,
    conv_batch: int | None = None,
) -> dict[str, dict[str, Any]]:
    """:func:`measure_peak` for matmul and conv in fp32 and bf16 (bf16: None where slow).

    ``matmul_size``, ``conv_size``, ``conv_batch``: smaller shapes (tests, ``--quick``).

    Returns:
        ``{"matmul_fp32": ..., "conv_fp32": ..., "matmul_bf16": ..., "conv_bf16": ...}``.
    """
    out = {}
    for dtype, name in ((torch.float32, "fp32"), (torch.bfloat16, "bf16")):
        for kind in ("matmul", "conv"):
            sizes = {"size": matmul_size} if kind == "matmul" else {"size": conv_size}
            if kind == "conv":
                sizes["batch"] = conv_batch
            out[f"{kind}_{name}"] = measure_peak(
                kind, dtype, threads=threads, seconds=seconds, device=device, **sizes
            )
    return out
