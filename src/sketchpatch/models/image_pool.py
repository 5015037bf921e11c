"""History buffer of generated images for the CycleGAN discriminators (Shrivastava et al. 2017).

The discriminators see a mix of the newest fakes and fakes from earlier steps, which damps the
oscillation between generator and discriminator. Same rule as CycleGAN: until the pool holds
``pool_size`` images every new image is stored and returned; afterwards each image is, with
probability 1/2, returned as is, or swapped with a random stored one (which is returned while
the new image takes its place).
"""

from __future__ import annotations

from typing import Any

import torch


class ImagePool:
    """Buffer of up to ``pool_size`` generated images; ``pool_size = 0`` passes batches through.

    Args:
        pool_size: images kept (CycleGAN: 50).
        seed: seed of the pool's own random generator (used when ``generator`` is None).
        generator: a CPU ``torch.Generator`` for the draws; overrides ``seed``.

    Stored images are detached copies on the device of the batch they came from.
    """

    def __init__(
        self, pool_size: int = 50, seed: int = 0, generator: torch.Generator | None = None
    ) -> None:
        if pool_size < 0:
            raise ValueError(f"pool_size must be >= 0, not {pool_size}")
        self.pool_size = pool_size
        self.generator = generator if generator is not None else torch.Generator()
        if generator is None:
            self.generator.manual_seed(seed)
        self.images: list[torch.Tensor] = []

    def __len__(self) -> int:
        return len(self.images)

    def query(self, images: torch.Tensor) -> torch.Tensor:
        """Mix a batch with the history.

        Args:
            images: ``(N, C, H, W)`` generated images (any range; gradients are cut).

        Returns:
            ``(N, C, H, W)`` detached images: new ones and, once the pool is full, about
            half of them replaced by earlier ones.
        """
        images = images.detach()
        if self.pool_size == 0:
            return images
        out = []
        for image in images:
            image = image.unsqueeze(0)
            if len(self.images) < self.pool_size:
                self.images.append(image.clone())
                out.append(image)
                continue
            swap = torch.rand((), generator=self.generator).item() < 0.5
            if swap:
                index = int(torch.randint(self.pool_size, (), generator=self.generator))
                old = self.images[index].to(image.device)
                self.images[index] = image.clone()
                out.append(old)
            else:
                out.append(image)
        return torch.cat(out, dim=0)

    # -- checkpointing ----------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Stored images (CPU, ``(M, C, H, W)``) and generator state; tensors only."""
        stored = torch.cat([im.cpu() for im in self.images]) if self.images else torch.zeros((0,))
        return {"images": stored, "rng": self.generator.get_state()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`state_dict` wrote (images move to their batch's device later)."""
        stored = state["images"]
        self.images = [im.unsqueeze(0) for im in stored] if stored.ndim == 4 else []
        self.images = self.images[: self.pool_size]
        self.generator.set_state(state["rng"])
