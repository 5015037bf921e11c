"""Atomic file writes: a file that exists is complete.

Each write goes to a temporary file beside its target, is flushed to disk and renamed, so
readers see either no file or a whole one, however many processes (on however many hosts of a
shared file system) write the same path at once.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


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
