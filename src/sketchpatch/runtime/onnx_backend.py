"""ONNX Runtime translator: an ST checkpoint's generator exported once to ONNX, run without torch.

Importing torch takes about 1.4 s, more than a whole small stylization. An ONNX file holds
the generator *and* everything the stylizer reads from the checkpoint (the ``sketchpatch``
metadata as JSON, the orientation seed patch, the parameter and FLOP counts) in its
``metadata_props``, so a process that finds one runs with ``onnxruntime`` alone.

The graph maps ink to ink: ``(N, C, p, p)`` float32 in [0, 1] (ink = 1) in, the same out
(the [-1, 1] network range is converted inside, as :mod:`sketchpatch.imaging.ink` does), float32
throughout (opset 17, a dynamic batch dimension).

One file per checkpoint, named after a hash of the checkpoint file's bytes (so a changed
checkpoint gets a new file and a stale one is never used) and built once, with torch and the
``onnx`` package: into ``.sketchpatch-onnx/`` beside the checkpoint when that folder is
writable, else into the user cache (:mod:`sketchpatch.runtime.cache_dirs`). ``<stem>.onnx`` right
beside ``<stem>.ckpt`` is used too when it records the same hash: how the shipped models
come with theirs (:func:`export_checkpoint_onnx`).

An int8 variant (``precision="int8"``, :mod:`sketchpatch.runtime.onnx_int8`) is quantized from the
float32 file once and cached the same way, as ``<stem>.int8.onnx`` beside the checkpoint or
``<stem>-<hash>-r<recipe>-int8.onnx`` in the cache folders.
"""

from __future__ import annotations

import base64
import hashlib
import json
import logging
import os
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sketchpatch.models.checkpoint import CheckpointError
from sketchpatch.runtime import cache_dirs

# "int8" for a quantized file (absent: float32), and the weight format of an int8 file
from sketchpatch.runtime.onnx_int8 import FORMAT_KEY, INT8_FORMAT, PRECISION_KEY

if TYPE_CHECKING:
    from torch import nn

    from sketchpatch.quilting.quilt import Translator

logger = logging.getLogger(__name__)

# the calibration hybrids of an opened float32 model: (N, C, p, p) float32 ink in [0, 1]
Calibrate = Callable[["OnnxModel"], np.ndarray]

# Bump when the export recipe changes: old files then stop matching. 2: the patch's height
# and width are dynamic too (a window with ``context`` px of canvas around it). 3: the reach
# gate is a disc (``nn.generators.disc_max``), not a square.
RECIPE_VERSION = 3
DYNAMIC_AXES = {0: "n", 2: "h", 3: "w"}  # batch, height and width of input and output
OPSET = 17
SUFFIX = ".onnx"
INPUT, OUTPUT = "ink", "styled"
META_KEY = "sketchpatch.meta"  # the checkpoint's ``sketchpatch`` dict, JSON
SEED_KEY = "sketchpatch.seed_patch"  # {"shape": [C, p, p], "uint8": base64}
DIGEST_KEY = "sketchpatch.checkpoint_blake2b"  # hash of the checkpoint file's bytes
RECIPE_KEY = "sketchpatch.recipe"
PARAMETERS_KEY = "sketchpatch.parameters"
FLOPS_KEY = "sketchpatch.flops_per_patch"  # forward FLOPs of one patch (2 per multiply-add)
ONNX_PRECISIONS = ("32", "int8")


class OnnxExportError(RuntimeError):
    """The generator could not be exported (no ``onnx`` package, an exporter error, no
    writable cache folder)."""


