"""The demo generator's single-channel 7x7 convolutions alone: NCHW against channels-last.

    .venv/bin/python -m experiments.speed.demo_step.single_channel

Forward, and forward + backward, of the output layer (16 -> 1 channels) and the input layer
(1 -> 16) on a demo batch (32 patches, 64 px, reflection-padded to 70 px), in NCHW and in
channels-last; prints milliseconds per call (mean of 10 after 2 untimed).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import torch
import torch.nn.functional as F

BATCH, SIDE, KERNEL = 32, 64, 7


def ms_per_call(fn: Callable[[], None], calls: int = 10) -> float:
    """Mean milliseconds of ``fn()`` over ``calls`` calls after two untimed ones."""
    fn()
    fn()
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls * 1e3


def layer_times(c_in: int, c_out: int) -> dict[str, float]:
    """ms of one ``c_in -> c_out`` 7x7 convolution: forward, and forward + backward per layout."""
    torch.manual_seed(0)
    pad = SIDE + KERNEL - 1
    x = torch.randn(BATCH, c_in, pad, pad)
    w = torch.randn(c_out, c_in, KERNEL, KERNEL, requires_grad=True)
    grad = torch.randn(BATCH, c_out, SIDE, SIDE)
    out: dict[str, float] = {}
    for name, fmt in (("nchw", torch.contiguous_format), ("channels_last", torch.channels_last)):
        xf = x.contiguous(memory_format=fmt).requires_grad_(c_in > 1)  # the input layer's
        wf = w.detach().contiguous(memory_format=fmt).requires_grad_(True)  # x needs no grad
        gf = grad.contiguous(memory_format=fmt)

        def forward(xf=xf, wf=wf) -> None:
            with torch.no_grad():
                F.conv2d(xf, wf)

        def forward_backward(xf=xf, wf=wf, gf=gf) -> None:
            F.conv2d(xf, wf).backward(gf)

        out[f"{name}_forward"] = ms_per_call(forward)
        out[f"{name}_forward_backward"] = ms_per_call(forward_backward)
    return out


def main() -> None:
    for label, c_in, c_out in (("output 16 -> 1", 16, 1), ("input 1 -> 16", 1, 16)):
        t = layer_times(c_in, c_out)
        print(
            f"{label}: forward NCHW {t['nchw_forward']:.1f} ms, channels-last "
            f"{t['channels_last_forward']:.1f} ms; forward + backward NCHW "
            f"{t['nchw_forward_backward']:.1f} ms, channels-last "
            f"{t['channels_last_forward_backward']:.1f} ms"
        )


if __name__ == "__main__":
    main()
