"""Import modules in a background thread while the caller goes on working.

A plain stylize call needs ``scipy.ndimage`` (about 0.2 s to import) only for the clean-up
after its patches are translated; ONNX Runtime and torch release the GIL while they
translate, so the import can run beside them instead of before them.
"""

from __future__ import annotations

import importlib
import sys
import threading
from collections.abc import Iterable


def preload(modules: Iterable[str]) -> threading.Thread | None:
    """Start importing ``modules`` (dotted names) in a daemon thread.

    Returns:
        The thread, or None when every module is imported already. A module that fails to
        import is skipped here: the caller's own ``import`` raises its error where it is used.
    """
    missing = [name for name in modules if name not in sys.modules]
    if not missing:
        return None
    thread = threading.Thread(
        target=_import_all, args=(missing,), name="sketchpatch-preload", daemon=True
    )
    thread.start()
    return thread


def _import_all(names: list[str]) -> None:
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - reported by the caller's own import
            continue