def checkpoint_digest(path: str | os.PathLike[str]) -> str:
    """Hex blake2b digest (16 bytes) of a file's bytes."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def onnx_file_name(checkpoint: str | os.PathLike[str], digest: str, precision: str = "32") -> str:
    """``<checkpoint stem>-<digest>-r<recipe>[-int8].onnx``: the cache file of a checkpoint."""
    stem = "".join(c if c.isalnum() or c in "-_." else "_" for c in Path(checkpoint).stem)
    tail = "" if precision == "32" else f"-{precision}"
    return f"{stem or 'generator'}-{digest}-r{RECIPE_VERSION}{tail}{SUFFIX}"


def beside_name(checkpoint: Path, precision: str = "32") -> Path:
    """``<stem>.onnx`` / ``<stem>.int8.onnx`` beside ``checkpoint`` (the shipped files)."""
    tail = "" if precision == "32" else f".{precision}"
    return checkpoint.with_name(checkpoint.stem + tail + SUFFIX)


def cache_dir_for(checkpoint: str | os.PathLike[str] | None) -> Path:
    """``<checkpoint's folder>/.sketchpatch-onnx`` when writable, else the user cache."""
    return cache_dirs.cache_dir_for(checkpoint, "onnx")


# -- reading ----------------------------------------------------------------------------------
@dataclass
class OnnxModel:
    """An exported generator opened in ONNX Runtime, with what its file records.

    Attributes:
        session: the ``onnxruntime.InferenceSession`` (CPU).
        meta: the checkpoint's ``sketchpatch`` metadata.
        seed_patch: ``(C, p, p)`` float32 ink in [0, 1] (all zero: the checkpoint had none).
        checkpoint_digest: hash of the checkpoint it was exported from ("" where unknown).
        parameters: the generator's parameter count.
        flops_per_patch: forward FLOPs of one patch (2 per multiply-add).
        path: the file, or None for an in-memory export.
        precision: ``"32"`` or ``"int8"`` (a quantized file, :mod:`sketchpatch.runtime.onnx_int8`).
    """

    session: Any
    meta: dict[str, Any]
    seed_patch: np.ndarray
    checkpoint_digest: str
    parameters: int
    flops_per_patch: int
    path: Path | None = None
    precision: str = "32"

    def translator(self) -> Translator:
        """``translate(hybrids (N, C, s, s) float32 ink in [0, 1]) -> same shape and range``
        (``s``: the patch side, plus twice the ring of ``grid.context``)."""
        run = self.session.run

        def translate(hybrids: np.ndarray) -> np.ndarray:
            x = np.ascontiguousarray(hybrids, dtype=np.float32)
            if len(x) == 0:
                return x.copy()
            return run([OUTPUT], {INPUT: x})[0]

        return translate


def session_threads() -> int:
    """ONNX Runtime's intra-op threads: ``$OMP_NUM_THREADS`` as torch reads it, else 0
    (ONNX Runtime's default, one per physical core)."""
    try:
        return max(0, int(os.environ.get("OMP_NUM_THREADS", "0")))
    except ValueError:
        return 0


def open_onnx(source: str | os.PathLike[str] | bytes, threads: int | None = None) -> OnnxModel:
    """Open an ONNX file of :func:`export_onnx` (or its bytes) in ONNX Runtime, no torch.

    Args:
        source: the file, or the serialized model.
        threads: intra-op threads (None: :func:`session_threads`).

    Raises:
        ValueError: not a readable ONNX model, or one without sketchpatch metadata.
    """
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = session_threads() if threads is None else threads
    options.inter_op_num_threads = 1
    options.log_severity_level = 3  # errors only
    where = source if isinstance(source, bytes) else str(source)
    try:
        session = ort.InferenceSession(
            where, sess_options=options, providers=["CPUExecutionProvider"]
        )
    except Exception as err:  # noqa: BLE001 - ONNX Runtime raises its own exception types
        raise ValueError(f"not a loadable ONNX model ({str(err).splitlines()[0][:160]})") from None
    props = session.get_modelmeta().custom_metadata_map
    if META_KEY not in props or SEED_KEY not in props:
        raise ValueError("an ONNX model without sketchpatch metadata")
    seed = json.loads(props[SEED_KEY])
    raw = np.frombuffer(base64.b64decode(seed["uint8"]), np.uint8)
    return OnnxModel(
        session=session,
        meta=json.loads(props[META_KEY]),
        seed_patch=raw.reshape(seed["shape"]).astype(np.float32) / 255.0,
        checkpoint_digest=props.get(DIGEST_KEY, ""),
        parameters=int(props.get(PARAMETERS_KEY, 0)),
        flops_per_patch=int(props.get(FLOPS_KEY, 0)),
        path=None if isinstance(source, bytes) else Path(source),
        precision=props.get(PRECISION_KEY, "32"),
    )


