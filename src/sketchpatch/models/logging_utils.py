"""TensorBoard image logging shared by the training modules."""

from __future__ import annotations

import lightning as L
import torch

from sketchpatch.imaging.ink import from_net
from sketchpatch.imaging.viz import make_grid


def log_image_rows(
    module: L.LightningModule, tag: str, rows: list[torch.Tensor], max_items: int = 8
) -> None:
    """Log a grid whose columns are ``rows`` (each ``(N, C, p, p)`` in [-1, 1], ink = +1).

    Column ``j`` of the picture is ``rows[j]``; each line is one sample; shown black on white.
    Does nothing unless the logger is TensorBoard.
    """
    logger = module.logger
    experiment = getattr(logger, "experiment", None)
    if experiment is None or not hasattr(experiment, "add_image"):
        return
    n = min(max_items, rows[0].shape[0])
    channels = max(r.shape[1] for r in rows)
    cols = [from_net(r[:n].detach().float().cpu()).expand(-1, channels, -1, -1) for r in rows]
    tiles = torch.stack(cols, dim=1).reshape(n * len(rows), channels, *rows[0].shape[-2:])
    grid = 1.0 - make_grid(tiles, nrow=len(rows), pad_value=0.0)  # paper view; lines grey
    experiment.add_image(tag, grid, module.global_step)
