"""The stylization engine: :class:`Stylizer` holds a trained seamless-translation generator
(or its ONNX file) and restyles whole sketches of any size with it (paper Sec. 3.3: hybrid
quilting over overlapping 64 px patches).

Every caller that stylizes goes through it: the Python API (:mod:`sketchpatch.api`, a facade
of this module), the command line (``python -m sketchpatch.stylize method=st`` and the
baselines' patch methods, :mod:`sketchpatch.app.methods`), the web demo and the experiments.
It chooses the translator backend (ONNX, eager, compiled, AOT; float32, bf16, int8), the
device, the orientation seed patch and the exemplar's stroke width, and runs the quilting
(:func:`sketchpatch.inference.sketch.stylize_array`). A caller that must translate its own
way (a benchmark's translator, int8 calibration's recording one) passes it as
``translator=``; everything else stays the same.

Ink polarity: images go in and come out **black on white** (what users draw and see);
inside, ink = 1 on paper = 0 (see :mod:`sketchpatch`).

torch is imported only where a torch backend runs: with ``backend="onnx"`` (or an ``auto``
that picks it) and the checkpoint's ONNX file on disk, loading and stylizing need
``onnxruntime`` and numpy only (:mod:`sketchpatch.runtime.onnx_backend`). ``auto`` knows the run's
size on the command line only (``from_checkpoint(patches=...)``), so pass the same
``backend`` to both where the pixels must be the same.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image

from sketchpatch.assets import shipped_checkpoint, shipped_styles
from sketchpatch.data import io
from sketchpatch.data.io import ImageInput
from sketchpatch.imaging.ink import to_paper
from sketchpatch.inference.backend_loading import (
    auto_onnx,
    load_onnx,
    requested_backend,
    torch_is_imported,
)
from sketchpatch.inference.limits import check_option
from sketchpatch.inference.sketch import QuiltSettings, StylizeResult, stylize_array
from sketchpatch.models.checkpoint import CHECKPOINT_VERSION
from sketchpatch.quilting.grid import PATCH_SIZE
from sketchpatch.quilting.quilt import MAX_BATCH, Translator
from sketchpatch.runtime.device import device_type
from sketchpatch.runtime.precision import inference_precision, onnx_precision

if TYPE_CHECKING:  # torch is imported where a torch backend runs, not for ONNX
    import torch
    from torch import nn

    from sketchpatch.runtime.onnx_backend import OnnxModel

logger = logging.getLogger(__name__)

# backend="auto": AOT only for generators at least this large. Measured (experiments/speed/
# aot_backend): at the paper's size (11.4 M parameters) the AOT package is 2-3x faster than
# eager in bf16, worth its one-off build of about a minute; at the shipped / demo size
# (0.27 M) a whole stylize call is no faster with it, so the build would never pay off.
AOT_MIN_PARAMETERS = 2_000_000

CALIBRATION_SIZE = 512  # px side of int8 calibration's stroke sheet (calibration_hybrids)
CALIBRATION_SEED = 0


@dataclass
class StylizedImage:
    """A stylized sketch.

    Attributes:
        ink: ``(C, H, W)`` float32 in [0, 1], ink = 1 (C = 1 grey, 3 colour): the input's
            canvas, or cropped to the ink with ``crop=True``.
        result: everything the quilting recorded (grid, traversal, frames, stroke widths).
    """

    ink: np.ndarray
    result: StylizeResult

    def to_array(self) -> np.ndarray:
        """``(H, W)`` (grey) or ``(H, W, 3)`` (colour) uint8, black on white: the pixels of
        :meth:`save`'s PNG."""
        return to_paper(self.ink)

    @property
    def image(self) -> Image.Image:
        """The stylized sketch as a black-on-white PIL image (mode ``L`` or ``RGB``)."""
        return Image.fromarray(self.to_array())

    @property
    def frames(self) -> list[Image.Image]:
        """The padded canvas before quilting and after each wavefront, black on white (the
        frames of the command line's GIF); empty unless stylized with ``frames=True``."""
        canvas = self.result.canvas
        if canvas is None or not self.result.frames:
            return []
        return [Image.fromarray(to_paper(f)) for f in [canvas, *self.result.frames]]

    @property
    def patches(self) -> int:
        """How many patches the generator translated (0 for a sketch without ink)."""
        return self.result.info.translated if self.result.info is not None else 0

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the sketch as an 8-bit black-on-white PNG (atomically, folders created)."""
        io.write_ink(path, self.ink)


class Stylizer:
    """A trained ST generator that restyles whole sketches.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] (ink = +1) to the same shape, e.g. a
            :class:`~sketchpatch.nn.ResnetGenerator`; None with ``onnx_model`` (read from
            ``checkpoint`` on first access of :attr:`generator`).
        meta: the checkpoint's metadata (``channels``, ``patch_size``, ``generator``,
            ``exemplar_stroke_width``, ``style``, ``style_info``); missing keys are taken
            from ``generator`` or left empty.
        seed_patch: ``(C, p, p)`` float32 styled exemplar patch, ink = 1 (for
            ``seed_orientation=True``), or None.
        checkpoint: the file it was read from (AOT packages are cached beside it).
        device: ``"auto"`` (a GPU if there is one), ``"cpu"``, ``"gpu"`` / ``"cuda"``, or a
            ``torch.device`` (``backend="onnx"``: the CPU, kept as the string ``"cpu"``).
        precision: ``"auto"`` (bf16 where native; on ONNX: int8 where the CPU has int8 dot
            products), ``"bf16"``, ``"32"`` or ``"int8"`` (ONNX only, an int8 model,
            :mod:`sketchpatch.runtime.onnx_int8`); None: whatever autocast the caller has
            active (how the command line runs it).
        backend: translator backend, ``"auto"`` (default: ``"aot"`` for generators
            of at least :data:`AOT_MIN_PARAMETERS` parameters, else ``"eager"``; from a
            checkpoint it may pick ``"onnx"``, see :meth:`from_checkpoint`), ``"onnx"`` (ONNX
            Runtime on the CPU, float32, :mod:`sketchpatch.runtime.onnx_backend`; a generator given
            here is exported in memory), ``"eager"``, ``"compile"`` or ``"aot"`` (see
            :func:`~sketchpatch.inference.translator.torch_translator`); None:
            ``$SKETCHPATCH_BACKEND``, else ``"auto"`` (``aot``: a package built once per
            checkpoint and machine, about a minute at the paper's size, then loaded in under
            a second).
        onnx_model: the opened ONNX file of ``backend="onnx"`` (its meta and seed patch are
            the checkpoint's).
        translator: a ready translator, ``(N, C, p, p)`` float32 ink in [0, 1] -> the same,
            used as it is for every sketch instead of one the backend builds (a benchmark's
            own, int8 calibration's recording one); ``generator`` may then be None, and
            ``meta`` must give ``channels``.

    Raises:
        ValueError: an unknown backend, or ``backend="onnx"`` on a GPU.
        ConfigError: ``backend="onnx"`` without ``onnxruntime`` installed.
    """

    def __init__(
        self,
        generator: nn.Module | None,
        meta: Mapping[str, Any] | None = None,
        seed_patch: np.ndarray | None = None,
        *,
        checkpoint: str | os.PathLike[str] | None = None,
        device: str | torch.device = "auto",
        precision: str | None = "auto",
        backend: str | None = None,
        onnx_model: OnnxModel | None = None,
        translator: Translator | None = None,
    ) -> None:
        backend = requested_backend(backend)
        self._given = translator
        if translator is not None:
            backend = "onnx" if onnx_model is not None else "eager"
            if generator is None and onnx_model is None and "channels" not in (meta or {}):
                raise ValueError("Stylizer with a translator alone needs meta['channels']")
        elif generator is None and onnx_model is None:
            raise ValueError("Stylizer needs a generator, an ONNX model or a translator")
        if backend == "auto" and (onnx_model is not None or precision == "int8"):
            backend = "onnx"
        if translator is None:
            _check_int8_backend(str(precision), backend)
        if backend == "auto":  # aot pays off for large generators only (AOT_MIN_PARAMETERS)
            size = sum(p.numel() for p in generator.parameters())
            backend = "aot" if size >= AOT_MIN_PARAMETERS else "eager"
        self._generator = None if generator is None else generator.eval()
        self.meta = dict(meta or (onnx_model.meta if onnx_model is not None else {}))
        if "channels" not in self.meta:
            self.meta["channels"] = _in_channels(generator)
        self.meta.setdefault("patch_size", PATCH_SIZE)
        self.channels, self.patch_size = int(self.meta["channels"]), int(self.meta["patch_size"])
        if seed_patch is None and onnx_model is not None:
            seed_patch = onnx_model.seed_patch
        self.seed_patch = seed_patch if seed_patch is not None and seed_patch.any() else None
        self.checkpoint = None if checkpoint is None else str(checkpoint)
        self.precision, self.backend = precision, backend
        self.device: Any = device  # a translator given: it runs wherever it runs
        if translator is not None:
            pass
        elif backend == "onnx":
            if str(device) != "auto" and device_type(device) != "cpu":
                raise ValueError(f"backend onnx runs on the CPU, not on device {device}")
            if onnx_model is None:  # a generator given here: exported in memory
                from sketchpatch.inference.backend_choice import require_onnxruntime
                from sketchpatch.runtime.onnx_backend import onnx_bytes, open_onnx

                require_onnxruntime()
                data = onnx_bytes(generator, self.meta, self.seed_patch)
                onnx_model = open_onnx(data)
                if onnx_precision(str(precision)) == "int8":
                    from sketchpatch.runtime.onnx_int8 import quantize_bytes

                    hybrids = calibration_hybrids(onnx_model)
                    onnx_model = open_onnx(quantize_bytes(onnx_model, data, hybrids))
            self.device = "cpu"
        else:
            self.device = _device(device)
        self.onnx_model = onnx_model
        # one translator per (device, dtype, batch cap), built on first use: a compiled or
        # AOT one keeps its graphs / package
        # (ONNX: one, under "onnx")
        self._translators: dict[Any, Any] = {}

    # -- loading ---------------------------------------------------------------------------
    @property
    def generator(self) -> nn.Module:
        """The torch generator (read from the checkpoint on first access where an ONNX file
        was loaded instead)."""
        if self._generator is None:
            from sketchpatch.models.checkpoint import load_st_generator

            if self.checkpoint is None:
                raise ValueError("this Stylizer holds an ONNX model only, and no checkpoint")
            self._generator = load_st_generator(self.checkpoint)[0]
        return self._generator

    @classmethod
    def from_checkpoint(
        cls,
        path: str | os.PathLike[str],
        *,
        device: str | torch.device = "auto",
        precision: str | None = "auto",
        backend: str | None = None,
        patches: int | None = None,
        run_precision: str | None = None,
    ) -> Stylizer:
        """The generator of an ST checkpoint (``last.ckpt`` of a training run).

        ``backend="onnx"`` loads the checkpoint's ONNX file (no torch), exporting it once
        first where there is none (:func:`sketchpatch.runtime.onnx_backend.load_or_export`; eager
        torch with a warning where that fails). ``backend="auto"`` takes ONNX on a CPU when
        ``onnxruntime`` is installed and either the precision is float32 or the run is small
        enough that the torch import it saves outweighs its slower patches
        (:func:`sketchpatch.inference.backend_choice.choose_backend`, one INFO line says
        which and why); otherwise as :class:`Stylizer` does.

        Args:
            path: the checkpoint.
            device, precision, backend: see :class:`Stylizer`.
            patches: the run's estimated patch count (``auto``'s choice; None: unknown).
            run_precision: the precision the caller's autocast runs in where ``precision`` is
                None (the command line's ``precision=``), for ``auto``'s choice.

        Raises:
            CheckpointError: missing, unreadable, not an ST checkpoint, or weights that do
                not fit the stored network.
            ConfigError: ``backend="onnx"`` without ``onnxruntime``.
        """
        backend = requested_backend(backend)
        torch_imported = torch_is_imported()
        model, loaded = None, None
        wanted = str(precision if precision is not None else (run_precision or "auto"))
        _check_int8_backend(wanted, backend)
        if backend == "onnx":
            from sketchpatch.inference.backend_choice import require_onnxruntime

            require_onnxruntime()
            model = load_onnx(
                path, precision=onnx_precision(wanted), calibrate=calibration_hybrids
            )
            backend = "onnx" if model is not None else "eager"
        elif backend == "auto":
            model, loaded = auto_onnx(
                path, device, wanted, patches, torch_imported, calibrate=calibration_hybrids
            )
        kwargs = {"checkpoint": path, "device": device, "precision": precision}
        if model is not None:
            return cls(None, model.meta, model.seed_patch, backend="onnx", onnx_model=model,
                       **kwargs)  # fmt: skip
        if loaded is None:
            from sketchpatch.models.checkpoint import load_st_generator

            loaded = load_st_generator(path)
        generator, meta, seed = loaded
        return cls(generator, meta, seed, backend=backend, **kwargs)

    @classmethod
    def from_pretrained(cls, style: str, **kwargs: Any) -> Stylizer:
        """The model shipped for a built-in style (``hatched``, ``beads``, ``double``,
        ``barbed``; see :func:`sketchpatch.assets.shipped_styles`).

        Raises:
            InputError: no model is shipped for ``style`` (the message lists those there are).
        """
        path = shipped_checkpoint(str(style))
        if path is None:
            have = ", ".join(shipped_styles()) or "none"
            raise io.InputError(f"no shipped model for style {style!r} (shipped: {have})")
        return cls.from_checkpoint(path, **kwargs)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write a generator-only checkpoint that :meth:`from_checkpoint` (and the command
        line's ``ckpt=``) reads; loads with ``torch.load(weights_only=True)``."""
        meta = {
            "kind": "st",
            "version": CHECKPOINT_VERSION,
            "exemplar_stroke_width": 0.0,
            "style": "",
            "style_info": {},
            **self.meta,
        }
        if "generator" not in meta:
            raise ValueError("save: meta has no 'generator' (the network's keyword arguments)")
        import torch

        from sketchpatch.models.checkpoint import write_inference_checkpoint

        state = {
            f"generator.{k}": v.detach().cpu() for k, v in self.generator.state_dict().items()
        }
        if self.seed_patch is not None:
            seed = np.clip(np.rint(self.seed_patch * 255), 0, 255).astype(np.uint8)
            state["seed_patch"] = torch.from_numpy(seed)
        write_inference_checkpoint(meta, state, path)

    # -- stylizing -------------------------------------------------------------------------
    @staticmethod
    def settings(
        order: str = "bfs",
        stroke_adjust: int | str = 0,
        seed: int = 0,
        frames: bool = False,
        **settings: Any,
    ) -> QuiltSettings:
        """The :class:`~sketchpatch.inference.sketch.QuiltSettings` of :meth:`stylize`'s
        keyword arguments (``frames`` is ``record_frames``).

        Raises:
            TypeError: an unknown setting (the message lists the known ones).
            ConfigError: a value outside its limit
                (:data:`sketchpatch.inference.limits.LIMITS`, as on the command line).
        """
        known = {f.name for f in fields(QuiltSettings)} - {"record_frames"}
        unknown = sorted(set(settings) - known)
        if unknown:
            raise TypeError(
                f"unknown setting(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
            )
        return QuiltSettings(
            order=order, stroke_adjust=stroke_adjust, seed=seed, record_frames=frames, **settings
        )

    def stylize(
        self,
        image: ImageInput,
        order: str = "bfs",
        stroke_adjust: int | str = 0,
        seed: int = 0,
        frames: bool = False,
        max_pixels: int = io.DEFAULT_MAX_PIXELS,
        **settings: Any,
    ) -> StylizedImage:
        """Restyle a whole black-on-white sketch.

        Args:
            image: an image file (PNG, JPEG, ..., SVG with the ``svg`` extra), a PIL image, or
                an array ``(H, W)`` / ``(H, W, 3)`` (``(H, W, 4)``: alpha on white), uint8 in
                0..255 or float in [0, 1], black on white. Read as the command line reads
                files: grey from colour by luminance for a grey model, white-on-black
                flipped.
            order: one of :data:`sketchpatch.quilting.orders.ORDERS` (``"bfs"``: the paper).
            stroke_adjust: ``"auto"`` (match the training stroke width) or N dilation (> 0) /
                erosion (< 0) steps.
            seed: seed of the traversal's random roots.
            frames: keep the canvas after each wavefront (:attr:`StylizedImage.frames`).
            max_pixels: largest allowed ``width * height`` of the image (the command line's
                ``max_pixels``).
            **settings: any other :class:`~sketchpatch.inference.sketch.QuiltSettings` field
                (``overlap``, ``pad``, ``margins``, ``clean_detached``, ``crop``, ...).

        Returns:
            A :class:`StylizedImage` (``.image`` PIL, ``.to_array()`` uint8, ``.save(path)``),
            black on white, on the input's canvas unless ``crop=True``.

        Raises:
            InputError: an unreadable file, an image of an unusable type or shape, or one
                larger than ``max_pixels``.
            TypeError: an unknown setting.
            ConfigError: a value outside its limit (:data:`sketchpatch.inference.limits.LIMITS`,
                the command line's check), or an overlap above half the model's patch size.
        """
        quilt = self.settings(order, stroke_adjust, seed, frames, **settings)
        quilt.check_patch(self.patch_size)
        check_option("max_pixels", max_pixels)
        ink = io.read_image(image, self.channels, max_pixels)
        result = self.stylize_ink(ink, quilt)
        return StylizedImage(ink=result.styled, result=result)

    def stylize_ink(
        self,
        ink: np.ndarray,
        settings: QuiltSettings,
        device: torch.device | str | None = None,
    ) -> StylizeResult:
        """Restyle an ink image: the per-sketch step of :meth:`stylize` and of the command line.

        Args:
            ink: ``(C, H, W)`` float32 in [0, 1], ink = 1, C = the model's channels.
            settings: cutting, ordering and stitching settings.
            device: where to run (None: the stylizer's device; ``backend="onnx"``: the CPU).

        Returns:
            The :class:`~sketchpatch.inference.sketch.StylizeResult` (``styled`` is ink = 1).

        Raises:
            ValueError: ink of the wrong shape, or a device the backend cannot run on.
            ConfigError: an overlap above half the model's patch size.
        """
        if ink.ndim != 3 or ink.shape[0] != self.channels:
            raise ValueError(f"ink must be ({self.channels}, H, W), not {ink.shape}")
        translate = self.translator(device, settings.max_batch, settings.context)
        width = float(self.meta.get("exemplar_stroke_width", 0.0))
        return stylize_array(
            ink,
            translate,
            settings,
            self.patch_size,
            width,
            seed_patch=self.seed_patch,
            gate_reach=self.gate_reach,
        )

    @property
    def gate_reach(self) -> int:
        """The generator's reach gate, px (``meta["generator"]["reach"]``; 0: none or unknown)."""
        return int(self.meta.get("generator", {}).get("reach", 0) or 0)

    def translator(
        self,
        device: torch.device | str | None = None,
        max_batch: int = MAX_BATCH,
        context: int = 0,
    ) -> Translator:
        """The batch translator this engine quilts with: ``(N, C, s, s)`` float32 ink in
        [0, 1] -> the same, ``s = p + 2 * context`` (the one given as ``translator=``, the
        ONNX model's, or a torch one for ``device`` in the stylizer's backend and precision,
        built once and cached); for methods that cut sketches their own way (the patch
        baselines).

        Raises:
            ValueError: a device the backend cannot run on.
        """
        if self._given is not None:
            return self._given
        if self.onnx_model is not None:
            if device is not None and device_type(device) != "cpu":
                raise ValueError(f"backend onnx runs on the CPU, not on device {device}")
            return self._onnx_translator()
        import torch

        device = self.device if device is None else torch.device(device)
        return self._translator(device, self._autocast_dtype(device), max_batch, context)

    def _onnx_translator(self) -> Any:
        if "onnx" not in self._translators:
            self._translators.clear()
            self._translators["onnx"] = self.onnx_model.translator()
        return self._translators["onnx"]

    def _autocast_dtype(self, device: torch.device) -> torch.dtype | None:
        import torch

        if self.precision is None:
            if torch.is_autocast_enabled(device.type):
                return torch.get_autocast_dtype(device.type)
            return None
        bf16 = inference_precision(self.precision, device.type) == "bf16"
        return torch.bfloat16 if bf16 else None

    def _translator(
        self, device: torch.device, dtype: torch.dtype | None, max_batch: int, context: int = 0
    ) -> Any:
        from sketchpatch.inference.translator import torch_translator

        key = (device, dtype, max_batch, context)
        if key not in self._translators:
            self._translators.clear()
            aot_cache = None
            backend = self.backend  # torch_translator runs a bf16 request eager
            if backend == "aot":
                from sketchpatch.runtime.aot_backend import cache_dir_for

                aot_cache = cache_dir_for(self.checkpoint)
            self._translators[key] = torch_translator(
                self.generator,
                device,
                autocast_dtype=dtype,
                channels_last=backend != "eager",
                max_batch=max_batch,
                backend=backend,
                aot_cache=aot_cache,
                aot_key=str(self.meta.get("style") or "st"),
                patch_size=self.patch_size + 2 * context,  # an AOT package's input side
            )
        return self._translators[key]


def calibration_hybrids(model: OnnxModel) -> np.ndarray:
    """The hybrids an int8 model is calibrated on: those ``model`` (an opened float32 ONNX
    model) translates while this engine stylizes a procedural stroke sheet (BFS, default
    settings), so the quantizer's activation ranges are those of real stylization
    (:func:`sketchpatch.runtime.onnx_int8.quantize_bytes` takes them as an argument).

    Returns:
        ``(N, C, s, s)`` float32 ink in [0, 1] (``s``: the patch side with the default
        ring, ``grid.context``), N a multiple of
        :data:`~sketchpatch.runtime.onnx_int8.CALIBRATION_BATCH`.

    Raises:
        QuantizeError: the sheet gave fewer hybrids than one calibration batch.
    """
    from sketchpatch.data.procedural.library import plain_exemplar
    from sketchpatch.runtime.onnx_int8 import CALIBRATION_BATCH, QuantizeError

    channels, patch = int(model.meta["channels"]), int(model.meta["patch_size"])
    width = float(model.meta.get("exemplar_stroke_width") or 6.0)
    sheet = plain_exemplar(CALIBRATION_SIZE, width, CALIBRATION_SEED)
    sheet = np.repeat(sheet, channels, axis=0)
    seen: list[np.ndarray] = []
    translate = model.translator()

    def recording(hybrids: np.ndarray) -> np.ndarray:
        seen.append(np.array(hybrids, np.float32))
        return translate(hybrids)

    meta = {**model.meta, "exemplar_stroke_width": width}
    engine = Stylizer(None, meta, onnx_model=model, translator=recording)
    engine.stylize_ink(sheet, QuiltSettings())
    hybrids = np.concatenate(seen) if seen else np.zeros((0, channels, patch, patch), np.float32)
    usable = len(hybrids) // CALIBRATION_BATCH * CALIBRATION_BATCH
    if usable == 0:
        raise QuantizeError("the calibration sheet gave too few patches")
    return hybrids[:usable]


def _check_int8_backend(precision: str, backend: str) -> None:
    """Raise ValueError for ``precision="int8"`` on a torch backend (``auto`` becomes onnx)."""
    if precision == "int8" and backend not in ("auto", "onnx"):
        raise ValueError(f"precision int8 runs on backend onnx, not {backend}")


def _in_channels(generator: nn.Module) -> int:
    from torch import nn

    return next(m for m in generator.modules() if isinstance(m, nn.Conv2d)).in_channels


def _device(device: str | torch.device) -> torch.device:
    """``device`` as a ``torch.device``.

    Raises:
        ValueError: a GPU that torch cannot use here
            (:func:`sketchpatch.runtime.device.missing_gpu`).
    """
    import torch

    from sketchpatch.runtime.device import missing_gpu

    problem = missing_gpu(device)
    if problem:
        raise ValueError(f"device {device}: {problem}; use device='auto' or 'cpu'")
    if isinstance(device, torch.device):
        return device
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device("cuda" if device in ("gpu", "cuda") else device)
