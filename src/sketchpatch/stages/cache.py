"""The cache of the pipeline stages: keys of inputs and settings, atomic writes, done markers.

A stage's output is named ``<tag>-<key>`` in the cache folder, with the key a digest of all
that changes the output; it is written to a temporary file and renamed, so a file that
exists is complete, and a rerun with the same inputs reuses it. A stage that writes a
folder (a training run) marks it finished with a ``done.json``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import socket
import uuid
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sketchpatch.ink import to_uint8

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


def temp_path(path: Path) -> Path:
    """A fresh temp name beside ``path``, unique across processes and hosts sharing a folder."""
    path = Path(path)
    return path.with_name(
        f"{path.name}.{socket.gethostname()}.{os.getpid()}.{uuid.uuid4().hex}.tmp"
    )


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed to ``path`` when the block ends
    without error, removed otherwise.

    Readers see either no file or a complete one, however many processes (on however many
    hosts of a shared file system) write the same path at once: temp names never collide,
    the last rename wins (equal keys mean equal content), and the file is flushed to disk
    before the rename so that no host sees a renamed but empty file. The temp file gets the
    umask's permissions, so a group-shared cache stays readable.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def save_npy(array: np.ndarray, path: Path) -> None:
    """Write ``array`` as ``.npy`` to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.save(f, array)


def write_json(data: dict[str, Any], path: Path) -> None:
    """Write ``data`` as indented, key-sorted JSON to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        json.dump(data, f, indent=2, sort_keys=True)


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