def candidates(checkpoint: Path, digest: str, precision: str = "32") -> list[Path]:
    """Where the ONNX file of ``checkpoint`` may be: ``<stem>.onnx`` (``<stem>.int8.onnx``)
    beside it (shipped models), its cache folder, the user cache."""
    name = onnx_file_name(checkpoint, digest, precision)
    paths = [beside_name(checkpoint, precision), cache_dir_for(checkpoint) / name]
    paths.append(cache_dirs.user_cache_dir("onnx") / name)
    return list(dict.fromkeys(paths))


def load_cached(
    checkpoint: str | os.PathLike[str], digest: str | None = None, precision: str = "32"
) -> OnnxModel | None:
    """The ONNX file exported from exactly this checkpoint file (``precision``: float32
    ``"32"`` or ``"int8"``), opened; None where there is none (a file of another hash, recipe
    or precision, or an unreadable one, is skipped). No torch.

    Raises:
        CheckpointError: the checkpoint does not exist.
    """
    checkpoint = Path(checkpoint)
    if not checkpoint.is_file():
        raise CheckpointError(f"{checkpoint}: checkpoint not found")
    digest = digest or checkpoint_digest(checkpoint)
    for path in candidates(checkpoint, digest, precision):
        if not path.is_file():
            continue
        try:
            model = open_onnx(path)
        except ValueError as err:
            logger.warning("ONNX file %s skipped: %s", path, err)
            continue
        fits = model.checkpoint_digest == digest and model.precision == precision
        if fits and precision == "int8" and _int8_format(model) != INT8_FORMAT:
            logger.info("int8 file %s skipped: full-range weights (re-quantizing)", path)
            continue
        if fits and _recipe(model) == RECIPE_VERSION:
            logger.info("ONNX file loaded: %s", path)
            return model
    return None


def _int8_format(model: OnnxModel) -> str:
    """The weight format of an int8 file (``""`` for files quantized before it was recorded:
    full-range weights, which saturate on CPUs without VNNI)."""
    return model.session.get_modelmeta().custom_metadata_map.get(FORMAT_KEY, "")


def _recipe(model: OnnxModel) -> int:
    props = model.session.get_modelmeta().custom_metadata_map
    return int(props.get(RECIPE_KEY, -1))


def load_or_export(
    checkpoint: str | os.PathLike[str],
    loaded: tuple[Any, dict[str, Any], Any] | None = None,
    precision: str = "32",
    calibrate: Calibrate | None = None,
) -> OnnxModel:
    """The ONNX model of an ST checkpoint: its cached file (no torch), exported first if none
    matches (torch and ``onnx`` needed, once per checkpoint); ``precision="int8"``: the
    int8 file, quantized once from the float32 one (no torch where that one exists).

    Args:
        checkpoint: the ST checkpoint.
        loaded: its ``load_st_generator`` result where the caller has it already.
        precision: ``"32"`` or ``"int8"``.
        calibrate: for an int8 file not yet cached, the calibration hybrids of the float32
            model (:func:`sketchpatch.inference.stylizer.calibration_hybrids`).

    Raises:
        CheckpointError: missing, unreadable or not an ST checkpoint.
        OnnxExportError: the export (or the int8 quantization) failed, or an int8 file is
            to be built without ``calibrate``.
    """
    checkpoint = Path(checkpoint)
    digest = checkpoint_digest(checkpoint) if checkpoint.is_file() else ""
    model = load_cached(checkpoint, digest or None, precision)
    if model is not None:
        return model
    if precision == "int8":
        data = int8_bytes(load_or_export(checkpoint, loaded), calibrate)
    else:
        from sketchpatch.models.checkpoint import load_st_generator

        generator, meta, seed = loaded or load_st_generator(checkpoint)
        logger.info("exporting %s to ONNX (once per checkpoint)", checkpoint)
        data = onnx_bytes(generator, meta, seed, checkpoint_digest=digest)
    name = onnx_file_name(checkpoint, digest, precision)
    for folder in dict.fromkeys([cache_dir_for(checkpoint), cache_dirs.user_cache_dir("onnx")]):
        try:
            path = _write_atomic(folder / name, data)
        except OSError as err:
            logger.warning("cannot write the ONNX file into %s (%s)", folder, err)
            continue
        return open_onnx(path)
    raise OnnxExportError(f"{checkpoint}: no writable folder for its ONNX file")


