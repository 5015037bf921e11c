"""backend=onnx: the generator exported once per checkpoint and run by ONNX Runtime, torch-free.

Tolerances (float32 both ways, different kernels): per patch ``atol 1e-4`` on [0, 1] ink
(measured: a few 1e-6); stylized PNGs differ by at most one grey level on at most 0.1% of the
pixels (measured: 0.001-0.01%, where a seam's cut flips between two near-equal costs).
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

import sketchpatch
import sketchpatch.inference.stylizer
from sketchpatch.api import Stylizer
from sketchpatch.app.config_check import ConfigError
from sketchpatch.assets import shipped_checkpoint, shipped_styles
from sketchpatch.data.procedural import apply_style, sample_sketches
from sketchpatch.evaluation.metrics import ground_truth_similarity
from sketchpatch.inference import backend_loading
from sketchpatch.inference.backend_choice import choose_backend, estimate_patches
from sketchpatch.inference.backend_loading import BACKEND_ENV
from sketchpatch.inference.sketch import QuiltSettings, stylize_array
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_st_generator, read_checkpoint
from sketchpatch.nn import ResnetGenerator
from sketchpatch.runtime import onnx_backend
from sketchpatch.runtime import precision as P
from test_shipped_models import THRESHOLDS

pytestmark = pytest.mark.usefixtures("one_thread")

SRC = str(Path(sketchpatch.__file__).resolve().parents[1])
TINY = {"ngf": 4, "n_blocks": 1}
PATCH_ATOL = 1e-4
PNG_MAX_LEVELS, PNG_MAX_FRACTION = 1, 1e-3


def tiny_checkpoint(path: Path, seed: int = 0) -> Path:
    """An untrained ngf-4 ST checkpoint with a seed patch."""
    torch.manual_seed(seed)
    seed_patch = np.zeros((1, 64, 64), np.float32)
    seed_patch[0, 20:40, 10:50] = 1.0
    Stylizer(ResnetGenerator(**TINY), {"generator": TINY, "style": "tiny"}, seed_patch).save(path)
    return path


@pytest.fixture()
def ckpt(tmp_path, cache_dir, monkeypatch) -> Path:
    """A tiny checkpoint in its own folder; the backend left to ``auto`` (conftest sets
    ``eager`` for the other tests)."""
    monkeypatch.delenv(BACKEND_ENV, raising=False)
    return tiny_checkpoint(tmp_path / "ckpts" / "tiny.ckpt")


def hybrids(n: int = 16, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).random((n, 1, 64, 64), dtype=np.float32)


def test_onnx_matches_torch_fp32_per_patch(ckpt):
    model = onnx_backend.load_or_export(ckpt)
    generator, meta, seed = load_st_generator(ckpt)
    x = hybrids()
    ours, theirs = model.translator()(x), torch_translator(generator)(x)
    assert ours.shape == x.shape and ours.dtype == np.float32
    assert ours.min() >= 0.0 and ours.max() <= 1.0
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=PATCH_ATOL)
    assert model.translator()(x[:0]).shape == (0, 1, 64, 64)
    # everything the stylizer needs comes from the file's metadata
    assert model.meta == meta and np.array_equal(model.seed_patch, seed)
    assert model.parameters == sum(p.numel() for p in generator.parameters())
    assert model.flops_per_patch > 0


def test_stylized_png_matches_torch_fp32(tmp_path):
    # a trained model (untrained ones draw near-constant patches, hiding any difference)
    path = shipped_checkpoint("hatched")
    sketch = 1 - sample_sketches()["wave"][0]  # paper = 1
    ours = Stylizer.from_checkpoint(path, backend="onnx").stylize(sketch).to_array()
    theirs = Stylizer.from_checkpoint(path, backend="eager", precision="32").stylize(sketch)
    diff = np.abs(ours.astype(int) - theirs.to_array().astype(int))
    assert diff.max() <= PNG_MAX_LEVELS and (diff > 0).mean() <= PNG_MAX_FRACTION


def test_cache_miss_then_hit_and_a_new_key_for_a_changed_checkpoint(ckpt, monkeypatch):
    first = onnx_backend.load_or_export(ckpt)
    assert first.path.parent == ckpt.parent / ".sketchpatch-onnx"
    assert onnx_backend.checkpoint_digest(ckpt) in first.path.name
    assert first.checkpoint_digest == onnx_backend.checkpoint_digest(ckpt)

    def no_export(*args, **kwargs):
        raise AssertionError("exported again on a cache hit")

    with monkeypatch.context() as m:
        m.setattr(onnx_backend, "onnx_bytes", no_export)
        again = onnx_backend.load_or_export(ckpt)
    assert again.path == first.path
    tiny_checkpoint(ckpt, seed=1)  # new weights, same file name
    assert onnx_backend.load_cached(ckpt) is None  # the old file no longer matches
    second = onnx_backend.load_or_export(ckpt)
    assert second.path != first.path and first.path.is_file()
    x = hybrids(4)
    assert not np.allclose(second.translator()(x), first.translator()(x))


def test_read_only_checkpoint_folder_uses_the_user_cache(ckpt, cache_dir, monkeypatch):
    monkeypatch.setattr(sketchpatch.runtime.cache_dirs.os, "access", lambda *a: False)
    model = onnx_backend.load_or_export(ckpt)
    assert model.path.parent == cache_dir / "onnx"
    assert onnx_backend.load_cached(ckpt).path == model.path


def test_a_stale_or_foreign_file_beside_the_checkpoint_is_skipped(ckpt, caplog):
    other = tiny_checkpoint(ckpt.parent / "other.ckpt", seed=2)
    onnx_backend.export_checkpoint_onnx(other, ckpt.with_suffix(".onnx"))  # other's hash
    assert onnx_backend.load_cached(ckpt) is None
    ckpt.with_suffix(".onnx").write_bytes(b"not onnx")
    with caplog.at_level(logging.WARNING, logger="sketchpatch.runtime.onnx_backend"):
        assert onnx_backend.load_cached(ckpt) is None
    assert "skipped" in caplog.text
    onnx_backend.export_checkpoint_onnx(ckpt)  # the shipped layout: <stem>.onnx beside it
    assert onnx_backend.load_cached(ckpt).path == ckpt.with_suffix(".onnx")


def test_stylizer_on_onnx_equals_torch_fp32_and_loads_torch_lazily(ckpt, paired_images):
    stylizer = Stylizer.from_checkpoint(ckpt, backend="onnx")
    assert stylizer.backend == "onnx" and stylizer.device == "cpu"
    assert stylizer._generator is None  # nothing read with torch
    assert stylizer.seed_patch is not None and stylizer.meta["style"] == "tiny"
    ours = stylizer.stylize_ink(paired_images[1], QuiltSettings()).styled
    theirs = Stylizer.from_checkpoint(ckpt, backend="eager", precision="32")
    ref = theirs.stylize_ink(paired_images[1], QuiltSettings()).styled
    assert np.abs(ours - ref).max() <= 1 / 255
    assert isinstance(stylizer.generator, ResnetGenerator)  # read on first access
    # a generator given directly is exported in memory
    in_memory = Stylizer(theirs.generator, theirs.meta, backend="onnx")
    assert in_memory.onnx_model.path is None
    x = hybrids(4)
    np.testing.assert_allclose(
        in_memory.onnx_model.translator()(x), stylizer.onnx_model.translator()(x), atol=1e-6
    )
    with pytest.raises(ValueError, match="runs on the CPU"):
        stylizer.stylize_ink(paired_images[1], QuiltSettings(), device="cuda")


# -- backend=auto ---------------------------------------------------------------------------
def choice(**kw):
    args = {
        "onnx_available": True,
        "device_type": "cpu",
        "precision_requested": "auto",
        "precision": "bf16",
        "torch_imported": False,
        "patches": 100,
        "flops_per_patch": 160_000_000,
    }
    return choose_backend(**{**args, **kw})


def test_auto_rule():
    assert choice().backend == "onnx"  # small run: the saved import wins
    assert choice(patches=100_000).backend == "torch"  # large run: bf16 patches win
    assert choice(torch_imported=True).backend == "torch"  # nothing to save
    assert choice(precision="32", patches=100_000, torch_imported=True).backend == "onnx"
    assert choice(precision_requested="bf16").backend == "torch"
    assert choice(device_type="cuda", precision="32").backend == "torch"
    assert choice(onnx_available=False, precision="32").backend == "torch"
    assert choice(patches=None).backend == "torch"
    assert "patches" in choice().reason and "torch import" in choice().reason


def test_estimate_patches(tmp_path):
    Image.new("L", (480, 96), 255).save(tmp_path / "a.png")
    (tmp_path / "b.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" width="96" height="96"/>'
    )
    (tmp_path / "c.png").write_bytes(b"no image")
    assert estimate_patches([tmp_path / n for n in ("a.png", "b.svg", "c.png")]) == 20 + 4


@pytest.fixture()
def cpu_bf16(monkeypatch):
    """``cpu_bf16(fast)``: mock whether this CPU runs bf16 natively."""

    def set_fast(fast: bool) -> None:
        monkeypatch.setattr(P, "cpu_bf16_support", lambda: P.Support(fast, "mocked"))

    return set_fast


@pytest.mark.parametrize(
    ("fast", "patches", "precision", "expected", "torch_imported"),
    [
        (False, 10**6, "auto", "onnx", True),  # AVX2-like: fp32, ONNX faster per patch
        (True, 50, "auto", "onnx", False),  # AMX, small run: the import saved wins
        (True, 50, "auto", "eager", True),  # ... unless torch is imported anyway
        (True, 10**6, "auto", "eager", False),  # AMX, large run: bf16 torch wins
        (True, 50, "bf16", "eager", False),  # bf16 asked for: torch
        (True, 10**6, "32", "onnx", False),
    ],
)
def test_auto_from_a_checkpoint(
    ckpt, cpu_bf16, monkeypatch, caplog, fast, patches, precision, expected, torch_imported
):
    cpu_bf16(fast)
    engine = sketchpatch.inference.stylizer
    monkeypatch.setattr(engine, "torch_is_imported", lambda: torch_imported)
    monkeypatch.setattr(engine, "device_type", lambda device: "cpu")
    monkeypatch.setattr(backend_loading, "device_type", lambda device: "cpu")
    monkeypatch.setattr(backend_loading, "onnxruntime_available", lambda: True)
    with caplog.at_level(logging.INFO, logger="sketchpatch"):
        stylizer = Stylizer.from_checkpoint(ckpt, precision=precision, patches=patches)
    assert stylizer.backend == expected
    lines = [r.message for r in caplog.records if r.message.startswith("backend=auto")]
    shown = "torch:" if expected == "eager" else "onnx (float32):"
    assert len(lines) == 1 and lines[0].startswith(f"backend=auto -> {shown}")


def test_auto_without_onnxruntime_is_silent_torch(ckpt, cpu_bf16, monkeypatch, caplog, recwarn):
    cpu_bf16(False)
    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import onnxruntime fails
    with caplog.at_level(logging.INFO):
        stylizer = Stylizer.from_checkpoint(ckpt, patches=10)
    assert stylizer.backend == "eager" and "backend=auto" not in caplog.text
    assert not [w for w in recwarn if "onnx" in str(w.message).lower()]
    with pytest.raises(ConfigError, match="backend=onnx: onnxruntime is not installed"):
        Stylizer.from_checkpoint(ckpt, backend="onnx")


# -- the command line -------------------------------------------------------------------------
def run_cli(args: list[str], cwd: Path, env: dict[str, str] | None = None):
    """``python -m sketchpatch.stylize *args`` in a subprocess that reports at exit whether
    torch was imported."""
    wrapper = (
        "import atexit, runpy, sys\n"
        "atexit.register(lambda: print('TORCH=' + str('torch' in sys.modules), file=sys.stderr))\n"
        "sys.argv = ['sketchpatch.stylize', *sys.argv[1:]]\n"
        "runpy.run_module('sketchpatch.stylize', run_name='__main__')\n"
    )
    env = {**os.environ, "PYTHONPATH": SRC, "OMP_NUM_THREADS": "1", **(env or {})}
    env.pop("SKETCHPATCH_BACKEND", None)
    return subprocess.run(
        [sys.executable, "-c", wrapper, *args], cwd=cwd, env=env, capture_output=True, text=True
    )


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["onnx", "auto"])
def test_stylize_with_a_shipped_model_never_imports_torch(tmp_path, backend):
    ink = np.zeros((1, 120, 150), np.float32)
    ink[0, 50:60, 10:140] = 1
    Image.fromarray((255 - ink[0] * 255).astype(np.uint8)).save(tmp_path / "s.png")
    args = ["style=double", "input=s.png", "output=out", f"backend={backend}", "progress=false"]
    # auto at precision=32: ONNX wherever onnxruntime is installed (bf16 CPUs: small runs)
    done = run_cli([*args, "precision=32", "device=cpu"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "TORCH=False" in done.stderr
    assert (tmp_path / "out" / "s.png").is_file() and (tmp_path / "out" / "stylize.log").is_file()
    log = (tmp_path / "out" / "stylize.log").read_text()
    assert "double.onnx" in log  # the shipped file, no export


@pytest.mark.slow
def test_backend_onnx_without_onnxruntime_is_one_line_exit_2(tmp_path):
    Image.new("L", (64, 64), 255).save(tmp_path / "s.png")
    block = tmp_path / "block"
    block.mkdir()
    (block / "sitecustomize.py").write_text("import sys\nsys.modules['onnxruntime'] = None\n")
    env = {"PYTHONPATH": f"{block}{os.pathsep}{SRC}"}
    args = ["style=double", "input=s.png", "output=out", "backend=onnx"]
    done = run_cli(args, tmp_path, env)
    errors = [ln for ln in done.stderr.splitlines() if ln.startswith("error: ")]
    assert done.returncode == 2 and len(errors) == 1, done.stderr
    assert "backend=onnx: onnxruntime is not installed" in errors[0]
    assert "Traceback" not in done.stderr and not (tmp_path / "out").exists()
    # auto without it: torch, silently
    done = run_cli([*args[:-1], "backend=auto", "progress=false"], tmp_path, env)
    assert done.returncode == 0 and "error" not in done.stderr, done.stderr


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("device=gpu", "backend=onnx runs on the CPU"),
        ("precision=bf16", "backend=onnx runs float32"),
    ],
)
def test_backend_onnx_config_errors(extra, message):
    from hydra import compose, initialize_config_dir

    from helpers import CONF
    from sketchpatch.app.config_check import check_config

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("stylize", ["input=x", "backend=onnx", extra])
    with pytest.raises(ConfigError, match=message):
        check_config(cfg)


# -- the shipped models -----------------------------------------------------------------------
@pytest.mark.parametrize("style", sorted(THRESHOLDS))
def test_shipped_onnx_matches_its_checkpoint(style):
    path = shipped_checkpoint(style)
    assert style in shipped_styles() and path.with_suffix(".onnx").is_file()
    model = onnx_backend.load_cached(path)
    assert model is not None, f"{style}.onnx does not match {style}.ckpt: re-export it"
    assert model.path == path.with_suffix(".onnx")
    assert model.meta == read_checkpoint(path)["sketchpatch"]
    generator, meta, seed = load_st_generator(path)
    assert np.array_equal(model.seed_patch, seed)
    x = hybrids(8)
    np.testing.assert_allclose(
        model.translator()(x), torch_translator(generator)(x), rtol=0, atol=PATCH_ATOL
    )
    sketch = sample_sketches()["house"]
    result = stylize_array(
        sketch, model.translator(), QuiltSettings(), exemplar_width=meta["exemplar_stroke_width"]
    )
    ssim = ground_truth_similarity(result.styled, apply_style(sketch, style, 6.0, 0))["ssim"]
    assert ssim >= THRESHOLDS[style][0], ssim


def test_weights_that_float16_holds_exactly_are_stored_half_size(tmp_path):
    torch.manual_seed(0)
    generator = ResnetGenerator(1, 1, ngf=8, n_blocks=2).eval()
    meta = {"channels": 1, "patch_size": 64, "generator": {"ngf": 8, "n_blocks": 2}}
    full = onnx_backend.open_onnx(onnx_backend.onnx_bytes(generator, meta))
    with torch.no_grad():  # as a checkpoint saved in float16 loads: exact in float16
        for p in generator.parameters():
            p.copy_(p.half().float())
    data = onnx_backend.onnx_bytes(generator, meta)
    half = onnx_backend.open_onnx(data)
    raw = len(onnx_backend.onnx_bytes(ResnetGenerator(1, 1, ngf=8, n_blocks=2), meta))
    assert len(data) < 0.6 * raw  # the float32 export of a generator of the same size
    x = hybrids(4)
    np.testing.assert_allclose(
        half.translator()(x), torch_translator(generator)(x), rtol=0, atol=PATCH_ATOL
    )
    assert full.translator()(x).shape == x.shape
