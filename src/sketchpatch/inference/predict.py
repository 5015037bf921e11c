"""One predict LightningModule for every stylization method (ST quilting and the baselines).

A method is a pure function ``(sketch (C, H, W) float32 ink, device) -> StylizeResult``
(:mod:`sketchpatch.inference.methods` builds them); :class:`StylizeModule` runs it per sketch
inside ``Trainer.predict``, which picks the device and the precision, and
:class:`sketchpatch.inference.writer.StylizedWriter` writes every method in one format.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import lightning as L
import numpy as np
import torch
from torch import nn

from sketchpatch.inference.sketch import StylizeResult

ApplyFn = Callable[[np.ndarray, torch.device], StylizeResult]


class StylizeModule(L.LightningModule):
    """Inference-only module running one stylization function per sketch.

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
    ) -> None:
        super().__init__()
        # not "apply": that is nn.Module.apply (recursive init), which Lightning may call
        self.name, self.stylize_fn, self.channels = name, apply, channels
        self.networks = nn.ModuleDict(dict(networks or {}))
        self.style_info = dict(style_info or {})
        self.manifest = dict(manifest or {"method": name})
        self.expected_by = expected_by or f"method {name}"
        self.cropped, self.inference_mode = cropped, inference_mode

    def predict_step(self, batch: list[dict[str, Any]], batch_idx: int) -> list[dict[str, Any]]:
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
            outputs.append({"result": self.stylize_fn(ink, self.device), "cropped": self.cropped})
        return outputs
