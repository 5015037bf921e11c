"""precision=auto: bf16 only where the hardware runs it natively (capability mocked)."""

from __future__ import annotations

import logging
import warnings

import pytest
import torch

from sketchpatch.runtime import precision as P


@pytest.fixture
def cpu(monkeypatch: pytest.MonkeyPatch):
    """Set the CPU's answers: ``cpu(mkldnn_bf16, flags)``; clears the cached verdicts."""

    monkeypatch.delenv(P.CPU_BF16_ENV, raising=False)

    def configure(mkldnn: bool, flags: set[str] | None) -> None:
        monkeypatch.setattr(P, "_mkldnn_bf16_supported", lambda: mkldnn)
        monkeypatch.setattr(P, "_cpu_flags", lambda: flags)
        P.cpu_bf16_support.cache_clear()
        P._warn_slow_bf16.cache_clear()

    yield configure
    P.cpu_bf16_support.cache_clear()
    P._warn_slow_bf16.cache_clear()


AVX2 = {"avx", "avx2", "fma"}
AMX = AVX2 | {"avx512f", "avx512bw", "avx512_bf16", "amx_bf16", "amx_tile"}
AVX512_NO_BF16 = AVX2 | {"avx512f", "avx512bw", "avx512vl", "avx512dq"}


def test_auto_picks_fp32_without_native_bf16(cpu, caplog) -> None:
    cpu(False, AVX2)
    with caplog.at_level(logging.INFO, logger="sketchpatch.runtime.precision"):
        assert P.inference_precision("auto", "cpu") == "32"
    assert "precision=auto -> 32" in caplog.text and "no native bf16" in caplog.text
    assert P.trainer_precision("auto", "cpu") == "32-true"


def test_auto_picks_bf16_with_amx(cpu, caplog) -> None:
    cpu(True, AMX)
    with caplog.at_level(logging.INFO, logger="sketchpatch.runtime.precision"):
        assert P.inference_precision("auto", "cpu") == "bf16"
    assert "amx_bf16" in caplog.text
    assert P.trainer_precision("auto", "cpu") == "bf16-mixed"


def test_avx512_without_bf16_instructions_counts_as_slow(cpu) -> None:
    # oneDNN says yes on any AVX-512 core CPU, but emulates bf16 without AVX-512 BF16 / AMX
    cpu(True, AVX512_NO_BF16)
    assert not P.cpu_bf16_support().fast
    assert P.inference_precision("auto", "cpu") == "32"


def test_x86_answer_needs_no_torch(cpu, monkeypatch) -> None:
    # on x86 the flags alone decide: torch's oneDNN check is not asked (nor torch imported)
    def refuse() -> bool:
        raise AssertionError("torch asked on x86")

    cpu(True, AMX)
    monkeypatch.setattr(P, "_mkldnn_bf16_supported", refuse)
    assert P.cpu_bf16_support().fast and "amx_bf16" in P.cpu_bf16_support().reason
    cpu(True, AVX2)
    monkeypatch.setattr(P, "_mkldnn_bf16_supported", refuse)
    support = P.cpu_bf16_support()
    assert not support.fast and "no native bf16" in support.reason and "AVX2" in support.reason


def test_environment_override(cpu, monkeypatch) -> None:
    cpu(True, AMX)
    monkeypatch.setenv(P.CPU_BF16_ENV, "0")
    P.cpu_bf16_support.cache_clear()
    assert P.inference_precision("auto", "cpu") == "32"
    cpu(False, AVX2)
    monkeypatch.setenv(P.CPU_BF16_ENV, "1")
    P.cpu_bf16_support.cache_clear()
    assert P.trainer_precision("auto", "cpu") == "bf16-mixed"


def test_non_x86_trusts_torch(cpu) -> None:
    cpu(True, {"fp", "asimd", "bf16"})  # e.g. an ARM CPU: no AVX2 flag to check against
    assert P.inference_precision("auto", "cpu") == "bf16"
    cpu(True, None)  # no /proc/cpuinfo
    assert P.inference_precision("auto", "cpu") == "bf16"


def test_explicit_bf16_on_slow_cpu_warns_once(cpu) -> None:
    cpu(False, AVX2)
    with pytest.warns(RuntimeWarning, match="bf16 was asked for.*slower than fp32"):
        assert P.inference_precision("bf16", "cpu") == "bf16"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a second request does not warn again
        assert P.trainer_precision("bf16-mixed", "cpu") == "bf16-mixed"


def test_explicit_bf16_on_fast_cpu_is_silent(cpu) -> None:
    cpu(True, AMX)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert P.inference_precision("bf16", "cpu") == "bf16"


def test_explicit_fp32_and_others_pass_through(cpu) -> None:
    cpu(True, AMX)
    assert P.inference_precision("32", "cpu") == "32"
    assert P.trainer_precision("32-true", "cpu") == "32-true"
    assert P.trainer_precision("16-mixed", "cpu") == "16-mixed"
    with pytest.raises(ValueError, match="precision='fp16'"):
        P.inference_precision("fp16", "cpu")


def test_cuda_without_a_gpu_is_not_bf16(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert not P.bf16_support("cuda").fast
    assert P.trainer_precision("auto", "gpu") == "32-true"


def test_gpu_with_bf16(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda: True)
    monkeypatch.setattr(torch.cuda, "get_device_name", lambda d=None: "TestGPU")
    assert P.inference_precision("auto", "cuda") == "bf16"
    assert P.trainer_precision("auto", "auto") == "bf16-mixed"


def test_every_recipe_defaults_to_auto() -> None:
    from hydra import compose, initialize_config_dir

    from sketchpatch.app.configs import register_configs
    from sketchpatch.runtime.config_utils import CONFIG_DIR

    register_configs()
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        for overrides in ([], ["experiment=demo"], ["experiment=smoke"], ["trainer=gpu"]):
            cfg = compose("train", overrides=overrides)
            assert cfg.trainer.precision == "auto", overrides
            assert cfg.pairing.infer.precision == "auto", overrides
        assert compose("stylize", overrides=["input=x"]).precision == "auto"
