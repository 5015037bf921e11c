"""Batch translators: bucket splitting and the compiled generator path."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sketchpatch.inference.sketch import detached_reach
from sketchpatch.inference.translator import (
    batch_buckets,
    have_cpp_compiler,
    split_into_buckets,
    torch_translator,
)
from sketchpatch.nn import ResnetGenerator


def test_batch_buckets_are_powers_of_two_then_the_cap() -> None:
    assert batch_buckets(64) == [1, 2, 4, 8, 16, 32, 64]
    assert batch_buckets(48) == [1, 2, 4, 8, 16, 32, 48]
    assert batch_buckets(1) == [1]


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7, 9, 13, 15, 17, 63, 64, 65, 200])
def test_split_into_buckets_covers_every_sample_once(n: int) -> None:
    buckets = batch_buckets(64)
    parts = split_into_buckets(n, buckets)
    assert sum(parts) == n
    assert all(1 <= p <= 64 for p in parts)


def test_split_into_buckets_prefers_a_small_extra_call_to_heavy_padding() -> None:
    buckets = batch_buckets(64)
    assert sorted(split_into_buckets(9, buckets)) == [1, 8]  # not 9 padded to 16
    assert split_into_buckets(15, buckets) == [15]  # one pad beats three more calls
    assert split_into_buckets(8, buckets) == [8]
    # with free calls nothing is ever padded
    assert all(p in buckets for p in split_into_buckets(13, buckets, call_cost=0.0))


@pytest.mark.slow
@pytest.mark.skipif(not have_cpp_compiler(), reason="torch.compile needs a C++ compiler")
def test_compiled_translator_matches_eager() -> None:
    torch.manual_seed(0)
    generator = ResnetGenerator(ngf=4, n_blocks=1).eval()
    hybrids = np.random.default_rng(0).random((15, 1, 16, 16)).astype(np.float32)
    eager = torch_translator(generator)(hybrids)
    # one graph (a compile per batch size is most of the time): 15 padded to the bucket 16
    compiled = torch_translator(generator, compile=True, max_batch=16)(hybrids)
    assert compiled.shape == eager.shape
    np.testing.assert_allclose(compiled, eager, atol=1e-4)
    assert np.abs(eager - 0.5).max() > 1e-3  # a real output, not a constant


def test_compiled_path_runs_bucket_sizes_and_drops_the_padding(monkeypatch) -> None:
    """The compiled forward sees only bucket batch sizes (9 -> 8 + 1, 15 -> 16 padded) and
    returns exactly the real samples, in order (``torch.compile`` faked by the eager net)."""
    monkeypatch.setattr("sketchpatch.inference.translator.have_cpp_compiler", lambda: True)
    seen: list[int] = []

    def fake_compile(module, **kwargs):
        def run(x: torch.Tensor) -> torch.Tensor:
            seen.append(len(x))
            return module(x)

        return run

    monkeypatch.setattr(torch, "compile", fake_compile)
    torch.manual_seed(0)
    generator = ResnetGenerator(ngf=4, n_blocks=1).eval()
    for n, sizes in [(9, [1, 8]), (15, [16])]:
        seen.clear()
        hybrids = np.random.default_rng(n).random((n, 1, 16, 16)).astype(np.float32)
        out = torch_translator(generator, compile=True, max_batch=16)(hybrids)
        assert sorted(seen) == sizes
        np.testing.assert_allclose(out, torch_translator(generator)(hybrids), atol=1e-5)


def test_compile_without_a_compiler_runs_eager(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("sketchpatch.inference.translator.have_cpp_compiler", lambda: False)
    generator = ResnetGenerator(ngf=4, n_blocks=1).eval()
    hybrids = np.zeros((2, 1, 16, 16), dtype=np.float32)
    out = torch_translator(generator, compile=True)(hybrids)
    np.testing.assert_array_equal(out, torch_translator(generator)(hybrids))


def test_detached_reach_setting() -> None:
    assert detached_reach("auto", 0.0) == 12.0
    assert detached_reach("auto", 10.0) == 20.0
    assert detached_reach(5, 10.0) == 5.0


def test_bf16_package_module_runs_as_under_autocast(monkeypatch):
    """The module a bf16 AOT package is built from (:func:`aot_backend.autocast_like`) keeps
    norms, residual sums and output in float32 like autocast, so it stays as close to fp32
    as autocast is; the translator hands the package builder that dtype."""
    import numpy as np
    import torch

    import sketchpatch.runtime.aot_backend as aot
    from sketchpatch.inference.translator import torch_translator
    from sketchpatch.nn import ResnetGenerator

    torch.manual_seed(0)
    gen = ResnetGenerator(1, 1, ngf=8, n_blocks=2).eval()
    x = (torch.rand(4, 1, 32, 32) > 0.8).float() * 2 - 1
    with torch.inference_mode():
        fp32 = gen(x)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            autocast = gen(x).float()
        mixed = aot.autocast_like(gen, torch.bfloat16)(x)
    assert mixed.dtype == torch.float32 and next(gen.parameters()).dtype == torch.float32
    assert (mixed - autocast).abs().max() < 0.05
    assert (mixed - fp32).abs().max() <= 2 * (autocast - fp32).abs().max() + 1e-3
    kinds = {type(m).__name__ for m in aot.autocast_like(gen, torch.bfloat16).modules()}
    assert {"_LowPrecisionConv", "_Float32Norm"} <= kinds

    seen = {}

    def fake_build(generator, **kwargs):
        seen.update(kwargs)
        return lambda t: aot.autocast_like(generator, kwargs["dtype"])(t)

    monkeypatch.setattr(aot, "load_or_build", fake_build)
    h = np.random.default_rng(0).random((2, 1, 32, 32), dtype=np.float32)
    out = torch_translator(gen, autocast_dtype=torch.bfloat16, backend="aot", patch_size=32)(h)
    assert seen["dtype"] == torch.bfloat16 and out.shape == h.shape
