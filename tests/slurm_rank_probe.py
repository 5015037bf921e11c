"""One SLURM task of a fake ``srun`` (the test sets the SLURM variables): a stub model trained
for a few epochs under ``trainer=slurm`` on the CPU (DDP over gloo), through the project's
DataModule and trainer factory. Writes what this rank saw as JSON:
``{"rank", "world_size", "environment", "sampler", "epochs": {epoch: [[index, draw_seed], ...]}}``.

Usage: ``python slurm_rank_probe.py OUT_DIR N_ITEMS``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import lightning as L
import torch
from torch.utils.data import Dataset

from helpers import compose_cfg
from sketchpatch.data.datamodule import PairedPatchDataModule
from sketchpatch.training.trainer import build_trainer


class SamplerItems(Dataset):
    """Returns the sampler's ``(index, draw_seed)`` item itself as an int64 tensor."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, item: tuple[int, int]) -> torch.Tensor:
        return torch.tensor(item, dtype=torch.int64)


class Recorder(L.LightningModule):
    def __init__(self) -> None:
        super().__init__()
        self.w = torch.nn.Parameter(torch.zeros(1))
        self.seen: dict[int, list[list[int]]] = {}

    def training_step(self, batch: torch.Tensor, batch_idx: int) -> torch.Tensor:
        self.seen.setdefault(self.current_epoch, []).extend(batch.tolist())
        return (self.w**2).sum()

    def configure_optimizers(self) -> torch.optim.Optimizer:
        return torch.optim.SGD(self.parameters(), lr=0.1)


def main(out_dir: Path, n: int) -> None:
    torch.set_num_threads(1)
    cfg = compose_cfg(
        "train",
        [
            "trainer=slurm",
            "trainer.accelerator=cpu",
            "trainer.max_epochs=2",
            "trainer.precision=32-true",
            "trainer.enable_progress_bar=false",
            "trainer.enable_model_summary=false",
            "~callbacks",
            "~logger",
        ],
        out_dir / "run",
        out_dir / "cache",
    )
    datamodule = PairedPatchDataModule("unused.npy", batch_size=4, num_workers=0, seed=7)
    datamodule.dataset = SamplerItems(n)  # setup() keeps a dataset that is already there
    trainer = build_trainer(cfg, output_dir=str(out_dir / "run"))
    model = Recorder()
    trainer.fit(model, datamodule=datamodule)
    record = {
        "rank": trainer.global_rank,
        "local_rank": trainer.local_rank,
        "node_rank": trainer.node_rank,
        "world_size": trainer.world_size,
        "environment": type(trainer.strategy.cluster_environment).__name__,
        "sampler": type(trainer.train_dataloader.sampler).__name__,
        "epochs": {str(k): v for k, v in model.seen.items()},
    }
    (out_dir / f"rank{trainer.global_rank}.json").write_text(json.dumps(record))


if __name__ == "__main__":
    main(Path(sys.argv[1]), int(sys.argv[2]))
