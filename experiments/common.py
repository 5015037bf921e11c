"""Helpers shared by the experiment scripts: where the repository is, which commit and
machine a record comes from, numbers in Markdown tables, the stamp of a figure (the commit
and the command that made it, as PNG text chunks: :func:`stamp_png`, :func:`read_stamp`).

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
import shlex
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from PIL import Image, PngImagePlugin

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


def redraw_main(
    module: str,
    description: str,
    collect: Callable[[], object],
    draw: Callable[[str], Path | list[Path]],
    argv: list[str] | None = None,
) -> None:
    """The command line of a figure script that redraws from committed copies of a run's
    outputs: ``--collect`` first calls ``collect()`` (copy from the run's folder), then
    ``draw(command)`` draws and stamps with this invocation's command line
    (:func:`command_line` of ``module``); prints the path or paths it returns."""
    import argparse

    p = argparse.ArgumentParser(description=description)
    p.add_argument("--collect", action="store_true", help="copy the run's outputs first")
    a = p.parse_args(argv)
    if a.collect:
        collect()
    drawn = draw(command_line(module, argv))
    for path in drawn if isinstance(drawn, list) else [drawn]:
        print(path)


def command_line(module: str, argv: list[str] | None = None) -> str:
    """``python -m <module> <args>`` as one shell-quoted line (``argv``: the script's
    arguments, default ``sys.argv[1:]``), for the stamp of a figure the script writes."""
    return shlex.join(["python", "-m", module, *(sys.argv[1:] if argv is None else argv)])


STAMP_COMMIT = "sketchpatch:commit"
STAMP_COMMAND = "sketchpatch:command"


def stamp_png(path: str | Path, command: str, commit: str | None = None) -> None:
    """Rewrite the PNG at ``path`` in place with the text chunks ``sketchpatch:commit``
    (default: ``$SKETCHPATCH_STAMP_COMMIT`` if set, which ``experiments.figures`` sets for its
    steps, else :func:`commit_line` of HEAD) and ``sketchpatch:command``. Its other text
    chunks, dpi and colour profile are kept, and so are its pixels: the rewrite is read back
    and compared, and the file is left as it was if anything differs."""
    path = Path(path)
    if commit is None:
        commit = os.environ.get("SKETCHPATCH_STAMP_COMMIT") or commit_line()
    if not command or not commit:
        raise ValueError(f"{path}: a stamp needs a command and a commit")
    with Image.open(path) as im:
        if im.format != "PNG":
            raise ValueError(f"{path} is not a PNG ({im.format})")
        im.load()
        info = PngImagePlugin.PngInfo()
        for key, value in im.text.items():
            if key not in (STAMP_COMMIT, STAMP_COMMAND):
                info.add_text(key, value)
        info.add_text(STAMP_COMMIT, commit)
        info.add_text(STAMP_COMMAND, command)
        keep = {k: im.info[k] for k in ("dpi", "transparency", "icc_profile") if k in im.info}
        before = (im.mode, im.size, im.tobytes(), im.getpalette())
        fd, tmp = tempfile.mkstemp(suffix=".png", dir=path.parent)
        os.close(fd)
        try:
            im.save(tmp, format="PNG", pnginfo=info, **keep)
            with Image.open(tmp) as again:
                again.load()
                after = (again.mode, again.size, again.tobytes(), again.getpalette())
            if after != before:
                raise RuntimeError(f"{path}: re-encoding changed the pixels; left as it was")
            os.chmod(tmp, path.stat().st_mode & 0o777)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)


def read_stamp(path: str | Path) -> dict[str, str]:
    """The ``sketchpatch:commit`` and ``sketchpatch:command`` text chunks of a PNG (by those
    names; an empty dict for a file without them)."""
    with Image.open(path) as im:
        text = getattr(im, "text", {})
        return {k: str(text[k]) for k in (STAMP_COMMIT, STAMP_COMMAND) if k in text}


def machine_facts() -> dict[str, Any]:
    """CPU count and model, torch version and threads, device, date, load, git commit."""
    # imported here: the figure and stamp commands need this module, not torch (2-3 s)
    import torch

    from sketchpatch.runtime.perf import cpu_flags, cpu_model, isa_class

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
