"""One stylization method object for every method (ST quilting and the baselines).

A method is a pure function ``(sketch (C, H, W) float32 ink, device) -> StylizeResult``
(:mod:`sketchpatch.app.methods` builds them); :class:`StylizeMethod` runs it per sketch
(:meth:`StylizeMethod.predict`), either in a plain loop (ST: no Lightning, short start-up) or
inside ``Trainer.predict`` through :func:`lightning_module` (the baselines: the Trainer picks
the device and the precision), and :class:`sketchpatch.inference.writer.StylizedWriter`
writes every method in one format.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from sketchpatch.inference.sketch import StylizeResult

if TYPE_CHECKING:  # Lightning is imported only where a Trainer runs, torch where a method needs it
    import lightning as L
    import torch
    from torch import nn

ApplyFn = Callable[[np.ndarray, "torch.device | str"], StylizeResult]


class StylizeMethod:
    """A stylization function run once per sketch, and what a run records about it.

    Args:
        name: the method's name (recorded in the manifest).
        apply: ``(sketch (C, H, W) float32 ink, device) -> StylizeResult``.
        channels: channels the method expects.
        networks: modules ``apply`` uses (moved to the device by the Trainer).
        style_info: ``{"kind", "pattern"}``; procedural styles give a ground truth.
        manifest: what the run's ``manifest.json`` records besides its items (style, method,
            checkpoint, settings).
        expected_by: who expects ``channels``, for the channel-mismatch error.
        cropped: whether ``apply`` crops its output (then no ground truth is written).
        inference_mode: run under ``torch.inference_mode`` (False for methods that need
            autograd, e.g. NST optimising pixels).
        trainer: run through ``Trainer.predict`` (False: a plain loop in this process, with
            ``apply`` placing its own networks on the device).
        needs_torch: ``apply`` runs torch (False: an ONNX Runtime ST translator; the plain
            loop then sets no torch context and passes the device as a string).
    """

    def __init__(
        self,
        name: str,
        apply: ApplyFn,
        channels: int = 1,
        networks: Mapping[str, nn.Module] | None = None,
        style_info: Mapping[str, Any] | None = None,
        manifest: Mapping[str, Any] | None = None,
        expected_by: str | None = None,
        cropped: bool = False,
        inference_mode: bool = True,
        trainer: bool = True,
        needs_torch: bool = True,
    ) -> None:
        self.name, self.stylize_fn, self.channels = name, apply, channels
        self.networks = dict(networks or {})
        self.style_info = dict(style_info or {})
        self.manifest = dict(manifest or {"method": name})
        self.expected_by = expected_by or f"method {name}"
        self.cropped, self.inference_mode, self.trainer = cropped, inference_mode, trainer
        self.needs_torch = needs_torch

    def predict(
        self, batch: list[dict[str, Any]], device: torch.device | str
    ) -> list[dict[str, Any]]:
        """Stylize every item ``{"stem", "path", "ink" (C, H, W)}`` (or pass its ``error`` on).

        Returns:
            One ``{"result": StylizeResult, "cropped": bool}`` or ``{"error": message}`` per
            item; a failing item never stops the others.
        """
        outputs: list[dict[str, Any]] = []
        for item in batch:
            if "error" in item:
                outputs.append({"error": item["error"]})
                continue
            ink = item["ink"]
            if ink.shape[0] != self.channels:
                outputs.append(
                    {
                        "error": f"{item['path']}: has {ink.shape[0]} channel(s), "
                        f"{self.expected_by} expects {self.channels}"
                    }
                )
                continue
            outputs.append({"result": self.stylize_fn(ink, device), "cropped": self.cropped})
        return outputs


@functools.cache
def _module_class() -> type[L.LightningModule]:
    """The LightningModule class (built on first use: importing Lightning takes seconds)."""
    import lightning as L
    from torch import nn

    class StylizeModule(L.LightningModule):
        """Inference-only module running a :class:`StylizeMethod` per sketch."""

        def __init__(self, method: StylizeMethod) -> None:
            super().__init__()
            self.method = method
            self.networks = nn.ModuleDict(method.networks)
            self.style_info = method.style_info

        def predict_step(
            self, batch: list[dict[str, Any]], batch_idx: int
        ) -> list[dict[str, Any]]:
            return self.method.predict(batch, self.device)

    return StylizeModule


def lightning_module(method: StylizeMethod) -> L.LightningModule:
    """``method`` as a LightningModule for ``Trainer.predict`` (its networks registered, so the
    Trainer moves them to the device)."""
    return _module_class()(method)
