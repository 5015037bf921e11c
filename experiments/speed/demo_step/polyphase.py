"""The demo generator's single-channel 7x7 convolutions as polyphase convolutions.

    .venv/bin/python -m experiments.speed.demo_step.polyphase

A stride-1 convolution with a ``k x k`` kernel equals, exactly, a convolution of the input's
``s x s`` pixel-unshuffled phases (``C * s * s`` channels at ``1/s`` the size) with a
``ceil((k + s - 1) / s)``-wide kernel rearranged from the original, followed by a pixel
shuffle of its ``O * s * s`` output phases. For the output layer (16 -> 1) and the input layer
(1 -> 16) this trades the single channel that oneDNN's kernels cannot vectorise over for
16-256 channels. Prints forward and forward + backward milliseconds per demo batch (32
patches, 64 px, reflection-padded to 70 px) for s = 1 (the layer as it is), 2, 4 and 8, in
NCHW and channels-last, and the largest relative difference from ``F.conv2d``.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from experiments.speed.demo_step.single_channel import BATCH, KERNEL, SIDE, ms_per_call


def phase_selector(s: int, k: int) -> torch.Tensor:
    """``(s, s, K', k)`` one-hot: ``[a, p, u, i] = 1`` where kernel tap ``i`` of output phase
    ``a`` reads input phase ``p`` at polyphase offset ``u`` (``i = s * u + p - a``)."""
    width = (k + s - 2) // s + 1
    sel = torch.zeros(s, s, width, k)
    for a in range(s):
        for p in range(s):
            for u in range(width):
                if 0 <= s * u + p - a < k:
                    sel[a, p, u, s * u + p - a] = 1.0
    return sel


def polyphase_conv(x: torch.Tensor, w: torch.Tensor, s: int) -> torch.Tensor:
    """``F.conv2d(x, w)`` (no padding, stride 1) computed on ``s x s`` phases; ``x`` is
    ``(N, C, H + k - 1, W + k - 1)`` with ``H`` and ``W`` multiples of ``s``."""
    out_c, in_c, k, _ = w.shape
    sel = phase_selector(s, k)
    width = sel.shape[2]
    wp = torch.einsum("apui,bqvj,ocij->oabcpquv", sel, sel, w)
    wp = wp.reshape(out_c * s * s, in_c * s * s, width, width)
    side = (x.shape[-1] - k + 1) // s + width - 1
    x = F.pad(x, (0, side * s - x.shape[-1], 0, side * s - x.shape[-2]))
    return F.pixel_shuffle(F.conv2d(F.pixel_unshuffle(x, s), wp), s)


def main() -> None:
    torch.manual_seed(0)
    pad = SIDE + KERNEL - 1
    for label, c_in, c_out in (("output 16 -> 1", 16, 1), ("input 1 -> 16", 1, 16)):
        x = torch.randn(BATCH, c_in, pad, pad)
        w = torch.randn(c_out, c_in, KERNEL, KERNEL)
        grad = torch.randn(BATCH, c_out, SIDE, SIDE)
        ref = F.conv2d(x, w)
        for s in (1, 2, 4, 8):
            err = (
                0.0
                if s == 1
                else float((polyphase_conv(x, w, s) - ref).abs().max() / ref.abs().max())
            )
            for layout, fmt in (
                ("NCHW", torch.contiguous_format),
                ("channels-last", torch.channels_last),
            ):
                xf = x.clone(memory_format=fmt).requires_grad_(c_in > 1)
                wf = w.clone().requires_grad_(True)

                def conv(xf=xf, wf=wf, s=s) -> torch.Tensor:
                    return F.conv2d(xf, wf) if s == 1 else polyphase_conv(xf, wf, s)

                def forward(conv=conv) -> None:
                    with torch.no_grad():
                        conv()

                def forward_backward(conv=conv, grad=grad) -> None:
                    conv().backward(grad)

                print(f"{label}, s = {s}, {layout}: forward {ms_per_call(forward):.1f} ms, "
                      f"forward + backward {ms_per_call(forward_backward):.1f} ms, "
                      f"max rel. error {err:.1e}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
