"""Mining stages: patch stacks from exemplars, cached under a key of content and settings.

Stacks are ``(N, K, C, p, p)`` uint8, ink = 255: ``K = 2`` for (styled, plain) pairs mined
with identical transforms, ``K = 1`` for one domain (paper Sec. 3.1).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from sketchpatch.data.mining import MiningConfig, load_patches, mine_exemplars
from sketchpatch.data.style_source import StyleSource
from sketchpatch.imaging.strokes import estimate_stroke_width
from sketchpatch.runtime.files import save_npy
from sketchpatch.stages.cache import content_key

logger = logging.getLogger(__name__)


def mining_key(exemplars: Sequence[Sequence[np.ndarray]], mining: MiningConfig) -> str:
    """The cache key of mining ``exemplars`` with ``mining``."""
    return content_key(exemplars, asdict(mining))


def mine_cached(
    exemplars: Sequence[Sequence[np.ndarray]],
    cfg: MiningConfig,
    cache_dir: str | Path,
    tag: str = "patches",
) -> Path:
    """Mine with an on-disk cache; returns the path of the ``(N, K, C, p, p)`` uint8 ``.npy``.

    The file name is ``<tag>-<key>.npy`` with ``key`` = :func:`mining_key`; a rerun with the
    same content and settings reuses it.
    """
    path = Path(cache_dir) / f"{tag}-{mining_key(exemplars, cfg)}.npy"
    if path.exists():
        logger.info("patch cache hit: %s (%.1f MB)", path, path.stat().st_size / 1e6)
        return path
    start = time.perf_counter()
    patches = mine_exemplars(exemplars, cfg)
    if len(patches) == 0:
        raise ValueError(
            "no patch passed the ink test: the exemplar's strokes are too thin or too sparse "
            f"for {cfg.patch_size} px patches with ink fraction in [{cfg.ink_min}, {cfg.ink_max}]"
        )
    save_npy(patches, path)
    logger.info(
        "mined %d patches of %d px from %d exemplar(s) in %.1f s -> %s (%.1f MB)",
        len(patches),
        cfg.patch_size,
        len(exemplars),
        time.perf_counter() - start,
        path,
        path.stat().st_size / 1e6,
    )
    return path


def mine_paired(exemplars: StyleSource, mining: MiningConfig, cache_dir: str | Path) -> Path:
    """Mine (styled, plain) patch pairs with identical transforms; cached."""
    assert exemplars.plain is not None
    pairs = list(zip(exemplars.styled, exemplars.plain, strict=True))
    return mine_cached(pairs, mining, cache_dir, tag=f"pairs-{exemplars.name}")


def mine_domain(
    images: Sequence[np.ndarray],
    mining: MiningConfig,
    cache_dir: Path,
    tag: str,
    force: bool = False,
) -> Path:
    """Mine one domain (``K = 1``) into ``<cache_dir>/<tag>-<key>.npy``; cached.

    Args:
        images: ``(C, H, W)`` ink images; each is its own crop box and ink test.
        mining: mining settings.
        cache_dir: cache folder.
        tag: file-name prefix.
        force: mine again even when the file exists.

    Returns:
        Path of the ``(N, 1, C, p, p)`` uint8 stack, ink = 255.
    """
    exemplars = [[im] for im in images]
    path = Path(cache_dir) / f"{tag}-{mining_key(exemplars, mining)}.npy"
    if path.exists() and not force:
        n = len(load_patches(path))
        logger.info("reusing %d %s patches from %s", n, tag, path)
        return path
    start = time.perf_counter()
    patches = mine_exemplars(exemplars, mining)
    if len(patches) == 0:
        raise ValueError(
            f"{tag}: no patch passed the ink test (ink fraction in [{mining.ink_min}, "
            f"{mining.ink_max}] of {mining.patch_size} px patches): strokes too thin or sparse"
        )
    save_npy(patches, path)
    logger.info(
        "mined %d %s patches from %d image(s) in %.1f s -> %s",
        len(patches),
        tag,
        len(images),
        time.perf_counter() - start,
        path,
    )
    return path


def plain_stroke_width(exemplars: StyleSource) -> float:
    """Median stroke width (px) of the plain exemplars (styled ones when unpaired)."""
    images = exemplars.plain if exemplars.plain is not None else exemplars.styled
    return float(np.median([estimate_stroke_width(im) for im in images]))
