"""sketchpatch.runtime.perf: FLOP counts equal their formulas, peaks are positive, bf16 only where
native, fractions (the machines table is checked by the quick bench in test_bench.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from sketchpatch.runtime import perf
from sketchpatch.runtime.precision import Support

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


def test_conv_and_linear_flops_equal_the_formula():
    # conv: 2 FLOPs per multiply-add, C_in * k * k of them per output element
    n, c_in, c_out, h, w, k = 2, 3, 5, 8, 6, 3
    conv = torch.nn.Conv2d(c_in, c_out, k, padding=1)
    expected = 2 * n * c_out * h * w * c_in * k * k
    assert perf.model_flops(conv, torch.zeros(n, c_in, h, w)) == expected
    linear = torch.nn.Linear(7, 4)
    assert perf.model_flops(linear, torch.zeros(3, 7)) == 2 * 3 * 7 * 4


def test_forward_backward_counts_the_backward_directly():
    # two convs: the first needs only its weight gradient, the second weight + input gradient
    net = torch.nn.Sequential(torch.nn.Conv2d(2, 4, 3), torch.nn.Conv2d(4, 4, 3))
    x = torch.zeros(1, 2, 10, 10)
    fwd = perf.model_flops(net, x)
    first = 2 * 4 * 8 * 8 * 2 * 9
    assert fwd == first + 2 * 4 * 6 * 6 * 4 * 9
    assert perf.forward_backward_flops(net, x) == 3 * fwd - first


def test_generator_flops_scale_with_the_batch():
    from sketchpatch.nn import ResnetGenerator

    g = ResnetGenerator(1, 1, ngf=4, n_blocks=1)
    one = perf.model_flops(g, torch.zeros(1, 1, 16, 16))
    assert one > 0 and perf.model_flops(g, torch.zeros(3, 1, 16, 16)) == 3 * one


@pytest.mark.parametrize("kind", ["matmul", "conv"])
def test_measure_peak_tiny_is_positive(kind):
    r = perf.measure_peak(kind, torch.float32, threads=1, seconds=0.05, repeats=2, size=8, batch=2)
    assert r["gflops"] > 0 and r["gflops"] == max(r["gflops_repeats"])
    assert len(r["gflops_repeats"]) == 2 and r["calls"] >= 2 and r["reason"] is None
    assert r["threads"] == 1 and r["dtype"] == "float32"
    if kind == "matmul":
        assert r["flops_per_call"] == 2 * 8**3
    else:
        assert r["flops_per_call"] == 2 * 2 * 256 * 8 * 8 * 256 * 9


def test_measure_peak_restores_threads():
    before = torch.get_num_threads()
    perf.measure_peak("matmul", torch.float32, threads=1, seconds=0.01, repeats=1, size=8)
    assert torch.get_num_threads() == before


def test_bf16_peak_is_none_where_not_native(monkeypatch):
    slow = Support(False, "CPU (AVX2) lacks AMX / AVX-512 BF16")
    monkeypatch.setattr(perf, "bf16_support", lambda device: slow)
    r = perf.measure_peak("conv", torch.bfloat16, seconds=0.01, size=4, batch=1)
    assert r["gflops"] is None and "lacks AMX" in r["reason"] and r["calls"] == 0
    peaks = perf.measure_peaks(threads=1, seconds=0.01, matmul_size=8, conv_size=4, conv_batch=1)
    assert peaks["conv_bf16"]["gflops"] is None and peaks["matmul_bf16"]["gflops"] is None
    assert peaks["conv_fp32"]["gflops"] > 0 and peaks["matmul_fp32"]["gflops"] > 0


def test_bf16_peak_is_measured_where_native(monkeypatch):
    monkeypatch.setattr(perf, "bf16_support", lambda device: Support(True, "mocked"))
    r = perf.measure_peak("conv", torch.bfloat16, seconds=0.01, repeats=1, size=4, batch=1)
    assert r["gflops"] > 0 and r["shape"]["channels_last"] is True


def test_measure_peak_rejects_unknown_kind_and_dtype():
    with pytest.raises(ValueError, match="kind"):
        perf.measure_peak("fft", torch.float32, seconds=0.01)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="dtype"):
        perf.measure_peak("matmul", torch.float16, seconds=0.01)


def test_fraction_of_peak():
    assert perf.fraction_of_peak(50.0, 200.0) == pytest.approx(0.25)
    assert perf.fraction_of_peak(None, 200.0) is None
    assert perf.fraction_of_peak(50.0, None) is None
    assert perf.fraction_of_peak(50.0, 0.0) is None
    assert perf.gflops(3e9, 1.5) == pytest.approx(2.0)


def test_isa_class_and_cpu_info():
    assert perf.isa_class({"avx2", "avx512f", "amx_bf16"}) == "AMX"
    assert perf.isa_class({"avx2", "avx512f"}) == "AVX-512"
    assert perf.isa_class({"avx2", "fma"}) == "AVX2"
    assert perf.isa_class({"asimd"}) == "other"
    info = perf.cpu_info()
    assert info["isa"] in ("AMX", "AVX-512", "AVX2", "other")
    assert info["threads"] == torch.get_num_threads() and info["torch"] == torch.__version__
    assert set(info["flags"]) <= set(perf.BENCH_FLAGS) and info["model"]
