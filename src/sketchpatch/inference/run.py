"""Stylize sketch files with any method through ``Trainer.predict``.

``Trainer.predict`` picks the device and the precision; the method's
:class:`~sketchpatch.inference.predict.StylizeModule` stylizes each sketch and
:class:`~sketchpatch.inference.writer.StylizedWriter` writes it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import lightning as L
import torch
from torch.utils.data import DataLoader

from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.inference.methods import st
from sketchpatch.inference.predict import StylizeModule
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.writer import SketchFiles, StylizedWriter, as_list, check_outputs
from sketchpatch.precision import inference_precision


def stylize_files(
    module: StylizeModule,
    inputs: list[Path],
    output_dir: Path,
    device: str = "auto",
    precision: str = "auto",
    gif: bool = False,
    order_png: bool = False,
    truth: bool = False,
    exemplar: str | None = None,
    max_pixels: int = io.DEFAULT_MAX_PIXELS,
    progress: bool = True,
    svg: bool = False,
) -> dict[str, Any]:
    """Stylize sketch files with ``module`` (see :mod:`sketchpatch.inference.methods`).

    Args:
        module: the method.
        inputs: sketch files (none may be overwritten by its output).
        output_dir: the run folder (created).
        device: ``"auto"``, ``"cpu"`` or ``"gpu"``.
        precision: ``"auto"``, ``"bf16"`` or ``"32"`` (see :mod:`sketchpatch.precision`).
        gif, order_png, truth: extra files (see
            :class:`~sketchpatch.inference.writer.StylizedWriter`).
        exemplar: a styled exemplar image, recorded for the evaluation step.
        max_pixels: largest sketch read.
        progress: show a progress bar.
        svg: also write ``<stem>.svg`` (see :mod:`sketchpatch.inference.svg`).

    Returns:
        The manifest dict, also written to ``output_dir/manifest.json``: ``items`` (one per
        written sketch) and ``failures`` (``{"input", "error"}`` per failed input).

    Raises:
        OutputError: an input would be overwritten, or the output folder cannot be made.
    """
    manifest = {**module.manifest, "exemplar": exemplar}
    inputs = check_outputs(inputs, output_dir)
    writer = StylizedWriter(
        output_dir, gif=gif, order_png=order_png, truth=truth, manifest=manifest, svg=svg
    )
    try:
        output_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise io.OutputError(f"{output_dir}: cannot create the output folder ({err})") from None
    accelerator = (
        "gpu"
        if device == "auto" and torch.cuda.is_available()
        else ("cpu" if device == "auto" else device)
    )
    device_type = "cuda" if accelerator in ("gpu", "cuda") else "cpu"
    bf16 = inference_precision(precision, device_type) == "bf16"
    trainer = L.Trainer(
        accelerator=accelerator,
        devices=1,
        logger=False,
        precision="bf16-mixed" if bf16 else "32-true",
        callbacks=[writer],
        enable_progress_bar=progress,
        enable_model_summary=False,
        enable_checkpointing=False,
        inference_mode=module.inference_mode,
    )
    loader = DataLoader(
        SketchFiles(inputs, module.channels, max_pixels),
        batch_size=1,
        collate_fn=as_list,
        num_workers=0,
    )
    trainer.predict(module, loader, return_predictions=False)
    return writer.manifest


def preview_samples(
    checkpoint: str | Path,
    output_dir: Path,
    order: str = "bfs",
    seed: int = 0,
    gif: bool = False,
    precision: str = "auto",
) -> dict[str, Any]:
    """Stylize the built-in sample sketches with a fresh ST checkpoint (end of training).

    Writes the samples to ``output_dir/inputs`` and their stylizations, order pictures and
    ground truths (``gif``: GIFs too) to ``output_dir``; returns the manifest.
    """
    inputs_dir = output_dir / "inputs"
    paths = []
    for name, ink in sample_sketches().items():
        paths.append(inputs_dir / f"{name}.png")
        io.write_ink(paths[-1], ink)
    settings = QuiltSettings(order=order, seed=seed, record_frames=gif)
    return stylize_files(
        st(checkpoint, settings),
        paths,
        output_dir,
        precision=precision,
        gif=gif,
        order_png=True,
        truth=True,
        progress=False,
    )
