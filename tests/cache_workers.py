"""Worker functions for the concurrent-cache tests, in a module of their own so that spawned
processes import only numpy and the mining code (not the test module's imports)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sketchpatch.data.mining import MiningConfig
from sketchpatch.runtime.files import save_npy
from sketchpatch.stages.mining import mine_cached

MINING = MiningConfig(rotation_step=90.0, stride=24)
SHAPE = (64, 1024)


def mine_at_once(images: list[np.ndarray], cache_dir: Path, barrier: Any) -> str:
    """Wait until every process is ready, then look up / mine the same cached stage."""
    barrier.wait()
    return str(mine_cached([images], MINING, cache_dir, tag="pairs-concurrent"))


def write_many(path: Path, value: int, barrier: Any, times: int = 20) -> None:
    """Rewrite ``path`` with an array of ``value`` over and over."""
    barrier.wait()
    for _ in range(times):
        save_npy(np.full(SHAPE, value, np.uint8), path)


def read_until(path: Path, barrier: Any, done: Any) -> int:
    """Load ``path`` until ``done`` is set; fail on any incomplete or mixed array."""
    barrier.wait()
    reads = 0
    while not done.is_set() or reads == 0:
        array = np.load(path)  # a partial file raises here or has mixed values
        if array.shape != SHAPE or len(np.unique(array)) != 1:
            raise AssertionError(f"read a partial file: {array.shape}, {np.unique(array)}")
        reads += 1
    return reads
