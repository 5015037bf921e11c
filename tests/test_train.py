"""End-to-end smoke runs of the training entry point (tiny networks, a few steps)."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from helpers import compose_cfg, write_paper_png
from sketchpatch.data.io import InputError
from sketchpatch.train import train

SMOKE = ["experiment=smoke", "preview.enabled=false"]


@pytest.fixture()
def exemplar_files(tmp_path, paired_images):
    styled, plain = paired_images
    return (
        write_paper_png(tmp_path / "styled.png", styled),
        write_paper_png(tmp_path / "plain.png", plain),
    )


def _paired(files):
    return ["style=paired", f"style.styled={files[0]}", f"style.plain={files[1]}"]


@pytest.mark.slow
def test_paired_smoke_run_writes_checkpoint_and_images(tmp_path, exemplar_files):
    cfg = compose_cfg(
        "train",
        [*_paired(exemplar_files), "loss=full", *SMOKE],
        tmp_path / "run",
        tmp_path / "cache",
    )
    result = train(cfg)
    ckpt = torch.load(result["checkpoint"], weights_only=True)
    meta = ckpt["sketchpatch"]
    assert meta["kind"] == "st" and meta["patch_size"] == 64 and meta["channels"] == 1
    assert meta["exemplar_stroke_width"] > 0
    assert any(k.startswith("discriminator.") for k in ckpt["state_dict"])
    assert len(ckpt["optimizer_states"]) == 2
    events = list((tmp_path / "run" / "tensorboard").glob("events.*"))
    acc = EventAccumulator(str(events[0]))
    acc.Reload()
    assert acc.Tags()["images"] and "loss/g_recon" in acc.Tags()["scalars"]
    assert "loss/d" in acc.Tags()["scalars"] and "lr" in acc.Tags()["scalars"]


@pytest.mark.slow
def test_compiled_training_traces_every_network(tmp_path, exemplar_files, monkeypatch):
    """``model.compile=true``: each network compiled at fit start and its training step traced
    by dynamo and AOTAutograd (backend ``aot_eager``: Inductor's C++ build of a training step
    takes over a minute on a cold cache; tests/test_translator.py checks Inductor's output),
    and the checkpoint keeps the plain state-dict keys."""
    from torch._dynamo.utils import counters

    compiled: list[str] = []
    original = torch.nn.Module.compile

    def compile_aot_eager(self, *args, **kwargs):
        compiled.append(type(self).__name__)
        return original(self, *args, **{**kwargs, "backend": "aot_eager"})

    monkeypatch.setattr(torch.nn.Module, "compile", compile_aot_eager)
    counters.clear()
    cfg = compose_cfg(
        "train",
        [*_paired(exemplar_files), "loss=full", "model.compile=true", *SMOKE],
        tmp_path / "run",
        tmp_path / "cache",
    )
    ckpt = torch.load(train(cfg)["checkpoint"], weights_only=True)
    assert sorted(compiled) == ["NLayerDiscriminator", "ResnetGenerator"]
    assert counters["stats"]["unique_graphs"] >= 2  # a forward graph of each network at least
    assert not any("_orig_mod" in k for k in ckpt["state_dict"])
    torch._dynamo.reset()


@pytest.mark.slow
@pytest.mark.parametrize("loss", ["recon", "recon_blur"])
def test_loss_sets_without_discriminator_build_none(tmp_path, exemplar_files, loss):
    cfg = compose_cfg(
        "train",
        [*_paired(exemplar_files), f"loss={loss}", *SMOKE],
        tmp_path / "run",
        tmp_path / "cache",
    )
    ckpt = torch.load(train(cfg)["checkpoint"], weights_only=True)
    assert not any(k.startswith("discriminator.") for k in ckpt["state_dict"])
    assert len(ckpt["optimizer_states"]) == 1
    # one optimiser step per batch: 2 epochs x 3 batches
    assert ckpt["global_step"] == 6


@pytest.mark.slow
@pytest.mark.parametrize("ema", [0.0, 0.9])
def test_resume_continues_step_count_and_schedule(tmp_path, exemplar_files, ema):
    from sketchpatch.data.mining import load_patches
    from sketchpatch.stages.reach import style_reach

    common = [
        *_paired(exemplar_files),
        "loss=full",
        f"model.ema={ema}",
        "net.generator.reach=auto",
        *SMOKE,
    ]
    first = compose_cfg(
        "train", [*common, "trainer.max_epochs=1"], tmp_path / "a", tmp_path / "cache"
    )
    run_a = train(first)
    ckpt_a = torch.load(run_a["checkpoint"], weights_only=True)
    assert ckpt_a["global_step"] == 6  # G and D steps: 2 per batch
    # reach=auto is measured on the pairs and stored; the resumed run keeps it
    reach = ckpt_a["hyper_parameters"]["generator"]["reach"]
    assert reach == style_reach(load_patches(run_a["pairs"]), seed=int(first.seed))
    second = compose_cfg(
        "train",
        [
            *common,
            "trainer.max_epochs=2",
            f"ckpt_path={tmp_path / 'a' / 'checkpoints' / 'last.ckpt'}",
        ],
        tmp_path / "b",
        tmp_path / "cache",
    )
    ckpt_b = torch.load(train(second)["checkpoint"], weights_only=True)
    assert ckpt_b["global_step"] == 12 and ckpt_b["epoch"] == ckpt_a["epoch"] + 1
    assert ckpt_b["hyper_parameters"]["generator"]["reach"] == reach
    # schedule n_constant=1, n_decay=1 (per epoch): after two epochs lr factor reaches 0
    assert ckpt_b["lr_schedulers"][0]["last_epoch"] == 2
    has_raw = any(k.startswith("generator_raw.") for k in ckpt_b["state_dict"])
    assert has_raw == (ema > 0)  # with an EMA: the average saved as the generator, once more


def test_bad_exemplar_raises_input_error(tmp_path, exemplar_files):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image at all")
    cache = tmp_path / "cache"
    cache.mkdir()
    cfg = compose_cfg(
        "train",
        ["style=paired", f"style.styled={bad}", f"style.plain={exemplar_files[1]}", *SMOKE],
        tmp_path / "run",
        cache,
    )
    with pytest.raises(InputError, match="bad.png"):
        train(cfg)
    assert not list(cache.iterdir())


@pytest.mark.slow
def test_cli_bad_input_prints_one_line(tmp_path, exemplar_files, monkeypatch, capsys):
    from test_failures import run_main

    monkeypatch.chdir(tmp_path)
    args = [
        "style=paired",
        f"style.styled={tmp_path / 'missing.png'}",
        f"style.plain={exemplar_files[1]}",
        *SMOKE,
        f"hydra.run.dir={tmp_path / 'run'}",
        f"paths.cache_dir={tmp_path / 'c'}",
    ]
    code, errors, err = run_main("train", args, monkeypatch, capsys)
    assert code == 2 and len(errors) == 1 and "missing.png" in errors[0]
    assert [ln for ln in err.splitlines() if ln.strip()][-1] == errors[0]
    assert "Traceback" not in err


@pytest.mark.slow
def test_multirun_ablation_sweep(tmp_path, exemplar_files, monkeypatch, capsys):
    """The ablation as a Hydra multirun (in-process: the basic launcher runs the jobs in turn)."""
    from test_failures import run_main

    monkeypatch.chdir(tmp_path)
    args = [
        "-m",
        "loss=recon,recon_disc,recon_blur,full",
        *_paired(exemplar_files),
        *SMOKE,
        "trainer.max_epochs=1",
        f"hydra.sweep.dir={tmp_path / 'sweep'}",
        f"paths.cache_dir={tmp_path / 'c'}",
    ]
    code, errors, err = run_main("train", args, monkeypatch, capsys)
    assert code == 0 and not errors, err[-2000:]
    runs = sorted(p for p in (tmp_path / "sweep").iterdir() if p.is_dir())
    assert len(runs) == 4
    with_d = {}
    for run in runs:
        state = torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
        with_d[run.name.split("loss=")[1].split(",")[0]] = any(
            k.startswith("discriminator.") for k in state
        )
    assert with_d == {"recon": False, "recon_disc": True, "recon_blur": False, "full": True}


@pytest.mark.slow
def test_ddp_two_cpu_processes_gloo(tmp_path, exemplar_files):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpatch.train",
            *_paired(exemplar_files),
            *SMOKE,
            "trainer=ddp",
            "trainer.accelerator=cpu",
            "trainer.devices=2",
            "trainer.max_epochs=1",
            f"hydra.run.dir={tmp_path / 'run'}",
            f"paths.cache_dir={tmp_path / 'c'}",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "distributed_backend=gloo" in proc.stderr + proc.stdout
    assert (tmp_path / "run" / "checkpoints" / "last.ckpt").exists()
