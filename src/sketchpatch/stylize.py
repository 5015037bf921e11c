"""``python -m sketchpatch.stylize [method=st] ckpt=PATH input=FILE_OR_DIR output=DIR``.

Loads an ST checkpoint, and runs ``Trainer.predict`` over the sketches: the ST module's
``predict_step`` quilts each sketch; a prediction writer saves ``<stem>.png`` (black on white,
the input's size unless cropping is asked), optionally ``<stem>.gif`` and ``<stem>_order.png``,
and ``manifest.json`` for ``python -m sketchpatch.evaluate``. The baselines (``method=pbcg``,
``pix2pix``, ``fscg``, ``image_analogies``, ``nst``; see :mod:`sketchpatch.methods`) run the
same way through a :class:`~sketchpatch.methods.MethodModule` and write the same files.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import hydra
import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import BasePredictionWriter
from omegaconf import DictConfig
from torch.utils.data import DataLoader, Dataset

from sketchpatch.cli import exit_on_user_error
from sketchpatch.config_utils import CONFIG_DIR
from sketchpatch.data import io
from sketchpatch.methods import MethodModule, build_method
from sketchpatch.precision import inference_precision
from sketchpatch.quilting.render import order_image, save_gif
from sketchpatch.stylization import QuiltSettings, settings_from_config

logger = logging.getLogger(__name__)


class SketchFiles(Dataset):
    """Sketch files as items ``{"stem", "path", "ink" (C, H, W) float32}`` or ``{"error"}``.

    A file that cannot be read yields an item with an ``error`` message instead of raising,
    so that one bad file of a folder does not stop the others.
    """

    def __init__(
        self, paths: list[Path], channels: int = 1, max_pixels: int = io.DEFAULT_MAX_PIXELS
    ) -> None:
        self.paths, self.channels, self.max_pixels = paths, channels, max_pixels

    def __len__(self) -> int:
        return len(self.paths)

    def __getitem__(self, i: int) -> dict[str, Any]:
        path = self.paths[i]
        item: dict[str, Any] = {"stem": path.stem, "path": str(path)}
        try:
            item["ink"] = io.read_sketch(path, self.channels, self.max_pixels)
        except io.InputError as err:
            item["error"] = str(err)
        return item


def _as_list(batch: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return batch


class StylizedWriter(BasePredictionWriter):
    """Write each stylized sketch as soon as its batch is done; the manifest at the end."""

    def __init__(
        self,
        output_dir: Path,
        gif: bool = False,
        order_png: bool = False,
        manifest: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(write_interval="batch")
        self.output_dir, self.gif, self.order_png = Path(output_dir), gif, order_png
        self.manifest = {"items": [], **(manifest or {})}
        self.failures: list[str] = []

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
        for item, out in zip(batch, prediction, strict=True):
            if "error" in out:
                self.failures.append(out["error"])
                logger.error("%s", out["error"])
                continue
            self.manifest["items"].append(self._write(item, out))

    def _write(self, item: dict[str, Any], out: dict[str, Any]) -> dict[str, Any]:
        stem = item["stem"]
        target = self.output_dir / f"{stem}.png"
        result = out["result"]
        io.write_ink(target, result.styled)
        entry: dict[str, Any] = {
            "stem": stem,
            "input": item["path"],
            "output": target.name,
            "truth": None,
            "stroke_iterations": result.stroke_iterations,
        }
        if result.empty:
            logger.warning("%s: no ink; copied through unchanged", item["path"])
            return entry
        grid = result.grid
        if grid is not None:  # methods without patches (fscg, image_analogies, nst) have none
            entry["grid"] = {
                "patch": grid.patch,
                "overlap": grid.overlap,
                "origin": [0, 0] if out["cropped"] else list(grid.origin),
            }
        if result.info is not None:
            entry["patches"] = result.info.translated
        if self.gif and result.frames:
            save_gif([result.canvas, *result.frames], self.output_dir / f"{stem}.gif")
        if self.order_png and grid is not None and result.traversal is not None:
            picture = order_image(result.canvas, grid, result.traversal)
            _write_rgb(self.output_dir / f"{stem}_order.png", picture)
        truth = out.get("truth")
        if truth is not None:
            io.write_ink(self.output_dir / f"{stem}_truth.png", truth)
            entry["truth"] = str(self.output_dir / f"{stem}_truth.png")
        patches = f" ({result.info.translated} patches)" if result.info is not None else ""
        logger.info("%s -> %s%s", item["path"], target, patches)
        return entry

    def on_predict_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        path = self.output_dir / "manifest.json"
        path.write_text(json.dumps(self.manifest, indent=2))


def _write_rgb(path: Path, rgb_paper: np.ndarray) -> None:
    from PIL import Image

    img = (np.clip(rgb_paper, 0, 1) * 255).round().astype(np.uint8)
    Image.fromarray(np.moveaxis(img, 0, -1)).save(path)


def _check_outputs(paths: list[Path], output_dir: Path) -> list[Path]:
    """Refuse to overwrite inputs: drop (and report) inputs whose output path is the input."""
    keep = []
    for p in paths:
        if (output_dir / f"{p.stem}.png").resolve() == p.resolve():
            logger.error("%s: output would overwrite the input; choose another output=", p)
        else:
            keep.append(p)
    return keep


def run_stylize(
    ckpt: str | Path,
    inputs: list[Path],
    output_dir: Path,
    settings: QuiltSettings,
    device: str = "auto",
    precision: str = "auto",
    gif: bool = False,
    order_png: bool = False,
    truth: bool = False,
    exemplar: str | None = None,
    max_pixels: int = io.DEFAULT_MAX_PIXELS,
    progress: bool = True,
    compile: bool = False,
) -> dict[str, Any]:
    """Stylize sketch files with a checkpoint through ``Trainer.predict``
    (``compile``: run a ``torch.compile``'d generator, see ``torch_translator``).

    Returns:
        The manifest dict (also written to ``output_dir/manifest.json``) plus ``failures``.
    """
    from sketchpatch.models.st_gan import SeamlessTranslationGAN

    module = SeamlessTranslationGAN.from_checkpoint(ckpt)
    module.quilt_settings = settings
    module.predict_truth = truth
    module.inference_compile = compile
    meta = module.inference_meta
    manifest = {
        "style": meta.get("style", ""),
        "method": "st",
        "order": settings.order,
        "checkpoint": str(ckpt),
        "exemplar": exemplar,
    }
    return _predict(
        module,
        int(module.hparams.channels),
        inputs,
        output_dir,
        StylizedWriter(output_dir, gif=gif, order_png=order_png, manifest=manifest),
        device,
        precision,
        max_pixels,
        progress,
    )


def _predict(
    module: L.LightningModule,
    channels: int,
    inputs: list[Path],
    output_dir: Path,
    writer: StylizedWriter,
    device: str,
    precision: str,
    max_pixels: int,
    progress: bool,
    inference_mode: bool = True,
) -> dict[str, Any]:
    """``Trainer.predict`` of ``module`` over the sketch files, written by ``writer``."""
    output_dir.mkdir(parents=True, exist_ok=True)
    inputs = _check_outputs(inputs, output_dir)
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
        inference_mode=inference_mode,
    )
    loader = DataLoader(
        SketchFiles(inputs, channels, max_pixels),
        batch_size=1,
        collate_fn=_as_list,
        num_workers=0,
    )
    trainer.predict(module, loader, return_predictions=False)
    writer.manifest["failures"] = writer.failures
    return writer.manifest


def run_method(
    module: MethodModule,
    inputs: list[Path],
    output_dir: Path,
    device: str = "auto",
    precision: str = "auto",
    truth: bool = False,
    exemplar: str | None = None,
    max_pixels: int = io.DEFAULT_MAX_PIXELS,
    progress: bool = True,
) -> dict[str, Any]:
    """Stylize sketch files with a baseline method (:mod:`sketchpatch.methods`).

    Same outputs as :func:`run_stylize`: ``<stem>.png`` of the input's size, optional
    ``<stem>_truth.png`` and ``manifest.json`` (method-specific entries under ``settings``).

    Returns:
        The manifest dict plus ``failures``.
    """
    module.predict_truth = truth
    manifest = {
        "style": module.meta.get("style", ""),
        "method": module.name,
        "checkpoint": module.meta.get("checkpoint"),
        "exemplar": exemplar,
        "settings": {k: v for k, v in module.meta.items() if k not in ("style", "checkpoint")},
    }
    return _predict(
        module,
        module.channels,
        inputs,
        output_dir,
        StylizedWriter(output_dir, manifest=manifest),
        device,
        precision,
        max_pixels,
        progress,
        # NST optimises pixels: it needs autograd, which inference mode would forbid
        inference_mode=module.name != "nst",
    )


def preview_samples(checkpoint: str | Path, output_dir: Path, cfg: DictConfig) -> dict[str, Any]:
    """Stylize the built-in sample sketches with a fresh checkpoint (end of training)."""
    from sketchpatch.data.procedural import sample_sketches

    inputs_dir = output_dir / "inputs"
    paths = []
    for name, ink in sample_sketches().items():
        paths.append(inputs_dir / f"{name}.png")
        io.write_ink(paths[-1], ink)
    settings = QuiltSettings(
        order=str(cfg.order.name),
        seed=int(cfg.order.seed),
        record_frames=bool(cfg.preview.get("gif", False)),
    )
    trained = str(cfg.trainer.get("precision", "auto"))
    precision = "auto" if trained == "auto" else ("bf16" if "bf16" in trained else "32")
    return run_stylize(
        checkpoint,
        paths,
        output_dir,
        settings,
        precision=precision,
        gif=settings.record_frames,
        order_png=True,
        truth=True,
        progress=False,
    )


def stylize(cfg: DictConfig) -> dict[str, Any]:
    """Stylize ``cfg.input`` (file or folder) into ``cfg.output`` with ``cfg.method``
    (default ``st``: quilting with the ST checkpoint ``cfg.ckpt``)."""
    inputs = io.list_images(cfg.input, io.SKETCH_SUFFIXES)
    method = str(cfg.get("method", "st"))
    if method == "st":
        if cfg.get("ckpt") in (None, "", "???"):
            raise io.InputError("method st needs ckpt=PATH (an 'st' checkpoint)")
        manifest = run_stylize(
            cfg.ckpt,
            inputs,
            Path(cfg.output),
            settings_from_config(cfg),
            device=str(cfg.device),
            precision=str(cfg.precision),
            gif=bool(cfg.gif),
            order_png=bool(cfg.order_png),
            truth=bool(cfg.truth),
            exemplar=cfg.get("exemplar"),
            max_pixels=int(cfg.max_pixels),
            progress=bool(cfg.progress),
            compile=bool(cfg.get("compile", False)),
        )
    else:
        manifest = run_method(
            build_method(cfg),
            inputs,
            Path(cfg.output),
            device=str(cfg.device),
            precision=str(cfg.precision),
            truth=bool(cfg.truth),
            exemplar=cfg.get("exemplar"),
            max_pixels=int(cfg.max_pixels),
            progress=bool(cfg.progress),
        )
    done = len(manifest["items"])
    logger.info("stylized %d of %d sketch(es) into %s", done, len(inputs), cfg.output)
    for item in manifest["items"]:
        print(Path(cfg.output) / item["output"])
    return manifest


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="stylize")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`stylize`. Exit code 1 when some file failed."""
    manifest = stylize(cfg)
    if manifest["failures"]:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