def int8_bytes(model: OnnxModel, calibrate: Calibrate | None) -> bytes:
    """The serialized int8 model of an opened float32 one (:mod:`sketchpatch.runtime.onnx_int8`),
    calibrated on ``calibrate(model)``.

    Raises:
        OnnxExportError: quantization failed, no ``calibrate``, or ``model`` has no file.
    """
    from sketchpatch.runtime.onnx_int8 import QuantizeError, quantize_bytes

    if model.path is None:
        raise OnnxExportError("an in-memory ONNX model: quantize its bytes with quantize_bytes")
    if calibrate is None:
        raise OnnxExportError(
            "building an int8 file needs calibration hybrids (calibrate=, e.g. "
            "sketchpatch.inference.stylizer.calibration_hybrids)"
        )
    try:
        return quantize_bytes(model, model.path.read_bytes(), calibrate(model))
    except QuantizeError as err:
        raise OnnxExportError(str(err)) from None


# -- writing (torch) --------------------------------------------------------------------------
def onnx_bytes(
    generator: nn.Module,
    meta: Mapping[str, Any],
    seed_patch: np.ndarray | None = None,
    *,
    checkpoint_digest: str = "",
) -> bytes:
    """Export ``generator`` as a serialized ONNX model, ink to ink, with the metadata.

    Args:
        generator: maps ``(N, C, p, p)`` in [-1, 1] (ink = +1) to the same shape (copied).
        meta: the checkpoint's ``sketchpatch`` dict (``channels``, ``patch_size``, ...).
        seed_patch: ``(C, p, p)`` ink in [0, 1] (float) or 0..255 (uint8), or None.
        checkpoint_digest: :func:`checkpoint_digest` of the checkpoint file ("" for none).

    Raises:
        OnnxExportError: no ``onnx`` package, or the exporter failed.
    """
    import copy
    import io

    import torch

    from sketchpatch.imaging.ink import from_net, to_net
    from sketchpatch.runtime.perf import model_flops

    try:
        import onnx
    except ImportError as err:
        raise OnnxExportError(f"exporting to ONNX needs the onnx package ({err})") from None

    class InkForward(torch.nn.Module):
        """The generator between ink images: [0, 1] in, [0, 1] out."""

        def __init__(self, net: nn.Module) -> None:
            super().__init__()
            self.net = net

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            return from_net(self.net(to_net(x)))

    net = copy.deepcopy(generator).float().cpu().eval()
    channels, patch = int(meta["channels"]), int(meta["patch_size"])
    example = torch.zeros(2, channels, patch, patch)
    buffer = io.BytesIO()
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the exporter's deprecation notes
            torch.onnx.export(
                InkForward(net).eval(),
                (example,),
                buffer,
                dynamo=False,
                input_names=[INPUT],
                output_names=[OUTPUT],
                dynamic_axes={INPUT: DYNAMIC_AXES, OUTPUT: DYNAMIC_AXES},
                opset_version=OPSET,
            )
    except Exception as err:  # noqa: BLE001 - the exporter raises many kinds
        raise OnnxExportError(f"ONNX export failed ({str(err).splitlines()[0][:160]})") from None
    if seed_patch is None:
        seed = np.zeros((channels, patch, patch), np.uint8)
    elif seed_patch.dtype == np.uint8:
        seed = np.ascontiguousarray(seed_patch)
    else:
        seed = np.clip(np.rint(np.asarray(seed_patch) * 255), 0, 255).astype(np.uint8)
    props = {
        META_KEY: json.dumps(dict(meta), sort_keys=True, default=str),
        SEED_KEY: json.dumps(
            {"shape": list(seed.shape), "uint8": base64.b64encode(seed.tobytes()).decode()}
        ),
        DIGEST_KEY: checkpoint_digest,
        RECIPE_KEY: str(RECIPE_VERSION),
        PARAMETERS_KEY: str(sum(p.numel() for p in net.parameters())),
        FLOPS_KEY: str(model_flops(net, example[:1])),
    }
    model = onnx.load_from_string(buffer.getvalue())
    store_float16_where_exact(model)
    for key, value in props.items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, value
    model.producer_name = "sketchpatch"
    model.doc_string = "sketchpatch ST generator: ink (N, C, p, p) in [0, 1] -> styled ink"
    return model.SerializeToString()


