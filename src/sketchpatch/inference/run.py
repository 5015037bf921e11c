"""Stylize sketch files with any method: a plain loop (ST) or ``Trainer.predict``.

The method's :class:`~sketchpatch.inference.predict.StylizeMethod` stylizes each sketch and
:class:`~sketchpatch.inference.writer.StylizedWriter` writes it. ST runs in a plain loop over
the files (device, precision and inference mode set here as a Trainer would set them), so
``python -m sketchpatch.stylize`` never imports Lightning for it (seconds of start-up); the
baselines run through ``Trainer.predict``, Lightning imported only then. An ST method on ONNX
Runtime (``needs_torch`` false) runs without torch at all.

A run that stops early (Ctrl-C, SIGTERM under :func:`interruptible`, a crash) still writes
``manifest.json`` with what finished, marked ``"interrupted"``.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from types import FrameType
from typing import Any

from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.inference.predict import StylizeMethod, lightning_module
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.writer import SketchFiles, StylizedWriter, as_list, check_outputs
from sketchpatch.runtime.device import device_type as resolve_device_type
from sketchpatch.runtime.precision import inference_precision

logger = logging.getLogger(__name__)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(BaseException):
    """A run stopped by a signal (raised by the handlers of :func:`interruptible`).

    A ``BaseException``, as ``KeyboardInterrupt`` is: no ``except Exception`` swallows it,
    and ``Trainer.predict`` passes it on. Attributes: ``name`` (``SIGINT``, ``SIGTERM``),
    ``exit_code`` (128 + the signal's number: 130, 143) and ``manifest`` (what finished, set
    by :func:`stylize_files` once it has written ``manifest.json``; None before that).
    """

    def __init__(self, signum: int) -> None:
        self.name = signal.Signals(signum).name
        self.exit_code = 128 + signum
        self.manifest: dict[str, Any] | None = None
        super().__init__(self.name)


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """Inside, SIGINT and SIGTERM raise :class:`Interrupted` (the first one; later ones are
    ignored while it unwinds, so the manifest gets written); the previous handlers come back
    at the end. Outside the main thread (no handlers can be set) it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def stop(signum: int, frame: FrameType | None) -> None:
        if not fired:
            fired.append(signum)
            raise Interrupted(signum)

    previous = {s: signal.signal(s, stop) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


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
    """Stylize sketch files with ``module`` (see :mod:`sketchpatch.app.methods`).

    Args:
        module: the method.
        inputs: sketch files (none may be overwritten by its output).
        output_dir: the run folder (created).
        device: ``"auto"``, ``"cpu"`` or ``"gpu"``.
        precision: ``"auto"``, ``"bf16"`` or ``"32"`` (see :mod:`sketchpatch.runtime.precision`).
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
        OutputError: an output would overwrite an input or another input's output
            (:func:`~sketchpatch.inference.writer.check_outputs`), or the output folder
            cannot be made.
        Interrupted, KeyboardInterrupt: the run was stopped; ``manifest.json`` lists what
            finished and has ``"interrupted"`` (the signal's or the exception's name).
    """
    manifest = {**module.manifest, "exemplar": exemplar}
    extras = {"gif": gif, "order_png": order_png, "truth": truth, "svg": svg}
    inputs = check_outputs(inputs, output_dir, **extras)
    writer = StylizedWriter(output_dir, manifest=manifest, **extras)
    try:
        output_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise io.OutputError(f"{output_dir}: cannot create the output folder ({err})") from None
    files = SketchFiles(inputs, module.channels, max_pixels)
    try:
        _run(module, files, writer, device, precision, progress)
    except BaseException as err:  # stopped: what finished is kept, then the stop goes on
        _finish_stopped(writer, err, len(inputs))
        raise
    return writer.manifest


def _finish_stopped(writer: StylizedWriter, err: BaseException, total: int) -> None:
    """Write the manifest of a run stopped by ``err`` (marked ``"interrupted"``); an
    :class:`Interrupted` gets it as its ``manifest``."""
    writer.manifest["interrupted"] = (
        err.name if isinstance(err, Interrupted) else type(err).__name__
    )
    writer.finish()
    done = len(writer.manifest["items"])
    logger.warning(
        "stopped (%s) after %d of %d sketch(es); %s lists those written",
        writer.manifest["interrupted"], done, total, writer.output_dir / "manifest.json",
    )  # fmt: skip
    if isinstance(err, Interrupted):
        err.manifest = writer.manifest


def _run(
    module: StylizeMethod,
    files: SketchFiles,
    writer: StylizedWriter,
    device: str,
    precision: str,
    progress: bool,
) -> None:
    """Stylize ``files`` with ``module`` on ``device``, each written by ``writer``, then the
    manifest (see :func:`stylize_files`)."""
    # device=auto asks torch only where a GPU driver is present (sketchpatch.runtime.device)
    device_type = resolve_device_type(device)
    accelerator = ("gpu" if device_type == "cuda" else "cpu") if device == "auto" else device
    # ONNX Runtime runs float32 whatever the precision: no autocast to choose
    bf16 = module.needs_torch and inference_precision(precision, device_type) == "bf16"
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
    method: Callable[[QuiltSettings], StylizeMethod],
    output_dir: Path,
    order: str = "bfs",
    seed: int = 0,
    gif: bool = False,
    precision: str = "auto",
) -> dict[str, Any]:
    """Stylize the built-in sample sketches with a fresh ST checkpoint (end of training).

    Writes the samples to ``output_dir/inputs`` and their stylizations, order pictures and
    ground truths (``gif``: GIFs too) to ``output_dir``; returns the manifest.

    Args:
        method: the ST method of the checkpoint for the given settings (the training run
            passes :func:`sketchpatch.app.methods.st` of it, which sits above this package).
        output_dir, order, seed, gif, precision: see above; ``precision`` is the run's.
    """
    inputs_dir = output_dir / "inputs"
    paths = []
    for name, ink in sample_sketches().items():
        paths.append(inputs_dir / f"{name}.png")
        io.write_ink(paths[-1], ink)
    settings = QuiltSettings(order=order, seed=seed, record_frames=gif)
    return stylize_files(
        method(settings),
        paths,
        output_dir,
        precision=precision,
        gif=gif,
        order_png=True,
        truth=True,
        progress=False,
    )
