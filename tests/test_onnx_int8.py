"""precision=int8: an ST model quantized once for ONNX Runtime, chosen where the CPU has int8
dot products.

Tolerance (the shipped models, the bundled house sketch, whole stylizations): the int8
output within SSIM 0.90 of the float32 ONNX output (measured 0.92 hatched, where the hatching's
phase drifts along the BFS order, to 0.99 double) and its ground-truth SSIM at most 0.01 below
float32's (measured -0.002 to +0.003).
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

from sketchpatch.api import Stylizer
from sketchpatch.app.config_check import ConfigError
from sketchpatch.assets import shipped_checkpoint
from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.metrics import ground_truth_similarity
from sketchpatch.inference.backend_choice import choose_backend
from sketchpatch.inference.sketch import QuiltSettings, stylize_array
from sketchpatch.inference.stylizer import calibration_hybrids
from sketchpatch.runtime import onnx_backend, onnx_int8
from sketchpatch.runtime import precision as P
from test_onnx_backend import run_cli, tiny_checkpoint
from test_shipped_models import THRESHOLDS

pytestmark = pytest.mark.usefixtures("one_thread")

INT8_MIN_SSIM_TO_FP32 = 0.90
INT8_MAX_GT_SSIM_LOSS = 0.01


@pytest.mark.parametrize(
    ("flags", "fast", "why"),
    [
        ({"avx2", "avx512f", "avx512_vnni"}, True, "avx512_vnni"),
        ({"avx2", "avx_vnni"}, True, "avx_vnni"),
        ({"avx2", "amx_tile", "amx_int8"}, True, "amx_int8"),
        ({"avx2", "fma"}, False, "AVX2"),
    ],
)
def test_int8_is_fast_only_with_int8_dot_products(monkeypatch, flags, fast, why):
    monkeypatch.delenv(P.CPU_INT8_ENV, raising=False)
    monkeypatch.setattr(P, "_cpu_flags", lambda: flags)
    support = P.cpu_int8_support()
    assert support.fast is fast and why in support.reason
    assert P.onnx_precision("auto") == ("int8" if fast else "32")
    assert P.onnx_precision("32") == "32" and P.onnx_precision("int8") == "int8"
    monkeypatch.setenv(P.CPU_INT8_ENV, "0" if fast else "1")  # the override wins
    assert P.cpu_int8_support().fast is not fast


def test_auto_weighs_int8_like_bf16_torch():
    args = dict(
        onnx_available=True,
        device_type="cpu",
        precision_requested="auto",
        precision="bf16",
        torch_imported=False,
        patches=1500,
        flops_per_patch=1_080_000_000,  # ngf 32 x 6
    )
    assert choose_backend(**args).backend == "torch"  # float32 ONNX: too slow per patch
    int8 = choose_backend(**args, onnx_precision="int8")
    assert int8.backend == "onnx" and "ONNX int8" in int8.reason
    forced = {**args, "precision_requested": "int8", "device_type": "cuda"}
    assert choose_backend(**forced).backend == "onnx"


def test_int8_file_is_built_once_cached_and_close_to_float32(tmp_path, cache_dir, caplog):
    ckpt = tiny_checkpoint(tmp_path / "ckpts" / "tiny.ckpt")
    with caplog.at_level(logging.INFO, logger="sketchpatch"):
        stylizer = Stylizer.from_checkpoint(ckpt, backend="onnx", precision="int8")
    model = stylizer.onnx_model
    assert model.precision == "int8" and model.path.name.endswith("-int8.onnx")
    assert model.path.parent == ckpt.parent / ".sketchpatch-onnx"
    assert "quantized" in caplog.text
    fp32 = onnx_backend.load_cached(ckpt)  # the float32 file it was made from, still there
    assert fp32 is not None and fp32.precision == "32"
    assert model.meta == fp32.meta and np.array_equal(model.seed_patch, fp32.seed_patch)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="sketchpatch"):
        again = Stylizer.from_checkpoint(ckpt, backend="onnx", precision="int8")
    assert again.onnx_model.path == model.path and "quantized" not in caplog.text
    x = np.random.default_rng(0).random((32, 1, 64, 64), dtype=np.float32)
    diff = np.abs(model.translator()(x) - fp32.translator()(x))
    assert diff.mean() < 0.02, diff.mean()
    sketch = np.zeros((1, 96, 160), np.float32)
    sketch[0, 40:50, 8:150] = 1
    out = again.stylize_ink(sketch, QuiltSettings()).styled
    assert out.shape == sketch.shape and out.min() >= 0 and out.max() <= 1


def test_int8_needs_onnx(tmp_path):
    ckpt = tiny_checkpoint(tmp_path / "tiny.ckpt")
    with pytest.raises(ValueError, match="precision int8 runs on backend onnx"):
        Stylizer.from_checkpoint(ckpt, backend="eager", precision="int8")


@pytest.mark.parametrize("style", sorted(THRESHOLDS))
def test_shipped_int8_within_tolerance_of_float32(style):
    path = shipped_checkpoint(style)
    int8 = onnx_backend.load_cached(path, precision="int8")
    assert int8 is not None, f"{style}.int8.onnx does not match {style}.ckpt: re-export it"
    assert int8.path == onnx_backend.beside_name(path, "int8")
    fp32 = onnx_backend.load_cached(path)
    sketch = sample_sketches()["house"]
    truth = apply_style(sketch, style, 6.0, 0)
    width = fp32.meta["exemplar_stroke_width"]
    outs = [
        stylize_array(sketch, m.translator(), QuiltSettings(), exemplar_width=width).styled
        for m in (fp32, int8)
    ]
    agree = ground_truth_similarity(outs[1], outs[0])["ssim"]
    gt = [ground_truth_similarity(o, truth)["ssim"] for o in outs]
    assert agree >= INT8_MIN_SSIM_TO_FP32, agree
    assert gt[1] >= gt[0] - INT8_MAX_GT_SSIM_LOSS, gt
    assert gt[1] >= THRESHOLDS[style][0], gt


def test_saturating_pair_dot_clips_only_overflowing_pairs():
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, (50, 9)).astype(np.uint8)  # odd K: padded with a zero product
    small = rng.integers(-64, 65, (7, 9)).astype(np.int8)
    exact = a.astype(np.int64) @ small.astype(np.int64).T
    np.testing.assert_array_equal(onnx_int8.saturating_pair_dot(a, small), exact)
    big = np.full((1, 2), 127, np.int8)  # 255 x 127 x 2 = 64770 -> clipped to 32767
    full = np.full((1, 2), 255, np.uint8)
    assert onnx_int8.saturating_pair_dot(full, big)[0, 0] == onnx_int8.INT16_MAX
    assert onnx_int8.saturating_pair_dot(full, -big)[0, 0] == -onnx_int8.INT16_MAX - 1
    assert onnx_int8.worst_pair_sum(big) == 64770
    assert onnx_int8.worst_pair_sum(np.array([[64, -64, 3]], np.int8)) == 32640


@pytest.mark.parametrize("style", sorted(THRESHOLDS))
def test_shipped_int8_files_cannot_saturate(style):
    """Every convolution of a shipped int8 file stays inside int16 for any uint8 input and any
    pairing of its weights: right on CPUs without VNNI as on those with it."""
    data = onnx_backend.beside_name(shipped_checkpoint(style), "int8").read_bytes()
    assert (
        onnx_backend.open_onnx(data)
        .session.get_modelmeta()
        .custom_metadata_map[onnx_int8.FORMAT_KEY]
        == onnx_int8.INT8_FORMAT
    )
    weights = onnx_int8.conv_weights(data)
    assert len(weights) >= 5
    worst = {name: onnx_int8.worst_pair_sum(w) for name, w in weights.items()}
    assert max(worst.values()) <= onnx_int8.INT16_MAX, worst


def test_full_range_weights_saturate_and_are_never_loaded(tmp_path, cache_dir):
    """The check can fail: full-range weights reach past int16 on inked hybrids, and such a
    file in the cache (as earlier versions wrote it) is re-quantized, not run."""
    ckpt = tiny_checkpoint(tmp_path / "ckpts" / "tiny.ckpt")
    fp32 = onnx_backend.load_or_export(ckpt)
    hybrids = np.ones((4, 1, 64, 64), np.float32)  # full ink: every activation 255
    full = onnx_int8.quantize_bytes(
        fp32, fp32.path.read_bytes(), calibration_hybrids(fp32), reduce_range=False
    )
    reduced = onnx_int8.quantize_bytes(fp32, fp32.path.read_bytes(), calibration_hybrids(fp32))
    assert max(map(onnx_int8.worst_pair_sum, onnx_int8.conv_weights(full).values())) > 32767
    assert onnx_int8.first_conv_saturation(full, hybrids) > 0.0
    assert max(map(onnx_int8.worst_pair_sum, onnx_int8.conv_weights(reduced).values())) <= 32767
    assert onnx_int8.first_conv_saturation(reduced, hybrids) == 0.0
    name = onnx_backend.onnx_file_name(ckpt, onnx_backend.checkpoint_digest(ckpt), "int8")
    (fp32.path.parent / name).write_bytes(full)
    assert onnx_backend.load_cached(ckpt, precision="int8") is None
    again = onnx_backend.load_or_export(ckpt, precision="int8", calibrate=calibration_hybrids)
    assert again.session.get_modelmeta().custom_metadata_map[onnx_int8.FORMAT_KEY] == "u8s7"


def _one_stroke(path) -> None:
    from PIL import Image

    ink = np.zeros((120, 150), np.uint8)
    ink[50:60, 10:140] = 255
    Image.fromarray(255 - ink).save(path)


@pytest.mark.parametrize(
    ("args", "env", "shown"),
    [
        (["precision=int8"], {}, "precision=int8 asked for"),
        ([], {"SKETCHPATCH_CPU_INT8": "1"}, "backend=auto -> onnx (int8)"),
    ],
)
@pytest.mark.slow
def test_stylize_int8_with_a_shipped_model_never_imports_torch(tmp_path, args, env, shown):
    _one_stroke(tmp_path / "s.png")
    base = ["style=double", "input=s.png", "output=out", "progress=false", "device=cpu"]
    done = run_cli([*base, *args], tmp_path, env)
    assert done.returncode == 0, done.stderr
    assert "TORCH=False" in done.stderr
    log = (tmp_path / "out" / "stylize.log").read_text()
    assert "double.int8.onnx" in log and shown in log  # the shipped int8 file, no quantizing
    assert "quantized" not in log


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["backend=eager"], "precision=int8 runs on ONNX Runtime"),
        (["compile=true"], "precision=int8 runs on ONNX Runtime"),
        (["method=image_analogies"], "precision=int8 is for method=st"),
        (["device=gpu"], "precision=int8 runs on the CPU"),
    ],
)
def test_int8_config_errors(extra, message):
    from hydra import compose, initialize_config_dir

    from helpers import CONF
    from sketchpatch.app.config_check import check_config

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("stylize", ["input=x", "precision=int8", "backend=auto", *extra])
    with pytest.raises(ConfigError, match=message):
        check_config(cfg)
