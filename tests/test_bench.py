"""``python -m experiments.speed.bench.run --quick``: both benchmarks run and one JSON + one
Markdown report."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_quick_bench_writes_json_and_markdown(tmp_path):
    start = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments.speed.bench.run",
            "--quick",
            "--out-dir",
            str(tmp_path),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,  # compiled configs build kernels on a machine without a warm cache
    )
    elapsed = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert elapsed < 300, f"--quick took {elapsed:.0f} s"
    report = json.loads((tmp_path / "bench.json").read_text())
    assert report["quick"] is True
    machine = report["machine"]
    for key in ("cpu_count", "cpu_model", "torch", "torch_threads", "device", "date", "commit"):
        assert key in machine
    assert machine["cpu_count"] >= 1 and machine["torch_threads"] == 1

    train = report["train"]
    assert train["reference"] == {"s_per_step": 7.29, "patches_per_s": 8.8, "batch": 64}
    layouts = {(r["precision"], r["channels_last"]) for r in train["results"]}
    assert layouts == {(p, cl) for p in ("32-true", "bf16-mixed") for cl in (False, True)}
    assert any(r["stock_layers"] for r in train["results"])  # the side-by-side baseline
    assert not any(r["compile"] for r in train["results"])  # --quick: eager only
    for r in train["results"]:
        assert r["s_per_step"] > 0
        assert r["patches_per_s"] == pytest.approx(r["batch"] / r["s_per_step"])

    stylize = report["stylize"]
    assert stylize["reference"]["run"]["512"] == {"seconds": 5.4, "patches": 90}
    assert stylize["reference"]["run"]["1024"] == {"seconds": 13.6, "patches": 272}
    rows = stylize["results"]
    assert {(r["mode"], r["precision"], r["compile"]) for r in rows} == {
        (m, p, False) for m in ("sequential", "wavefront") for p in ("fp32", "bf16")
    }  # --quick: eager only
    for size in {r["size"] for r in rows}:
        same = [r for r in rows if r["size"] == size]
        # every mode translates the same patches; wavefront batches need fewer forwards
        assert len({r["patches"] for r in same}) == 1
        for r in same:
            assert r["seconds"] > 0 and r["peak_rss_mb"] > 0
            assert r["ms_per_patch"] == pytest.approx(1000 * r["seconds"] / r["patches"])
            if r["mode"] == "sequential":
                assert r["forward_calls"] == r["patches"]
            else:
                assert r["forward_calls"] < r["patches"]
        # fp32 wavefront batching is exact: the same output as one patch at a time
        fp32 = {r["mode"]: r["styled_sum"] for r in same if r["precision"] == "fp32"}
        assert fp32["wavefront"] == pytest.approx(fp32["sequential"], rel=1e-5)

    text = (tmp_path / "bench.md").read_text()
    assert "## Training" in text and "## Stylization" in text
    assert "7.29" in text and "5.4" in text and "13.6" in text
    assert machine["cpu_model"] in text

    # against the limit: peaks, each row's GFLOP/s and fraction of its precision's conv peak
    peaks = report["peaks"]["gflops"]
    assert peaks["conv_fp32"] > 0 and peaks["matmul_fp32"] > 0
    assert set(peaks) == {f"{k}_{p}" for k in ("matmul", "conv") for p in ("fp32", "bf16")}
    assert machine["isa"] in ("AMX", "AVX-512", "AVX2", "other")
    for r in train["results"]:
        assert r["flops_per_step"] > 0 and r["gflops"] > 0
        assert r["gflops"] == pytest.approx(r["flops_per_step"] / r["s_per_step"] / 1e9)
        peak = peaks["conv_bf16" if r["precision"].startswith("bf16") else "conv_fp32"]
        expected = None if peak is None else pytest.approx(r["gflops"] / peak)
        assert r["fraction_of_peak"] == expected
    assert len({r["flops_per_step"] for r in train["results"]}) == 1  # same math in every config
    for r in rows:
        assert r["gflops"] == pytest.approx(r["flops_per_patch"] * r["patches_per_s"] / 1e9)
        assert r["speedup_vs_sequential_fp32"] > 0
        if (r["mode"], r["precision"]) == ("sequential", "fp32"):
            assert r["speedup_vs_sequential_fp32"] == 1.0
    assert "GFLOP/s" in text and "of peak" in text and "## Peaks" in text
    machines = (tmp_path / "machines.md").read_text()
    assert machines.count(f"| {machine['cpu_model']} | {machine['isa']} | 1 |") == 1


@pytest.mark.slow
def test_gpu_bench_script_runs_on_cpu_quick(tmp_path):
    out = tmp_path / "bench_gpu.json"
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.speed.bench_gpu.run"]
        + ["--device", "cpu", "--quick", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(out.read_text())
    assert report["max_abs_diff_vs_cpu_fp32"] == 0.0
    assert {(r["mode"], r["precision"]) for r in report["stylize"]} == {
        (m, p) for m in ("sequential", "wavefront") for p in ("fp32", "bf16")
    }
    assert all(r["device"] == "cpu" for r in report["stylize"])
    assert report["wavefront_speedup_128_fp32"] > 0
    assert [r["precision"] for r in report["train"]] == ["32-true", "bf16-mixed"]


@pytest.mark.slow
@pytest.mark.parametrize("bad", ["wavefront", "raster:fp32", "wavefront:fp16:fast"])
def test_bench_stylize_refuses_bad_modes(bad):
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.speed.bench_stylize.run", "--modes", bad],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "bad mode" in proc.stderr
