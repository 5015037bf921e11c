"""Where files built once per checkpoint are cached: beside it, else in the user cache.

Compiled forms of a checkpoint's generator (AOT packages, ONNX files) go into a hidden folder
beside the checkpoint (``.sketchpatch-<kind>``) when its folder is writable, so they move and
vanish with it; otherwise, and always for a checkpoint inside the installed package (the
shipped models: a package's folder is no place for files written later), into
``$SKETCHPATCH_CACHE/<kind>`` (default ``~/.cache/sketchpatch/<kind>``). No torch here.
"""

from __future__ import annotations

import os
from pathlib import Path

CACHE_ENV = "SKETCHPATCH_CACHE"
PACKAGE_DIR = Path(__file__).resolve().parents[1]  # the installed sketchpatch package


def user_cache_dir(kind: str) -> Path:
    """``$SKETCHPATCH_CACHE/<kind>``, else ``~/.cache/sketchpatch/<kind>``."""
    root = os.environ.get(CACHE_ENV) or str(Path.home() / ".cache" / "sketchpatch")
    return Path(root) / kind


def cache_dir_for(checkpoint: str | os.PathLike[str] | None, kind: str) -> Path:
    """``<checkpoint's folder>/.sketchpatch-<kind>`` when that folder (or an existing cache
    folder there) is writable and not inside the installed package, else
    :func:`user_cache_dir` (also for ``None``)."""
    if checkpoint is not None:
        folder = Path(checkpoint).resolve().parent
        target = folder / f".sketchpatch-{kind}"
        if folder == PACKAGE_DIR or PACKAGE_DIR in folder.parents:
            return user_cache_dir(kind)
        if target.is_dir() and os.access(target, os.W_OK | os.X_OK):
            return target
        if not target.exists() and os.access(folder, os.W_OK | os.X_OK):
            return target
    return user_cache_dir(kind)
