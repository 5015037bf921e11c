"""Int8 ONNX models: an exported generator quantized once, for CPUs with int8 dot products.

On a CPU with int8 dot-product instructions (AVX-512 VNNI, AVX-VNNI, AMX int8) ONNX Runtime's
quantized convolutions run about twice as fast as its float32 ones, as fast as torch's bf16
autocast on an AMX CPU, and a process that uses them still never imports torch
(``experiments/speed/int8_onnx``). The file is the float32 export of
:mod:`sketchpatch.onnx_backend` with static int8 quantization (ONNX Runtime's
``quantize_static``: the convolutions only, per-channel int8 weights, uint8 activations,
MinMax ranges; the residual additions and normalizations stay float32): its activation ranges
are calibrated on the hybrids the float32 model itself translates while
stylizing a procedural stroke sheet drawn at the model's training stroke width, so no data
set is needed and the same checkpoint always gives the same file. Measured on the shipped
models (house and cat sketches): a whole stylization keeps its ground-truth SSIM within 0.003
of float32's and its SSIM to the float32 output is 0.99 (double) to 0.92 (hatched: the hatching's
phase drifts along the BFS order, as it would from any small change); bf16 autocast keeps
0.987-0.9997. ``tests/test_onnx_int8.py`` holds the tolerance.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

logger = logging.getLogger(__name__)

CALIBRATION_SIZE = 512  # px side of the calibration sheet
CALIBRATION_BATCH = 32
CALIBRATION_SEED = 0
PRECISION_KEY = "sketchpatch.precision"  # "int8" in a quantized file's metadata


class QuantizeError(RuntimeError):
    """The int8 model could not be built (no quantization tools, a quantizer error)."""


def calibration_hybrids(model: Any) -> np.ndarray:
    """The hybrids ``model`` (an opened float32 :class:`~sketchpatch.onnx_backend.OnnxModel`)
    translates while stylizing the calibration sheet (BFS, default
    settings): ``(N, C, p, p)`` float32 ink in [0, 1], N a multiple of the calibration batch."""
    from sketchpatch.data.procedural.library import plain_exemplar
    from sketchpatch.inference.sketch import QuiltSettings, stylize_array

    channels, patch = int(model.meta["channels"]), int(model.meta["patch_size"])
    width = float(model.meta.get("exemplar_stroke_width") or 6.0)
    sheet = plain_exemplar(CALIBRATION_SIZE, width, CALIBRATION_SEED)
    sheet = np.repeat(sheet, channels, axis=0)
    seen: list[np.ndarray] = []
    translate = model.translator()

    def recording(hybrids: np.ndarray) -> np.ndarray:
        seen.append(np.array(hybrids, np.float32))
        return translate(hybrids)

    seed = model.seed_patch if model.seed_patch.any() else None
    stylize_array(sheet, recording, QuiltSettings(), patch, width, seed_patch=seed)
    hybrids = np.concatenate(seen) if seen else np.zeros((0, channels, patch, patch), np.float32)
    usable = len(hybrids) // CALIBRATION_BATCH * CALIBRATION_BATCH
    if usable == 0:
        raise QuantizeError("the calibration sheet gave too few patches")
    return hybrids[:usable]


def quantize_bytes(model: Any, source: bytes) -> bytes:
    """The int8 model of a float32 export: ``source`` (the bytes of ``model``'s file),
    quantized with ranges calibrated by :func:`calibration_hybrids`, with ``model``'s
    metadata and ``sketchpatch.precision = int8``.

    Raises:
        QuantizeError: ``onnxruntime.quantization`` is missing or fails.
    """
    try:
        import onnx
        from onnxruntime.quantization import (
            CalibrationDataReader,
            CalibrationMethod,
            QuantFormat,
            QuantType,
            quantize_static,
        )
        from onnxruntime.quantization.shape_inference import quant_pre_process
    except ImportError as err:
        raise QuantizeError(
            f"int8 models need onnx and onnxruntime.quantization ({err})"
        ) from None
    start = time.perf_counter()
    hybrids = calibration_hybrids(model)
    name = model.session.get_inputs()[0].name

    class Batches(CalibrationDataReader):
        def __init__(self) -> None:
            self.batches = iter(np.split(hybrids, len(hybrids) // CALIBRATION_BATCH))

        def get_next(self) -> dict[str, np.ndarray] | None:
            batch = next(self.batches, None)
            return None if batch is None else {name: batch}

    props = dict(model.session.get_modelmeta().custom_metadata_map)
    props[PRECISION_KEY] = "int8"
    with tempfile.TemporaryDirectory(prefix="sketchpatch-int8-") as tmp:
        plain, prepared, quantized = (Path(tmp) / n for n in ("f.onnx", "p.onnx", "q.onnx"))
        plain.write_bytes(source)
        try:
            # folds the float16 weight casts, so the quantizer sees plain weights
            quant_pre_process(str(plain), str(prepared), skip_symbolic_shape=True)
            quantize_static(
                str(prepared),
                str(quantized),
                Batches(),
                quant_format=QuantFormat.QOperator,
                activation_type=QuantType.QUInt8,
                weight_type=QuantType.QInt8,
                per_channel=True,
                calibrate_method=CalibrationMethod.MinMax,
                op_types_to_quantize=["Conv"],  # additions stay float32: the residual stream
            )
        except Exception as err:  # noqa: BLE001 - the quantizer raises many kinds
            detail = str(err).splitlines()[0][:160] if str(err) else type(err).__name__
            raise QuantizeError(f"int8 quantization failed ({detail})") from None
        result = onnx.load(str(quantized))
    del result.metadata_props[:]
    for key, value in props.items():
        entry = result.metadata_props.add()
        entry.key, entry.value = key, value
    result.producer_name = "sketchpatch"
    logger.info(
        "int8 model quantized in %.1f s (%d calibration hybrids)",
        time.perf_counter() - start,
        len(hybrids),
    )
    return result.SerializeToString()
