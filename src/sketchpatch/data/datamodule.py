"""LightningDataModules: mined patch stacks (rotation augmentation, cached) -> training batches.

* :class:`PairedPatchDataModule` feeds the ST GAN with on-the-fly hybrids.
* :class:`UnpairedPatchDataModule` feeds the patch CycleGAN with unaligned styled/plain patches.
"""

from __future__ import annotations

import logging
import os
from typing import Any

import lightning as L
from torch.utils.data import DataLoader

from sketchpatch.data.datasets import HybridPatchDataset, SeededSampler, UnpairedPatchDataset
from sketchpatch.data.mining import MiningConfig, load_patches

logger = logging.getLogger(__name__)


def auto_workers(requested: int | str) -> int:
    """``"auto"`` -> loader workers sized to the cores (0 on <= 2 cores, where the data path
    is cheap next to the model and a worker would only steal a core); ints pass through."""
    if requested != "auto":
        return int(requested)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return 0 if (cores or 1) <= 2 else min(8, (cores or 1) // 2)


class _PatchDataModule(L.LightningDataModule):
    def __init__(
        self,
        batch_size: int = 64,
        num_workers: int | str = "auto",
        seed: int = 0,
        drop_last: bool = True,
    ) -> None:
        super().__init__()
        self.batch_size, self.seed, self.drop_last = batch_size, seed, drop_last
        self.num_workers = auto_workers(num_workers)
        self.dataset: Any = None

    def _loader(self) -> DataLoader:
        assert self.dataset is not None, "call setup('fit') first"
        # one shard of the seeded permutation per DDP rank (1 of 1 without a trainer)
        world = self.trainer.world_size if self.trainer is not None else 1
        rank = self.trainer.global_rank if self.trainer is not None else 0
        sampler = SeededSampler(len(self.dataset), self.seed, num_replicas=world, rank=rank)
        if len(sampler) < self.batch_size and self.drop_last:
            raise ValueError(
                f"only {len(sampler)} patches per rank ({len(self.dataset)} on {world} ranks)"
                f" for batch size {self.batch_size}"
            )
        return DataLoader(
            self.dataset,
            batch_size=self.batch_size,
            sampler=sampler,
            num_workers=self.num_workers,
            drop_last=self.drop_last,
            persistent_workers=self.num_workers > 0,
            pin_memory=False,
        )

    def train_dataloader(self) -> DataLoader:
        return self._loader()


class PairedPatchDataModule(_PatchDataModule):
    """Hybrid training batches from a paired patch stack.

    Args:
        patches_path: ``.npy`` of ``(N, 2, C, p, p)`` uint8 (styled, plain), ink = 255, as
            written by :func:`sketchpatch.stages.mining.mine_cached` or by the pairing stage.
        hybrid_rule, delta, flip, spill, context: see :class:`HybridPatchDataset`.
        batch_size, num_workers, seed: loader settings.
    """

    def __init__(
        self,
        patches_path: str,
        hybrid_rule: str = "reference",
        delta: int = 8,
        flip: bool = True,
        spill: float = 0.0,
        context: int = 0,
        **kwargs: Any,
    ) -> None:
        super().__init__(**kwargs)
        self.patches_path = patches_path
        self.hybrid_rule, self.delta, self.flip, self.spill = hybrid_rule, delta, flip, spill
        self.context = context

    def setup(self, stage: str | None = None) -> None:
        if self.dataset is None:
            patches = load_patches(self.patches_path)
            self.dataset = HybridPatchDataset(
                patches, self.hybrid_rule, self.delta, self.flip, self.spill, self.context
            )
            logger.info(
                "training on %d paired patches (%s hybrids)", len(patches), self.hybrid_rule
            )


class UnpairedPatchDataModule(_PatchDataModule):
    """Unaligned batches ``{"real_a": styled, "real_b": plain}`` for the patch CycleGAN."""

    def __init__(
        self, styled_path: str, plain_path: str, flip: bool = True, **kwargs: Any
    ) -> None:
        super().__init__(**kwargs)
        self.styled_path, self.plain_path, self.flip = styled_path, plain_path, flip

    def setup(self, stage: str | None = None) -> None:
        if self.dataset is None:
            self.dataset = UnpairedPatchDataset(
                load_patches(self.styled_path), load_patches(self.plain_path), self.flip
            )


__all__ = [
    "MiningConfig",
    "PairedPatchDataModule",
    "UnpairedPatchDataModule",
    "auto_workers",
    "load_patches",
]
