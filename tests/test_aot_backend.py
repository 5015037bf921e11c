"""AOTInductor packages of the generator: keys, cache folder, fallbacks, build / load / rebuild."""

from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np
import pytest
import torch

from sketchpatch.assets import shipped_checkpoint
from sketchpatch.inference.translator import torch_translator
from sketchpatch.nn.generators import ResnetGenerator
from sketchpatch.runtime import aot_backend, cache_dirs

P = 16  # patch side of the tests (a multiple of 4)
SHAPE = (1, P, P)
# fp32 package vs eager fp32: the same convolutions in another order (measured ~1e-6)
FP32_ATOL = 1e-4


def _tiny(seed: int = 0) -> ResnetGenerator:
    torch.manual_seed(seed)
    return ResnetGenerator(1, 1, ngf=4, n_blocks=1).eval()


def _inputs(n: int = 5) -> torch.Tensor:
    g = torch.Generator().manual_seed(1)
    return (torch.rand(n, *SHAPE, generator=g) > 0.8).float() * 2 - 1


def _key(gen: torch.nn.Module, **kw) -> str:
    args = {
        "key": "st",
        "sample_shape": SHAPE,
        "dtype": torch.float32,
        "max_batch": 8,
        "channels_last": True,
        "device": torch.device("cpu"),
    }
    return aot_backend.package_key(gen, **{**args, **kw})


def test_package_key_names_weights_shape_dtype_batch() -> None:
    gen = _tiny()
    base = _key(gen)
    assert base == _key(_tiny()) and base.startswith("st-")
    assert base != _key(_tiny(seed=1))
    assert base != _key(gen, dtype=torch.bfloat16)
    assert base != _key(gen, max_batch=16)
    assert base != _key(gen, sample_shape=(1, 32, 32))
    assert base != _key(gen, channels_last=False)
    assert _key(gen, key="a/b c").startswith("a_b_c-")


