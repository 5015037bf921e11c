"""``python -m sketchpatch.stylize [method=st] ckpt=PATH input=FILE_OR_DIR output=DIR``.

Builds the method of ``conf/method/<name>.yaml`` (its ``stylizer`` node; the default ``st``
quilts with an ST checkpoint through :class:`sketchpatch.api.Stylizer` without Lightning,
the baselines, in :mod:`sketchpatch.app.methods`, run through ``Trainer.predict``) and
stylizes the sketches (:func:`sketchpatch.inference.run.stylize_files`): ``<stem>.png`` per
sketch, optional GIF / order / truth pictures, ``<stem>.svg``, ``manifest.json``.

Outputs are named by the input's stem, never renamed: a folder whose inputs would write one
name twice (``x.png`` and ``x.jpg``; ``x.png`` and ``x_truth.png`` with ``truth=true``) is
refused before any work, in one ``error:`` line naming both inputs (exit 2). A file that
fails in any way (unreadable, too large, not a regular file, gone) is one ``error:`` line
and one ``failures`` entry of the manifest while the others finish (exit 1). SIGINT or
SIGTERM writes the manifest of what finished and exits 130 or 143.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import hydra
from omegaconf import DictConfig

from sketchpatch.app.cli import (
    EXIT_PARTIAL,
    check_stylize_paths,
    command,
    end_process,
    exit_on_user_error,
    fail,
)
from sketchpatch.app.methods import build_method
from sketchpatch.data import io
from sketchpatch.inference.backend_choice import estimate_patches
from sketchpatch.inference.run import Interrupted, interruptible, stylize_files
from sketchpatch.runtime.config_utils import CONFIG_DIR

logger = logging.getLogger(__name__)


def stylize(cfg: DictConfig) -> dict[str, Any]:
    """Stylize ``cfg.input`` (file or folder) into ``cfg.output`` with ``cfg.method``.

    Raises:
        InputError, OutputError, CheckpointError: nothing could start (bad input, output
            folder or checkpoint); a file that fails later is listed in ``failures``.
    """
    check_stylize_paths(cfg)
    inputs = io.list_images(cfg.input, io.SKETCH_SUFFIXES)
    manifest = stylize_files(
        build_method(cfg, patches=estimate_patches(inputs)),
        inputs,
        Path(cfg.output),
        device=str(cfg.device),
        precision=str(cfg.precision),
        gif=bool(cfg.gif),
        order_png=bool(cfg.order_png),
        truth=bool(cfg.truth),
        exemplar=cfg.get("exemplar"),
        max_pixels=int(cfg.max_pixels),
        progress=bool(cfg.progress),
        svg=bool(cfg.get("svg", False)),
    )
    done = len(manifest["items"])
    logger.info("stylized %d of %d sketch(es) into %s", done, len(inputs), cfg.output)
    print_paths(Path(cfg.output) / item["output"] for item in manifest["items"])
    return manifest


def print_paths(paths: Iterable[Path]) -> None:
    """One written file per line on stdout (the log is on stderr). A reader that stops early
    (``| head -1``) ends the listing quietly: the files are written already."""
    try:
        for path in paths:
            print(path)
        sys.stdout.flush()
    except BrokenPipeError:
        # later writes (Python's own final flush too) go nowhere instead of raising again
        with contextlib.suppress(OSError, ValueError):  # a stdout without a file descriptor
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


@command("stylize", direct=True)
@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="stylize")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`stylize`.

    Exit code 0 when every sketch was written, 1 when some failed (each named on stderr and
    in ``manifest.json``), 2 when nothing could start, 130 / 143 when SIGINT / SIGTERM
    stopped it (``manifest.json`` lists what finished, where the run had begun).
    """
    try:
        with interruptible():
            manifest = stylize(cfg)
    except Interrupted as stop:
        exit_interrupted(stop, Path(cfg.output))
    failures = manifest["failures"]
    if failures:
        print_failures(manifest)
        written = len(manifest["items"])
        fail(
            f"{len(failures)} sketch(es) failed, {written} written to {cfg.output} "
            "(manifest.json lists the failures)",
            EXIT_PARTIAL,
        )


def print_failures(manifest: dict[str, Any]) -> None:
    """One ``error:`` line on stderr per failed input of ``manifest``."""
    for failure in manifest["failures"]:
        print(f"error: {failure['error']}", file=sys.stderr)


def exit_interrupted(stop: Interrupted, output: Path) -> None:
    """End a run that a signal stopped: the files it wrote on stdout, one ``error:`` line
    saying what the manifest in ``output`` holds, exit 128 + the signal's number."""
    if stop.manifest is None:
        fail(f"interrupted by {stop.name} before any sketch was stylized", stop.exit_code)
    items = stop.manifest["items"]
    print_paths(output / item["output"] for item in items)
    print_failures(stop.manifest)
    fail(
        f"interrupted by {stop.name}: {len(items)} sketch(es) written to {output}, "
        f"{output / 'manifest.json'} lists them",
        stop.exit_code,
    )


if __name__ == "__main__":
    main()
    end_process()  # exit codes 1 and 2 leave through fail() before this
