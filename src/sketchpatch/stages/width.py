"""Width stage: the stroke width of the styled exemplars, cached (sets the plain domain's
width when ``plain.stroke_width=auto``, paper Sec. 3.6)."""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from sketchpatch.data.mining import MiningConfig
from sketchpatch.data.plain_domain import styled_stroke_width
from sketchpatch.runtime.files import write_json
from sketchpatch.stages.cache import content_key

logger = logging.getLogger(__name__)


def styled_width_cached(
    images: Sequence[np.ndarray],
    measure: str,
    radius: float,
    cache_dir: Path,
    force: bool = False,
) -> float:
    """:func:`~sketchpatch.data.plain_domain.styled_stroke_width` of ``(C, H, W)`` ink images,
    cached in ``widths-<key>.json`` on content + settings.

    Args:
        images: the styled exemplars.
        measure: ``"body"`` or another measure of :func:`styled_stroke_width`.
        radius: closing radius (px) before measuring.
        cache_dir: cache folder.
        force: measure again even when cached.

    Returns:
        The width in px.
    """
    # the default mining settings keep the keys of caches written before this stage moved
    key = content_key([list(images)], asdict(MiningConfig()), extra=f"width:{measure}:{radius}")
    path = Path(cache_dir) / f"widths-{key}.json"
    if path.exists() and not force:
        width = float(json.loads(path.read_text())["styled_width"])
        logger.info("reusing styled stroke width %.1f px (%s) from %s", width, measure, path)
        return width
    start = time.perf_counter()
    width = styled_stroke_width(images, measure, radius)
    write_json({"styled_width": width, "measure": measure, "close_radius": radius}, path)
    logger.info(
        "styled stroke width %.1f px (%s, closing radius %.0f px) in %.1f s",
        width,
        measure,
        radius,
        time.perf_counter() - start,
    )
    return width