def test_cache_dir_beside_checkpoint_else_user_cache(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv(aot_backend.CACHE_ENV, str(tmp_path / "user"))
    ckpt = tmp_path / "run" / "last.ckpt"
    ckpt.parent.mkdir()
    assert aot_backend.cache_dir_for(ckpt) == ckpt.parent.resolve() / ".sketchpatch-aot"
    assert aot_backend.cache_dir_for(None) == tmp_path / "user" / "aot"
    monkeypatch.setattr(os, "access", lambda *a, **k: False)  # a read-only folder
    assert aot_backend.cache_dir_for(ckpt) == tmp_path / "user" / "aot"


@pytest.mark.parametrize("kind", ["aot", "onnx"])
def test_a_shipped_model_caches_in_the_user_cache(tmp_path, monkeypatch, kind) -> None:
    monkeypatch.setenv(cache_dirs.CACHE_ENV, str(tmp_path / "user"))
    shipped = shipped_checkpoint("double")
    assert cache_dirs.PACKAGE_DIR in shipped.resolve().parents
    monkeypatch.setattr(os, "access", lambda *a, **k: True)  # writable, still not written into
    assert cache_dirs.cache_dir_for(shipped, kind) == tmp_path / "user" / kind
    assert aot_backend.cache_dir_for(shipped) == tmp_path / "user" / "aot"


@pytest.mark.parametrize("failure", ["no_compiler", "export"])
def test_falls_back_to_eager_with_a_warning(tmp_path, monkeypatch, caplog, failure) -> None:
    gen = _tiny()
    if failure == "no_compiler":
        monkeypatch.setattr(aot_backend, "have_cpp_compiler", lambda: False)
    else:

        def fail(*args, **kwargs):
            raise RuntimeError("cannot export")

        monkeypatch.setattr(aot_backend, "build_package", fail)
    with caplog.at_level(logging.WARNING, logger="sketchpatch.runtime.aot_backend"):
        forward = aot_backend.load_or_build(
            gen, key="st", cache_dir=tmp_path, sample_shape=SHAPE, max_batch=8
        )
    assert "eager" in caplog.text
    x = _inputs()
    with torch.inference_mode():
        torch.testing.assert_close(forward(x), gen(x), atol=0, rtol=0)
    assert not list(tmp_path.glob("*.pt2"))


def test_translator_rejects_unknown_backend() -> None:
    with pytest.raises(ValueError, match="backend"):
        torch_translator(_tiny(), backend="onnx")


def _count_builds(monkeypatch) -> list[Path]:
    """Record (and refuse) package builds: the list of paths a build was asked for."""
    calls: list[Path] = []

    def build(generator, path, **kwargs):
        calls.append(path)
        raise RuntimeError("no build expected")

    monkeypatch.setattr(aot_backend, "build_package", build)
    return calls


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> tuple[Path, Path]:
    """One package of the tiny generator (batches 1..8), built once for the slow tests."""
    cache = tmp_path_factory.mktemp("aot")
    aot_backend.load_or_build(_tiny(), key="st", cache_dir=cache, sample_shape=SHAPE, max_batch=8)
    (path,) = cache.glob("*.pt2")
    return cache, path


@pytest.mark.slow
def test_package_matches_eager_and_is_reused(built, monkeypatch) -> None:
    cache, path = built
    gen = _tiny()
    mtime = path.stat().st_mtime_ns

    builds = _count_builds(monkeypatch)
    forward = aot_backend.load_or_build(
        gen, key="st", cache_dir=cache, sample_shape=SHAPE, max_batch=8
    )
    assert path.stat().st_mtime_ns == mtime and builds == []
    with torch.inference_mode():
        for n in (1, 3, 8, 11):  # 11 > max_batch: split into 8 + 3
            x = _inputs(n)
            torch.testing.assert_close(forward(x), gen(x), atol=FP32_ATOL, rtol=0)
        # an outer bf16 autocast (a Trainer's bf16-mixed) does not change a fp32 package
        x = _inputs(4)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            y = forward(x)
        torch.testing.assert_close(y, gen(x), atol=FP32_ATOL, rtol=0)


@pytest.mark.slow
def test_translator_aot_backend_uses_the_cache(built, monkeypatch) -> None:
    cache, _ = built
    builds = _count_builds(monkeypatch)
    gen = _tiny()
    hybrids = np.random.default_rng(0).random((5, *SHAPE)).astype(np.float32)
    eager = torch_translator(_tiny(), channels_last=True)(hybrids)
    aot = torch_translator(
        gen,
        channels_last=True,
        backend="aot",
        aot_cache=cache,
        aot_key="st",
        max_batch=8,
        patch_size=P,
    )(hybrids)
    assert builds == []
    assert aot.dtype == np.float32 and aot.shape == eager.shape
    np.testing.assert_allclose(aot, eager, atol=FP32_ATOL / 2, rtol=0)


@pytest.mark.slow
def test_corrupt_package_is_rebuilt_with_a_warning(built, tmp_path, caplog, monkeypatch) -> None:
    """A truncated package is rebuilt (the build itself, a real AOTInductor compile, is what
    ``built`` checks; here it hands back the good package so that no second compile runs)."""
    _, good = built
    bad = tmp_path / good.name
    bad.write_bytes(good.read_bytes()[: good.stat().st_size // 3])  # truncated
    rebuilt: list[Path] = []

    def build_again(generator, path, **kwargs) -> None:
        rebuilt.append(path)
        path.write_bytes(good.read_bytes())

    monkeypatch.setattr(aot_backend, "build_package", build_again)
    gen = _tiny()
    with caplog.at_level(logging.WARNING, logger="sketchpatch.runtime.aot_backend"):
        forward = aot_backend.load_or_build(
            gen, key="st", cache_dir=tmp_path, sample_shape=SHAPE, max_batch=8
        )
    assert "rebuilding" in caplog.text
    assert rebuilt == [bad] and bad.stat().st_size == good.stat().st_size
    x = _inputs(2)
    with torch.inference_mode():
        torch.testing.assert_close(forward(x), gen(x), atol=FP32_ATOL, rtol=0)
