"""The files of a stylization run: sketches in, ``<stem>.png`` and ``manifest.json`` out.

:class:`SketchFiles` reads the sketches (a bad file becomes an error item, never an
exception); :class:`StylizedWriter` writes each result as soon as its batch is done:
``<stem>.png`` (black on white, the input's size unless cropping is asked), optionally
``<stem>.gif``, ``<stem>_order.png``, ``<stem>.svg`` (the result traced to vectors) and
``<stem>_truth.png`` (a procedural style applied to the sketch), and ``manifest.json`` for
``python -m sketchpatch.evaluate`` at the end.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from sketchpatch.data import io
from sketchpatch.data.procedural import apply_style
from sketchpatch.inference.svg import ink_to_svg, require_vtracer
from sketchpatch.quilting.render import order_image, save_gif

logger = logging.getLogger(__name__)


class SketchFiles:
    """Sketch files as items ``{"stem", "path", "ink" (C, H, W) float32}`` or ``{"error"}``.

    A file that cannot be read, whatever the reason (a decoder's crash too), yields an item
    with an ``error`` message instead of raising, so that one bad file of a folder does not
    stop the others. A map-style dataset (length and indexing) for ``DataLoader``, without
    importing torch.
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
        except Exception as err:  # noqa: BLE001 - a decoder's own crash fails this file only
            reason = " ".join(str(err).split())
            item["error"] = f"{path}: cannot read ({type(err).__name__}: {reason})"
        return item


def as_list(batch: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Collate function keeping a batch as its list of items (sketches differ in size)."""
    return batch


def output_names(
    stem: str, gif: bool = False, order_png: bool = False, truth: bool = False, svg: bool = False
) -> dict[str, str]:
    """The files a sketch ``stem`` writes, by kind: ``png`` always, then ``gif``, ``order``,
    ``truth`` and ``svg`` where asked for (see :class:`StylizedWriter`)."""
    extras = {
        "gif": (gif, f"{stem}.gif"),
        "order": (order_png, f"{stem}_order.png"),
        "truth": (truth, f"{stem}_truth.png"),
        "svg": (svg, f"{stem}.svg"),
    }
    return {"png": f"{stem}.png", **{kind: name for kind, (on, name) in extras.items() if on}}


def ground_truth(ink: np.ndarray, style_info: dict[str, Any]) -> np.ndarray | None:
    """The procedural style applied to a ``(C, H, W)`` ink sketch (``(1, H, W)`` ink), or None
    for styles that have no ground truth."""
    if style_info.get("kind") != "procedural":
        return None
    return apply_style(ink[:1], style_info["pattern"])


class StylizedWriter:
    """Write each stylized sketch as soon as its batch is done (:meth:`write_batch`); the
    manifest at the end (:meth:`finish`). No Lightning: a ``Trainer.predict`` run calls it from
    a callback (:func:`sketchpatch.inference.run.stylize_files`).

    Args:
        output_dir: the run folder.
        gif: also write ``<stem>.gif`` (needs results with frames).
        order_png: also write ``<stem>_order.png`` (needs results with a traversal).
        truth: also write ``<stem>_truth.png`` for procedural styles (never for crops).
        svg: also write ``<stem>.svg``, the result traced to vectors (needs ``vtracer``,
            extra ``svg-out``; checked here, before any sketch is stylized).
        manifest: the manifest's head (style, method, checkpoint, ...).
    """

    def __init__(
        self,
        output_dir: Path,
        gif: bool = False,
        order_png: bool = False,
        truth: bool = False,
        manifest: dict[str, Any] | None = None,
        svg: bool = False,
    ) -> None:
        self.output_dir, self.gif, self.order_png = Path(output_dir), gif, order_png
        self.truth, self.svg = truth, svg
        if svg:
            require_vtracer()
        self.manifest = {"items": [], **(manifest or {}), "failures": []}
        self.failures: list[dict[str, str]] = self.manifest["failures"]

    def fail(self, path: str | Path, error: str) -> None:
        """Record a failed input (``{"input", "error"}`` in the manifest) and log it."""
        self.failures.append({"input": str(path), "error": str(error)})
        logger.error("%s", error)

    def write_batch(
        self,
        batch: list[dict[str, Any]],
        prediction: list[dict[str, Any]],
        style_info: dict[str, Any] | None = None,
    ) -> None:
        """Write the outputs ``prediction`` of the input items ``batch`` (errors logged).

        ``style_info`` (``{"kind", "pattern"}``) gives the ground truth of procedural styles.
        """
        style_info = style_info or {}
        for item, out in zip(batch, prediction, strict=True):
            if "error" in out:
                self.fail(item["path"], out["error"])
                continue
            truth = None
            if self.truth and not out["cropped"]:
                truth = ground_truth(item["ink"], style_info)
            try:
                self.manifest["items"].append(self._write(item, out, truth))
            except OSError as err:  # this file cannot be written: the others still are
                where = err.filename2 or err.filename
                if where is None or str(where).endswith(".tmp"):  # write_ink's temp name
                    where = self.output_dir / f"{item['stem']}.png"
                reason = err.strerror or type(err).__name__
                self.fail(item["path"], f"{item['path']}: cannot write {where} ({reason})")

    def _write(
        self, item: dict[str, Any], out: dict[str, Any], truth: np.ndarray | None
    ) -> dict[str, Any]:
        stem = item["stem"]
        names = output_names(stem, self.gif, self.order_png, self.truth, self.svg)
        target = self.output_dir / names["png"]
        result = out["result"]
        io.write_ink(target, result.styled)
        entry: dict[str, Any] = {
            "stem": stem,
            "input": item["path"],
            "output": target.name,
            "truth": None,
            "stroke_iterations": result.stroke_iterations,
        }
        if self.svg:
            (self.output_dir / names["svg"]).write_text(ink_to_svg(result.styled))
            entry["svg"] = names["svg"]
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
        if result.stroke_scale != 1.0:  # the grid is that of the sketch resampled by it
            entry["stroke_scale"] = result.stroke_scale
        if result.output_scale != 1.0:  # the output was left at that scale
            entry["output_scale"] = result.output_scale
        if result.info is not None:
            entry["patches"] = result.info.translated
        if self.gif and result.frames:
            save_gif([result.canvas, *result.frames], self.output_dir / names["gif"])
        if self.order_png and grid is not None and result.traversal is not None:
            picture = order_image(result.canvas, grid, result.traversal)
            write_rgb(self.output_dir / names["order"], picture)
        if truth is not None:
            io.write_ink(self.output_dir / names["truth"], truth)
            entry["truth"] = str(self.output_dir / names["truth"])
        patches = f" ({result.info.translated} patches)" if result.info is not None else ""
        logger.info("%s -> %s%s", item["path"], target, patches)
        return entry

    def finish(self) -> None:
        """Write ``manifest.json``."""
        path = self.output_dir / "manifest.json"
        try:
            path.write_text(json.dumps(self.manifest, indent=2))
        except OSError as err:
            self.fail(path, f"{path}: cannot write the manifest ({err.strerror or err})")


def write_rgb(path: Path, rgb_paper: np.ndarray) -> None:
    """Write a ``(3, H, W)`` colour picture in [0, 1] (paper = 1) as an RGB PNG."""
    img = (np.clip(rgb_paper, 0, 1) * 255).round().astype(np.uint8)
    Image.fromarray(np.moveaxis(img, 0, -1)).save(path)


def check_outputs(paths: list[Path], output_dir: Path, **extras: bool) -> list[Path]:
    """Refuse a run where an output would overwrite an input or another input's output;
    ``paths`` as given.

    Outputs are named by the input's stem (:func:`output_names`), so ``x.png`` and ``x.jpg``
    of one folder both write ``x.png``: such a run is refused, never made unique by renaming.

    Args:
        paths: the sketch files.
        output_dir: the run folder.
        **extras: ``gif``, ``order_png``, ``truth``, ``svg`` as the writer gets them.

    Raises:
        OutputError: one line naming the output and the input(s) (checked before any file is
            written, so the run stops with nothing done).
    """
    inputs = {p.resolve(): p for p in paths}
    writers: dict[str, Path] = {}
    for p in paths:
        for name in output_names(p.stem, **extras).values():
            target = output_dir / name
            if target.resolve() in inputs:
                raise io.OutputError(
                    f"{target} would overwrite the input {inputs[target.resolve()]}; "
                    "choose another output folder"
                )
            if name in writers:
                raise io.OutputError(
                    f"{writers[name]} and {p} would both write {target} (outputs are named "
                    "by the input's stem); rename one of them"
                )
            writers[name] = p
    return paths
