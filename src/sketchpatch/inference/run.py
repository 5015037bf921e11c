"""Stylize sketch files with any method: a plain loop (ST) or ``Trainer.predict``.

The method's :class:`~sketchpatch.inference.predict.StylizeMethod` stylizes each sketch and
:class:`~sketchpatch.inference.writer.StylizedWriter` writes it. ST runs in a plain loop over
the files (device, precision and inference mode set here as a Trainer would set them), so
``python -m sketchpatch.stylize`` never imports Lightning for it (seconds of start-up); the
baselines run through ``Trainer.predict``, Lightning imported only then. An ST method on ONNX
Runtime (``needs_torch`` false) runs without torch at all.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any

from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.device import device_type as resolve_device_type
from sketchpatch.inference.methods import st
from sketchpatch.inference.predict import StylizeMethod, lightning_module
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.writer import SketchFiles, StylizedWriter, as_list, check_outputs
from sketchpatch.precision import inference_precision


def stylize_files(
    module: StylizeMethod,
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
        progress: show a progress bar (methods run through ``Trainer.predict``; the plain
            loop logs each sketch as it is written).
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
    # device=auto asks torch only where a GPU driver is present (sketchpatch.device)
    device_type = resolve_device_type(device)
    accelerator = ("gpu" if device_type == "cuda" else "cpu") if device == "auto" else device
    # ONNX Runtime runs float32 whatever the precision: no autocast to choose
    bf16 = module.needs_torch and inference_precision(precision, device_type) == "bf16"
    files = SketchFiles(inputs, module.channels, max_pixels)
    if module.trainer:
        _trainer_predict(module, files, writer, accelerator, bf16, progress)
    else:
        target: Any = device_type
        if module.needs_torch:
            import torch

            target = torch.device(device_type)
        for i in range(len(files)):
            item = files[i]
            with _torch_context(module, device_type, bf16):
                prediction = module.predict([item], target)
            writer.write_batch([item], prediction, module.style_info)
        writer.finish()
    writer.manifest["failures"] = writer.failures
    return writer.manifest


def _torch_context(
    module: StylizeMethod, device_type: str, bf16: bool
) -> contextlib.AbstractContextManager[Any]:
    """What ``Trainer.predict`` sets around ``predict_step``: inference mode and bf16-mixed
    autocast; nothing for a method that runs no torch."""
    if not module.needs_torch:
        return contextlib.nullcontext()
    import torch

    stack = contextlib.ExitStack()
    stack.enter_context(torch.inference_mode(module.inference_mode))
    stack.enter_context(torch.autocast(device_type, dtype=torch.bfloat16, enabled=bf16))
    return stack


def _trainer_predict(
    module: StylizeMethod,
    files: SketchFiles,
    writer: StylizedWriter,
    accelerator: str,
    bf16: bool,
    progress: bool,
) -> None:
    """``Trainer.predict`` of ``module`` over ``files``, each batch written by ``writer``."""
    import lightning as L
    from lightning.pytorch.callbacks import BasePredictionWriter
    from torch.utils.data import DataLoader

    class Writer(BasePredictionWriter):
        def write_on_batch_end(
            self,
            trainer: L.Trainer,
            pl_module: L.LightningModule,
            prediction: Any,
            batch_indices: Any,
            batch: Any,
            batch_idx: int,
            dataloader_idx: int = 0,
        ) -> None:
            writer.write_batch(batch, prediction, module.style_info)

        def on_predict_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
            writer.finish()

    trainer = L.Trainer(
        accelerator=accelerator,
        devices=1,
        logger=False,
        precision="bf16-mixed" if bf16 else "32-true",
        callbacks=[Writer(write_interval="batch")],
        enable_progress_bar=progress,
        enable_model_summary=False,
        enable_checkpointing=False,
        inference_mode=module.inference_mode,
    )
    loader = DataLoader(files, batch_size=1, collate_fn=as_list, num_workers=0)
    trainer.predict(lightning_module(module), loader, return_predictions=False)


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
        # eager: an AOT package (about a minute to build) never pays off for a few samples
        st(checkpoint, settings, backend="eager"),
        paths,
        output_dir,
        precision=precision,
        gif=gif,
        order_png=True,
        truth=True,
        progress=False,
    )
