"""Stylization end to end: Trainer.predict over files with a tiny trained checkpoint."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from helpers import compose_cfg, write_paper_png
from sketchpatch.api import Stylizer
from sketchpatch.app.methods import load_st_generator, st
from sketchpatch.data import io
from sketchpatch.inference.run import stylize_files
from sketchpatch.inference.sketch import QuiltSettings, stylize_array
from sketchpatch.inference.translator import torch_translator
from sketchpatch.inference.writer import check_outputs
from sketchpatch.models.checkpoint import CheckpointError
from sketchpatch.train import train


@pytest.fixture(scope="session")
def smoke_ckpt(tmp_path_factory):
    root = tmp_path_factory.mktemp("smoke")
    cfg = compose_cfg(
        "train",
        [
            "style=double",
            "style.size=256",
            "experiment=smoke",
            "preview.enabled=false",
            "trainer.max_epochs=1",
        ],
        root / "run",
        root / "cache",
    )
    return train(cfg)["checkpoint"]


@pytest.fixture()
def sketches(tmp_path, paired_images):
    _, plain = paired_images
    folder = tmp_path / "in"
    folder.mkdir()
    write_paper_png(folder / "a.png", plain)
    write_paper_png(folder / "b.png", np.ascontiguousarray(plain[:, :101, :133]))
    return folder


def test_predict_writes_aligned_outputs_gif_order_manifest(tmp_path, smoke_ckpt, sketches):
    out = tmp_path / "out"
    manifest = stylize_files(
        st(smoke_ckpt, QuiltSettings(order="bfs", record_frames=True)),
        sorted(sketches.glob("*.png")),
        out,
        precision="32",
        gif=True,
        order_png=True,
        truth=True,
        progress=False,
    )
    assert [i["stem"] for i in manifest["items"]] == ["a", "b"] and not manifest["failures"]
    for stem in "ab":
        assert Image.open(out / f"{stem}.png").size == Image.open(sketches / f"{stem}.png").size
        assert Image.open(out / f"{stem}.gif").n_frames > 1
        assert Image.open(out / f"{stem}_order.png").mode == "RGB"
        assert (out / f"{stem}_truth.png").exists()
    saved = json.loads((out / "manifest.json").read_text())
    assert saved["items"][0]["grid"]["overlap"] == 16 and saved["style"] == "double"


def test_bad_and_empty_files_do_not_stop_the_others(tmp_path, smoke_ckpt, sketches, caplog):
    (sketches / "c.png").write_bytes(b"garbage")
    Image.new("L", (80, 60), 255).save(sketches / "d.png")
    manifest = stylize_files(
        st(smoke_ckpt, QuiltSettings()),
        sorted(sketches.glob("*.png")),
        tmp_path / "out",
        precision="32",
        progress=False,
    )
    assert [f["input"] for f in manifest["failures"]] == [str(sketches / "c.png")]
    assert "c.png" in manifest["failures"][0]["error"]
    on_disk = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert on_disk["failures"] == manifest["failures"]
    assert {i["stem"] for i in manifest["items"]} == {"a", "b", "d"}
    blank = io.read_sketch(tmp_path / "out" / "d.png")
    assert blank.max() == 0 and "no ink" in caplog.text


def test_any_read_failure_fails_that_file_only(tmp_path, smoke_ckpt, sketches, monkeypatch):
    (sketches / "crash.png").write_bytes((sketches / "b.png").read_bytes())
    read_sketch = io.read_sketch

    def decoder_crash(path, *args, **kwargs):
        if Path(path).name == "crash.png":
            raise RuntimeError("decoder\nfell over")
        return read_sketch(path, *args, **kwargs)

    monkeypatch.setattr(io, "read_sketch", decoder_crash)
    names = ["a.png", "crash.png", "gone.png", "b.png"]  # gone.png: deleted after listing
    manifest = stylize_files(
        st(smoke_ckpt, QuiltSettings()),
        [sketches / n for n in names],
        tmp_path / "out",
        precision="32",
        progress=False,
    )
    assert [i["stem"] for i in manifest["items"]] == ["a", "b"]
    assert [f["error"] for f in manifest["failures"]] == [
        f"{sketches / 'crash.png'}: cannot read (RuntimeError: decoder fell over)",
        f"{sketches / 'gone.png'}: no such file",
    ]


def test_output_never_overwrites_input(tmp_path, smoke_ckpt, sketches):
    before = (sketches / "a.png").read_bytes()
    with pytest.raises(io.OutputError, match="would overwrite the input"):
        stylize_files(
            st(smoke_ckpt, QuiltSettings()),
            [sketches / "a.png"],
            sketches,
            precision="32",
            progress=False,
        )
    assert (sketches / "a.png").read_bytes() == before


@pytest.mark.parametrize(
    ("names", "extras", "clash"),
    [
        (["a.jpg", "a.png"], {}, "a.png"),
        (["a.png", "a_order.png"], {"order_png": True}, "a_order.png"),
        (["a.png", "a.svg"], {}, "a.png"),
    ],
)
def test_no_output_overwrites_another(tmp_path, sketches, names, extras, clash):
    paths = [sketches / n for n in names]
    with pytest.raises(io.OutputError) as err:
        check_outputs(paths, tmp_path / "out", **extras)
    assert str(err.value) == (
        f"{paths[0]} and {paths[1]} would both write {tmp_path / 'out' / clash} (outputs are "
        "named by the input's stem); rename one of them"
    )
    assert check_outputs(paths[:1], tmp_path / "out", **extras) == paths[:1]


def test_wrong_or_corrupt_checkpoints_give_clear_errors(tmp_path, smoke_ckpt):
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(b"nope")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_st_generator(bad)
    with pytest.raises(CheckpointError, match="not found"):
        load_st_generator(tmp_path / "missing.ckpt")
    ckpt = torch.load(smoke_ckpt, weights_only=True)
    ckpt["sketchpatch"]["kind"] = "cyclegan"
    torch.save(ckpt, tmp_path / "cg.ckpt")
    with pytest.raises(CheckpointError, match="not an ST generator"):
        load_st_generator(tmp_path / "cg.ckpt")


@pytest.mark.parametrize("backend", ["eager", "onnx"])
def test_nonfinite_weights_are_refused_at_load(tmp_path, smoke_ckpt, backend, cache_dir):
    ckpt = torch.load(smoke_ckpt, weights_only=True)
    ckpt["state_dict"]["generator.model.1.weight"][0, 0, 0, 0] = float("inf")
    torch.save(ckpt, tmp_path / "inf.ckpt")
    with pytest.raises(CheckpointError, match=r"1 of \d+ weight tensors hold NaN or infinite "
                       r"values \(first: model\.1\.weight\)"):  # fmt: skip
        Stylizer.from_checkpoint(tmp_path / "inf.ckpt", backend=backend)
    assert not list(tmp_path.rglob("*.onnx"))


def test_channel_mismatch_is_reported(tmp_path, smoke_ckpt, paired_images):
    rgb = np.repeat(paired_images[1], 3, axis=0)
    Image.fromarray((255 - rgb.transpose(1, 2, 0) * 255).astype(np.uint8)).save(tmp_path / "c.png")
    module = st(smoke_ckpt, QuiltSettings())
    item = {"stem": "c", "path": "c.png", "ink": io.read_sketch(tmp_path / "c.png", channels=3)}
    out = module.predict([item], torch.device("cpu"))
    assert "expects 1" in out[0]["error"]


def test_st_translator_is_built_once_per_device(smoke_ckpt, paired_images, monkeypatch):
    built = []
    real = torch_translator

    def counting(*args, **kwargs):
        built.append(args[1])
        return real(*args, **kwargs)

    monkeypatch.setattr("sketchpatch.inference.translator.torch_translator", counting)
    module = st(smoke_ckpt, QuiltSettings())
    for _ in range(2):  # kept across sketches
        module.stylize_fn(paired_images[1], torch.device("cpu"))
    assert built == [torch.device("cpu")]


@pytest.mark.parametrize("order", ["raster", "bfs"])
def test_torch_wavefront_matches_one_at_a_time(smoke_ckpt, paired_images, order):
    generator, _, _ = load_st_generator(smoke_ckpt)
    translate = torch_translator(generator)
    sketch = paired_images[1]
    a = stylize_array(sketch, translate, QuiltSettings(order=order, wavefront=True))
    b = stylize_array(sketch, translate, QuiltSettings(order=order, wavefront=False))
    assert a.info.calls < b.info.calls
    assert np.abs(a.styled - b.styled).max() <= 1e-5


def test_stroke_adjust_auto_uses_checkpoint_width(smoke_ckpt, paired_images):
    generator, _, _ = load_st_generator(smoke_ckpt)
    translate = torch_translator(generator)
    from scipy.ndimage import grey_dilation

    thick = grey_dilation(paired_images[1], size=(1, 7, 7))
    result = stylize_array(
        thick, translate, QuiltSettings(stroke_adjust="morphology"), exemplar_width=6.0
    )
    assert result.stroke_iterations < 0 and result.widths["sketch"] > 8
    # auto: a width ratio below 0.67 is matched by resampling, back to the input's size
    result = stylize_array(
        thick, translate, QuiltSettings(stroke_adjust="auto"), exemplar_width=6.0
    )
    assert result.stroke_iterations == 0 and result.stroke_scale < 0.67
    assert result.styled.shape == thick.shape


@pytest.mark.slow
def test_cli_stylize(tmp_path, smoke_ckpt, sketches):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpatch.stylize",
            f"ckpt={smoke_ckpt}",
            f"input={sketches}",
            f"output={tmp_path / 'o'}",
            "order=raster",
            "precision=32",
            "progress=false",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "o" / "a.png").exists() and (tmp_path / "o" / "b.png").exists()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpatch.stylize",
            f"ckpt={tmp_path / 'x.ckpt'}",
            f"input={sketches}",
            f"output={tmp_path / 'o2'}",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1].startswith("error: ")
