"""Helpers shared by the experiment scripts: where the repository is, which commit and
machine a record comes from, numbers in Markdown tables.

Every experiment lives in ``experiments/<area>/<name>/`` with its ``run.py``, README and
results, and runs from the repository root as a module, so that this file and the other
experiments import as ``experiments.*``::

    .venv/bin/python -m experiments.speed.bench.run --quick
"""

from __future__ import annotations

import datetime as dt
import math
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

import torch

from sketchpatch.runtime.perf import cpu_flags, cpu_model, isa_class

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent


def git_commit() -> dict[str, Any]:
    """``{"commit": HEAD hash or None, "dirty": uncommitted changes to tracked files?}``
    (read-only git calls; an exported tree names its commit in ``SKETCHPATCH_SOURCE_COMMIT``)."""

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(
                ["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=10, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip()

    commit = git("rev-parse", "HEAD")
    if commit is None:
        return {"commit": os.environ.get("SKETCHPATCH_SOURCE_COMMIT"), "dirty": None}
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if status is None else bool(status)}


def commit_line() -> str:
    """The commit as one line: its hash, marked when the tree has uncommitted changes."""
    git = git_commit()
    if git["commit"] is None:
        return "unknown"
    return git["commit"] + (" (with uncommitted changes)" if git["dirty"] else "")


def machine_facts() -> dict[str, Any]:
    """CPU count and model, torch version and threads, device, date, load, git commit."""
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {
        "cpu_count": os.cpu_count(),
        "cpus_usable": affinity,
        "cpu_model": cpu_model(),
        "cpu_flags": cpu_flags(),
        "isa": isa_class(),
        "python": platform.python_version(),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
        "device": "cpu",
        "cuda_available": torch.cuda.is_available(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        **git_commit(),
    }


def fmt(value: Any, digits: int = 3, missing: str = "-", inf: str = "inf") -> str:
    """A number for a Markdown table: ``missing`` for None / NaN, ``inf`` for infinities."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return missing
    if isinstance(value, float) and math.isinf(value):
        return inf
    return f"{value:.{digits}f}"


def markdown_table(headers: list[str], rows: list[list[str]]) -> str:
    """A Markdown table of ``headers`` and already formatted ``rows`` of cells."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)