def store_float16_where_exact(model: Any) -> int:
    """Store each float32 initializer that float16 holds exactly (the weights of a model
    saved in float16, as the larger shipped ones are) as float16, cast back to float32 by a
    ``Cast`` node that ONNX Runtime folds when it opens the file: half the file, the same
    numbers. Changes ``model`` (an ``onnx.ModelProto``) in place; returns how many."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    graph, casts, done = model.graph, [], 0
    for init in graph.initializer:
        if init.data_type != TensorProto.FLOAT:
            continue
        values = numpy_helper.to_array(init)
        half = values.astype(np.float16)
        if values.size < 16 or not np.array_equal(half.astype(np.float32), values):
            continue
        name = init.name
        init.CopyFrom(numpy_helper.from_array(half, f"{name}__float16"))
        casts.append(helper.make_node("Cast", [init.name], [name], to=TensorProto.FLOAT))
        done += 1
    for node in reversed(casts):  # before every node that reads the weights
        graph.node.insert(0, node)
    if done:
        onnx.checker.check_model(model)
    return done


def _write_atomic(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through :func:`sketchpatch.runtime.files.atomic_path`."""
    from sketchpatch.runtime.files import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path


def export_onnx(
    generator: nn.Module,
    meta: Mapping[str, Any],
    seed_patch: np.ndarray | None,
    path: str | os.PathLike[str],
    *,
    checkpoint_digest: str = "",
) -> Path:
    """Write :func:`onnx_bytes` to ``path`` atomically; returns ``path``."""
    start = time.perf_counter()
    data = onnx_bytes(generator, meta, seed_patch, checkpoint_digest=checkpoint_digest)
    path = _write_atomic(Path(path), data)
    logger.info("ONNX file written in %.1f s: %s", time.perf_counter() - start, path)
    return path


def export_checkpoint_onnx(
    checkpoint: str | os.PathLike[str],
    dst: str | os.PathLike[str] | None = None,
    precision: str = "32",
    calibrate: Calibrate | None = None,
) -> Path:
    """Export an ST checkpoint's generator to ``dst`` (default :func:`beside_name`, where
    :func:`load_cached` looks first): how the shipped models get their ONNX files.
    ``precision="int8"`` quantizes the checkpoint's float32 file (:func:`load_cached`;
    exported beside it first where there is none), calibrated on ``calibrate(model)``.

    Raises:
        CheckpointError: not a readable ST checkpoint.
        OnnxExportError: the export failed.
    """
    checkpoint = Path(checkpoint)
    target = beside_name(checkpoint, precision) if dst is None else Path(dst)
    if precision == "int8":  # from the float32 file of this checkpoint (exported if none)
        source = load_cached(checkpoint) or open_onnx(export_checkpoint_onnx(checkpoint))
        return _write_atomic(target, int8_bytes(source, calibrate))
    from sketchpatch.models.checkpoint import load_st_generator

    generator, meta, seed = load_st_generator(checkpoint)
    return export_onnx(
        generator, meta, seed, target, checkpoint_digest=checkpoint_digest(checkpoint)
    )
