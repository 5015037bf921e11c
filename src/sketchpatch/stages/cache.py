"""The cache of the pipeline stages: keys of inputs and settings, done markers.

A stage's output is named ``<tag>-<key>`` in the cache folder, with the key a digest of all
that changes the output; it is written atomically (:mod:`sketchpatch.runtime.files`: to a
temporary file, then renamed), so a file that exists is complete, and a rerun with the same
inputs reuses it. A stage that writes a folder (a training run) marks it finished with a
``done.json``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sketchpatch.imaging.ink import to_uint8
from sketchpatch.runtime.files import write_json

DONE = "done.json"


def stage_key(payload: Any) -> str:
    """Short hex digest of a JSON-serialisable payload (settings, names of input files)."""
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def content_key(images: Sequence[Sequence[np.ndarray]], settings: Any, extra: str = "") -> str:
    """Hex digest of the images' pixel bytes (as uint8) and shapes, ``settings`` (a JSON-able
    payload) and ``extra``."""
    h = hashlib.sha256()
    for group in images:
        for im in group:
            h.update(str(im.shape).encode())
            h.update(np.ascontiguousarray(to_uint8(im)).tobytes())
    h.update(json.dumps(settings, sort_keys=True).encode())
    h.update(extra.encode())
    return h.hexdigest()[:20]


def read_done(stage_dir: Path) -> dict[str, Any] | None:
    """The done marker of a stage folder, or None while the stage is unfinished."""
    marker = Path(stage_dir) / DONE
    return json.loads(marker.read_text()) if marker.exists() else None


def mark_done(stage_dir: Path, info: dict[str, Any]) -> None:
    """Mark a stage folder finished, recording ``info``."""
    write_json(info, Path(stage_dir) / DONE)


def clear_done(stage_dir: Path) -> None:
    """Mark a finished stage folder unfinished again (it is to be continued)."""
    (Path(stage_dir) / DONE).unlink(missing_ok=True)
