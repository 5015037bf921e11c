"""The held-out plain sketches shipped with the package (``sketchpatch/assets/heldout``).

64 line drawings restroked from four permissively licensed stroke-icon sets, split 32 / 32
into ``validation`` (make every choice on it) and ``test`` (only report it); how they were
made, their sources and licences: ``assets/heldout/README.md`` and ``MANIFEST.json``. Each is
a 384 x 384 px black-on-white 8-bit PNG with strokes 6 px wide, like the bundled samples.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from sketchpatch.data.io import read_ink

HELDOUT_SPLITS: tuple[str, ...] = ("validation", "test")


def heldout_dir() -> Path:
    """The folder of the shipped held-out set (``sketchpatch/assets/heldout``)."""
    return Path(str(resources.files("sketchpatch").joinpath("assets", "heldout")))


def _split_dir(split: str) -> Path:
    if split not in HELDOUT_SPLITS:
        raise ValueError(f"unknown held-out split {split!r}: expected one of {HELDOUT_SPLITS}")
    return heldout_dir() / split


def heldout_names(split: str) -> list[str]:
    """The sketch names of ``split`` (file stems such as ``"feather-umbrella"``), sorted.

    Raises:
        ValueError: ``split`` is not one of ``HELDOUT_SPLITS``.
    """
    return sorted(p.stem for p in _split_dir(split).glob("*.png"))


def load_heldout(split: str) -> dict[str, np.ndarray]:
    """The sketches of ``split``, read with :func:`sketchpatch.data.io.read_ink`.

    Returns:
        Name -> ``(1, 384, 384)`` float32 ink in [0, 1], ink = 1, paper = 0, in name order.

    Raises:
        ValueError: ``split`` is not one of ``HELDOUT_SPLITS``.
    """
    folder = _split_dir(split)
    return {name: read_ink(folder / f"{name}.png", channels=1) for name in heldout_names(split)}


def heldout_manifest() -> dict[str, Any]:
    """``MANIFEST.json``: the set's protocol and rendering, and one entry per file (its
    split, package, version, SPDX licence, licence file and source path in the package)."""
    return json.loads((heldout_dir() / "MANIFEST.json").read_text(encoding="utf-8"))
