"""Int8 ONNX models: an exported generator quantized once, for CPUs with int8 dot products.

On a CPU with int8 dot-product instructions (AVX-512 VNNI, AVX-VNNI, AMX int8) ONNX Runtime's
quantized convolutions run about twice as fast as its float32 ones, as fast as torch's bf16
autocast on an AMX CPU, and a process that uses them still never imports torch
(``experiments/speed/int8_onnx``). The file is the float32 export of
:mod:`sketchpatch.runtime.onnx_backend` with static int8 quantization (ONNX Runtime's
``quantize_static``: the convolutions only, per-channel 7-bit weights in int8, uint8
activations, MinMax ranges; the residual additions, the normalizations and the one-channel
output convolution stay float32, the last for about 1 % of the FLOPs: quantizing it cost the
shipped ``hatched`` 0.012 of ground-truth SSIM on the house sketch, 0.0075 without): its
activation ranges are calibrated on the hybrids the float32 model itself translates while
stylizing a procedural stroke sheet drawn at the model's training stroke width, so no data
set is needed and the same checkpoint always gives the same file. Measured on the shipped
models (house sketch): a whole stylization keeps its ground-truth SSIM within 0.003 (double)
to 0.0075 (hatched) of float32's and its SSIM to the float32 output is 0.99 (double) to 0.94
(hatched: the hatching's phase drifts along the BFS order, as it would from any small
change); bf16 autocast keeps 0.987-0.9997. ``tests/test_onnx_int8.py`` holds the tolerance.

Why 7-bit weights: x86 CPUs without int8 dot products (AVX2 and AVX-512 without VNNI) multiply
uint8 activations by int8 weights with ``vpmaddubsw``, which adds each pair of adjacent
products in a saturating int16. With full-range weights (|w| <= 127) a pair of large weights
on full-ink activations (255) reaches 2 x 255 x 127 = 64770 and is clipped to 32767: on an
AMD EPYC (AVX2) the shipped ``double`` file lost ground-truth SSIM 0.910 -> 0.889. Weights
limited to |w| <= 64 (``reduce_range``) bound every pair by 2 x 255 x 64 = 32640 < 32767, so
the same file gives the same result on every x86 CPU; :func:`worst_pair_sum` checks a file
for that bound and :func:`saturating_pair_dot` reproduces the instruction in numpy.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

logger = logging.getLogger(__name__)

CALIBRATION_BATCH = 32
PRECISION_KEY = "sketchpatch.precision"  # "int8" in a quantized file's metadata
FORMAT_KEY = "sketchpatch.int8_format"  # how the weights were quantized (see INT8_FORMAT)
# uint8 activations x int8 weights limited to 7 bits (|w| <= 64): no int16 pair overflow
INT8_FORMAT = "u8s7"
INT16_MAX = 32767
UINT8_MAX = 255


class QuantizeError(RuntimeError):
    """The int8 model could not be built (no quantization tools, a quantizer error)."""


def quantize_bytes(
    model: Any,
    source: bytes,
    hybrids: np.ndarray,
    reduce_range: bool = True,
    float_output: bool = True,
) -> bytes:
    """The int8 model of a float32 export: ``source`` (the bytes of ``model``'s file),
    quantized with ranges calibrated on ``hybrids`` (``(N, C, p, p)`` float32 ink in [0, 1],
    N a multiple of :data:`CALIBRATION_BATCH`: what the model translates while stylizing,
    :func:`sketchpatch.inference.stylizer.calibration_hybrids`), with ``model``'s
    metadata and ``sketchpatch.precision = int8``. ``reduce_range``: 7-bit weights
    (:data:`INT8_FORMAT`, right on every x86 CPU); False only to show what full-range
    weights do (such a file records no format and is never loaded as a cached int8 file).
    ``float_output``: the last convolution (the image it writes) stays float32.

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
    if len(hybrids) == 0 or len(hybrids) % CALIBRATION_BATCH:
        raise QuantizeError(
            f"calibration needs a multiple of {CALIBRATION_BATCH} hybrids, not {len(hybrids)}"
        )
    name = model.session.get_inputs()[0].name

    class Batches(CalibrationDataReader):
        def __init__(self) -> None:
            self.batches = iter(np.split(hybrids, len(hybrids) // CALIBRATION_BATCH))

        def get_next(self) -> dict[str, np.ndarray] | None:
            batch = next(self.batches, None)
            return None if batch is None else {name: batch}

    props = dict(model.session.get_modelmeta().custom_metadata_map)
    props[PRECISION_KEY] = "int8"
    if reduce_range:
        props[FORMAT_KEY] = INT8_FORMAT
    with tempfile.TemporaryDirectory(prefix="sketchpatch-int8-") as tmp:
        plain, prepared, quantized = (Path(tmp) / n for n in ("f.onnx", "p.onnx", "q.onnx"))
        plain.write_bytes(source)
        try:
            # folds the float16 weight casts, so the quantizer sees plain weights
            quant_pre_process(str(plain), str(prepared), skip_symbolic_shape=True)
            convs = [n.name for n in onnx.load(str(prepared)).graph.node if n.op_type == "Conv"]
            quantize_static(
                str(prepared),
                str(quantized),
                Batches(),
                quant_format=QuantFormat.QOperator,
                activation_type=QuantType.QUInt8,
                weight_type=QuantType.QInt8,
                per_channel=True,
                reduce_range=reduce_range,  # 7-bit weights: see INT8_FORMAT
                calibrate_method=CalibrationMethod.MinMax,
                op_types_to_quantize=["Conv"],  # additions stay float32: the residual stream
                nodes_to_exclude=convs[-1:] if float_output else [],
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


# -- the 16-bit saturation of u8 x s8 products on CPUs without int8 dot products ---------------
def conv_weights(model_bytes: bytes) -> dict[str, np.ndarray]:
    """The int8 weights of every quantized convolution (``QLinearConv``) of a serialized
    ONNX model: ``{node name: (O, C, kh, kw) int8}``."""
    import onnx
    from onnx import numpy_helper

    graph = onnx.load_from_string(model_bytes).graph
    inits = {i.name: i for i in graph.initializer}
    found: dict[str, np.ndarray] = {}
    for node in graph.node:
        if node.op_type == "QLinearConv" and node.input[3] in inits:
            weight = numpy_helper.to_array(inits[node.input[3]])
            if weight.dtype == np.int8:
                found[node.name or node.input[3]] = weight
    return found


def worst_pair_sum(weights: np.ndarray) -> int:
    """The largest int16 pair sum ``a1*w1 + a2*w2`` that uint8 activations (0..255) can make
    with two weights of one output channel, whichever two the kernel pairs: 255 times the two
    largest ``|w|`` of the channel. ``weights``: ``(O, ...)`` int8. Above 32767 the
    ``vpmaddubsw`` of a CPU without VNNI can saturate; at or below, it cannot."""
    flat = np.abs(weights.reshape(len(weights), -1).astype(np.int32))
    if flat.shape[1] < 2:
        return int(flat.max(initial=0)) * UINT8_MAX
    top2 = np.sort(flat, axis=1)[:, -2:].sum(axis=1)
    return int(top2.max(initial=0)) * UINT8_MAX


def saturating_pair_dot(activations: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """``activations @ weights.T`` as a CPU without int8 dot products computes it: each
    pair of adjacent products (k = 2i, 2i+1) summed and clipped to int16, then the pairs summed
    in int32. ``activations``: ``(N, K)`` uint8; ``weights``: ``(O, K)`` int8; returns
    ``(N, O)`` int32 (equal to the exact product wherever no pair overflows)."""
    a = activations.astype(np.int32)
    w = weights.astype(np.int32)
    if a.shape[1] % 2:  # an odd K is padded with a zero product
        a = np.pad(a, ((0, 0), (0, 1)))
        w = np.pad(w, ((0, 0), (0, 1)))
    pairs = a[:, None, 0::2] * w[None, :, 0::2] + a[:, None, 1::2] * w[None, :, 1::2]
    return np.clip(pairs, -INT16_MAX - 1, INT16_MAX).sum(axis=2, dtype=np.int32)


def first_conv_saturation(model_bytes: bytes, hybrids: np.ndarray, pixels: int = 4096) -> float:
    """Share of the first convolution's outputs that the int16 pair saturation changes, on
    ``hybrids`` (``(N, C, p, p)`` ink in [0, 1], e.g. the calibration hybrids of
    :func:`sketchpatch.inference.stylizer.calibration_hybrids`) quantized
    as the file quantizes its input; the kernel window is read in (kh, kw, C) order, as ONNX
    Runtime's NHWC convolutions read it. ``pixels`` output positions are sampled (seed 0).
    0.0 for a file in :data:`INT8_FORMAT`; above 0 for full-range weights on inked patches."""
    import onnx
    from onnx import numpy_helper

    graph = onnx.load_from_string(model_bytes).graph
    inits = {i.name: numpy_helper.to_array(i) for i in graph.initializer}
    node = next(n for n in graph.node if n.op_type == "QLinearConv")
    x_scale, x_zero = float(inits[node.input[1]]), int(inits[node.input[2]])
    weight = inits[node.input[3]]
    _, channels, kh, kw = weight.shape
    pads = next((list(a.ints) for a in node.attribute if a.name == "pads"), [0, 0, 0, 0])
    x = hybrids[:, :channels]
    if any(pads):  # the padding of a reflection-padded input is outside the sampled windows
        x = np.pad(x, ((0, 0), (0, 0), (pads[0], pads[2]), (pads[1], pads[3])))
    q = np.clip(np.rint(x / x_scale) + x_zero, 0, UINT8_MAX).astype(np.int32)
    n, _, h, w = q.shape
    rng = np.random.default_rng(0)
    idx = rng.integers(0, [n, h - kh + 1, w - kw + 1], size=(pixels, 3))
    rows = idx[:, 1, None] + np.arange(kh)[None]
    cols = idx[:, 2, None] + np.arange(kw)[None]
    windows = q[idx[:, 0, None, None], :, rows[:, :, None], cols[:, None, :]]  # (P, kh, kw, C)
    # the kernel multiplies the raw uint8 values; the zero point is corrected afterwards
    a = windows.reshape(pixels, -1)
    flat_w = weight.transpose(0, 2, 3, 1).reshape(len(weight), -1)
    exact = a.astype(np.int64) @ flat_w.astype(np.int64).T
    clipped = saturating_pair_dot(a.astype(np.uint8), flat_w)
    return float(np.mean(exact != clipped))
