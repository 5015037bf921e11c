"""Thin ``torch`` datasets over mined ``uint8`` patch stacks, and a seeded sampler.

Randomness: the :class:`SeededSampler` runs in the main process and hands every index
together with its own draw seed (from the run seed, the epoch and the position), so samples
are deterministic for a seed, independent of the number of workers, and new every epoch.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import torch
from torch.utils.data import Dataset, DistributedSampler

from sketchpatch.data.hybrid import (
    apply_flip,
    extents_mask,
    make_hybrid,
    random_flip,
    ringed_extents,
    sample_extents,
    spill_extents,
)


class SeededSampler(DistributedSampler):
    """Yields ``(index, draw_seed)`` over a permutation of ``range(n)`` that changes per epoch.

    Lightning calls :meth:`set_epoch` at every epoch start (as for ``DistributedSampler``).
    Under DDP, rank ``r`` of ``num_replicas`` takes items ``r, r + num_replicas, ...`` of the
    same permutation, which with each item's draw seed depends only on ``seed`` and the epoch,
    never on the number of ranks; the last ``n % num_replicas`` items of an epoch are left out
    so that the ranks stay disjoint and equally long. Being a ``DistributedSampler`` tells
    Lightning that the loader is sharded already (it wraps nothing around it).
    """

    def __init__(
        self, n: int, seed: int = 0, shuffle: bool = True, num_replicas: int = 1, rank: int = 0
    ) -> None:
        super().__init__(
            range(n), num_replicas=num_replicas, rank=rank, shuffle=shuffle, seed=seed
        )
        self.n = n

    def __len__(self) -> int:
        return self.n // self.num_replicas

    def __iter__(self) -> Iterator[tuple[int, int]]:
        rng = np.random.default_rng([self.seed, self.epoch])
        order = rng.permutation(self.n) if self.shuffle else np.arange(self.n)
        seeds = rng.integers(0, 2**62, size=self.n)
        mine = slice(self.rank, len(self) * self.num_replicas, self.num_replicas)
        return iter(zip(order[mine].tolist(), seeds[mine].tolist(), strict=True))


def _key(item: int | tuple[int, int]) -> tuple[int, int]:
    return item if isinstance(item, tuple) else (int(item), int(item))


class HybridPatchDataset(Dataset):
    """Training samples of the ST network from paired patches, hybrids made on the fly.

    Args:
        patches: ``(N, 2, C, p, p)`` uint8 (styled, plain), ink = 255 (may be a memmap).
        rule: hybrid rule, see :mod:`sketchpatch.data.hybrid`.
        delta: paper rule parameter.
        flip: joint random flips of styled, plain and real.
        spill: share of the hybrids with a styled border whose borders are moved to where a
            stroke's decoration spills past the strip edge (:func:`~sketchpatch.data.hybrid.
            spill_extents`); 0 (default): the rule's extents as drawn.
        context: px of ring around the window in each patch (``p`` = the patches' side - 2
            ``context``): extents are drawn for the window, a styled side styles its ring
            too (:func:`~sketchpatch.data.hybrid.ringed_extents`); the model computes its
            losses on the window only. 0 (default): the patch is the window.

    Each item (indexed by ``(index, draw_seed)`` from :class:`SeededSampler`, or a plain int)
    is a dict of uint8 tensors ``(C, p, p)``, ink = 255: ``hybrid``, ``styled``, ``plain``,
    ``real`` (another styled patch, drawn at random, for the discriminator) and ``mask``
    ``(1, p, p)`` with 1 where the hybrid is styled.
    """

    def __init__(
        self,
        patches: np.ndarray,
        rule: str = "reference",
        delta: int = 8,
        flip: bool = True,
        spill: float = 0.0,
        context: int = 0,
    ) -> None:
        if patches.ndim != 5 or patches.shape[1] != 2:
            raise ValueError(f"expected (N, 2, C, p, p) paired patches, got {patches.shape}")
        if not 0.0 <= spill <= 1.0:
            raise ValueError(f"spill must be a share in [0, 1], got {spill}")
        self.patches, self.rule, self.delta, self.flip = patches, rule, delta, flip
        self.spill = float(spill)
        self.context = int(context)
        self.patch_size = patches.shape[-1]
        self.window = self.patch_size - 2 * self.context
        if self.context < 0 or self.window < 16:
            raise ValueError(f"context {context} leaves no window in {self.patch_size} px patches")

    def __len__(self) -> int:
        return len(self.patches)

    def __getitem__(self, item: int | tuple[int, int]) -> dict[str, torch.Tensor]:
        index, draw_seed = _key(item)
        rng = np.random.default_rng(draw_seed)
        styled, plain = np.array(self.patches[index])
        real = np.array(self.patches[int(rng.integers(len(self.patches))), 0])
        extents = sample_extents(rng, self.window, self.rule, self.delta)
        if self.spill > 0 and any(extents) and rng.random() < self.spill:
            core = (slice(None), *[slice(self.context, self.context + self.window)] * 2)
            extents = spill_extents(rng, styled[core], plain[core], extents)
        mask = extents_mask(ringed_extents(extents, self.context), self.patch_size)
        hybrid = make_hybrid(styled, plain, mask)
        flip = random_flip(rng) if self.flip else "none"
        out = {
            "hybrid": hybrid,
            "styled": styled,
            "plain": plain,
            "real": real,
            "mask": mask[None].astype(np.uint8),
        }
        return {
            k: torch.from_numpy(np.ascontiguousarray(apply_flip(v, flip))) for k, v in out.items()
        }


class UnpairedPatchDataset(Dataset):
    """Unaligned samples for the patch CycleGAN: ``real_a`` (styled) and ``real_b`` (plain).

    Args:
        patches_a: ``(N_a, 1, C, p, p)`` uint8 styled patches.
        patches_b: ``(N_b, 1, C, p, p)`` uint8 plain patches.
        flip: random flips of each patch independently.

    Length is ``max(N_a, N_b)``; item ``i`` gives A patch ``i mod N_a`` and a random B patch.
    """

    def __init__(self, patches_a: np.ndarray, patches_b: np.ndarray, flip: bool = True) -> None:
        self.a, self.b, self.flip = patches_a, patches_b, flip

    def __len__(self) -> int:
        return max(len(self.a), len(self.b))

    def __getitem__(self, item: int | tuple[int, int]) -> dict[str, torch.Tensor]:
        index, draw_seed = _key(item)
        rng = np.random.default_rng(draw_seed)
        a = np.array(self.a[index % len(self.a), 0])
        b = np.array(self.b[int(rng.integers(len(self.b))), 0])
        if self.flip:
            a, b = apply_flip(a, random_flip(rng)), apply_flip(b, random_flip(rng))
        return {
            "real_a": torch.from_numpy(np.ascontiguousarray(a)),
            "real_b": torch.from_numpy(np.ascontiguousarray(b)),
        }
