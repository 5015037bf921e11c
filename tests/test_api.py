"""The Python API (sketchpatch.api.Stylizer): inputs, the command line's pixels, frames, errors."""

from __future__ import annotations

import doctest
import subprocess
import sys

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from PIL import Image

import sketchpatch.api
import sketchpatch.inference.stylizer
from helpers import CONF
from sketchpatch.api import Stylizer, read_image
from sketchpatch.app.methods import st
from sketchpatch.data.io import InputError
from sketchpatch.inference.backend_loading import BACKEND_ENV
from sketchpatch.inference.run import stylize_files
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.models.checkpoint import CheckpointError
from sketchpatch.nn import ResnetGenerator
from sketchpatch.stylize import stylize

TINY = {"ngf": 4, "n_blocks": 1}


@pytest.fixture(scope="module")
def tiny_ckpt(tmp_path_factory):
    """An untrained ngf-4 generator saved as an ST checkpoint (enough to compare pixels)."""
    torch.manual_seed(0)
    path = tmp_path_factory.mktemp("tiny") / "tiny.ckpt"
    Stylizer(ResnetGenerator(**TINY), {"generator": TINY, "style": "tiny"}).save(path)
    return path


@pytest.fixture()
def sketch_u8(paired_images) -> np.ndarray:
    """A ``(160, 160)`` uint8 black-on-white sketch."""
    return (255 - np.rint(paired_images[1][0] * 255)).astype(np.uint8)


def test_docstring_example_runs():
    result = doctest.testmod(sketchpatch.api, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("colour", [False, True])
def test_path_pil_and_array_inputs_give_the_same_result(tmp_path, tiny_ckpt, sketch_u8, colour):
    # the same pixels as a file, a PIL image and an array (a colour file is read by luminance,
    # which may differ from a grey file's by float rounding: each is compared with its own)
    pixels = np.repeat(sketch_u8[..., None], 3, axis=2) if colour else sketch_u8
    path = tmp_path / "s.png"
    Image.fromarray(pixels).save(path)
    inputs = {
        "str path": str(path),
        "Path": path,
        "PIL": Image.fromarray(pixels),
        "uint8 array": pixels,
        "float array": pixels.astype(np.float32) / 255,
    }
    inks = {name: read_image(image) for name, image in inputs.items()}
    for name, ink in inks.items():
        np.testing.assert_array_equal(ink, inks["Path"], err_msg=name)
    stylizer = Stylizer.from_checkpoint(tiny_ckpt, precision="32")
    outs = {name: stylizer.stylize(inputs[name], order="raster").to_array() for name in inputs}
    assert outs["Path"].shape == sketch_u8.shape and outs["Path"].dtype == np.uint8
    assert (outs["Path"] != 255).any()  # something drawn, black on white
    for name, out in outs.items():
        np.testing.assert_array_equal(out, outs["Path"], err_msg=name)


def test_white_on_black_input_is_flipped(tiny_ckpt, sketch_u8):
    flipped = read_image(255 - sketch_u8)  # 1 - (1 - x): float rounding only
    np.testing.assert_allclose(flipped, read_image(sketch_u8), rtol=0, atol=1e-6)


def test_result_equals_the_command_lines_png(tmp_path, tiny_ckpt, sketch_u8):
    folder = tmp_path / "in"
    folder.mkdir()
    Image.fromarray(sketch_u8).save(folder / "s.png")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            "stylize",
            [
                f"ckpt={tiny_ckpt}",
                f"input={folder}",
                f"output={tmp_path / 'out'}",
                "order=bfs",
                "order.seed=3",
                "stroke.adjust=1",
                "margins=false",
                "progress=false",
            ],
        )
    manifest = stylize(cfg)
    assert manifest["failures"] == [] and manifest["method"] == "st"
    cli = np.asarray(Image.open(tmp_path / "out" / "s.png"))
    out = Stylizer.from_checkpoint(tiny_ckpt).stylize(
        sketch_u8, order="bfs", seed=3, stroke_adjust=1, margins=False
    )
    np.testing.assert_array_equal(out.to_array(), cli)
    out.save(tmp_path / "api.png")
    assert (tmp_path / "api.png").read_bytes() == (tmp_path / "out" / "s.png").read_bytes()


def test_command_line_stylizes_through_stylize_ink(tmp_path, tiny_ckpt, sketch_u8, monkeypatch):
    calls = []
    real = Stylizer.stylize_ink

    def counting(self, ink, settings, device=None):
        calls.append(ink.shape)
        return real(self, ink, settings, device)

    monkeypatch.setattr(Stylizer, "stylize_ink", counting)
    path = tmp_path / "s.png"
    Image.fromarray(sketch_u8).save(path)
    manifest = stylize_files(st(tiny_ckpt, QuiltSettings()), [path], tmp_path / "out")
    assert manifest["failures"] == [] and calls == [(1, *sketch_u8.shape)]


def test_frames_on_request(tiny_ckpt, sketch_u8):
    stylizer = Stylizer.from_checkpoint(tiny_ckpt)
    plain = stylizer.stylize(sketch_u8)
    assert plain.frames == []
    out = stylizer.stylize(sketch_u8, frames=True)
    np.testing.assert_array_equal(out.to_array(), plain.to_array())
    assert len(out.frames) == len(out.result.frames) + 1 > 2  # the canvas, then each wavefront
    canvas = out.result.canvas
    assert all(f.mode == "L" and f.size == canvas.shape[:0:-1] for f in out.frames)
    assert out.patches == out.result.info.translated > 0


def test_empty_sketch_comes_back_unchanged(tiny_ckpt):
    out = Stylizer.from_checkpoint(tiny_ckpt).stylize(np.full((50, 70), 255, np.uint8))
    assert out.result.empty and out.patches == 0
    assert (out.to_array() == 255).all() and out.frames == []


@pytest.mark.parametrize(
    ("image", "message"),
    [
        ("missing.png", "no such file"),
        ([[0, 255]], "file path, a PIL image or a numpy array"),
        (np.zeros((4, 4, 2), np.uint8), r"\(H, W\), \(H, W, 3\) or \(H, W, 4\)"),
        (np.zeros((0, 4), np.uint8), "empty"),
        (np.zeros((4, 4), np.int64), "uint8 or float"),
        (np.full((4, 4), 2.0), r"\[0, 1\]"),
        (np.full((4, 4), np.nan), r"\[0, 1\]"),
    ],
)
def test_bad_images_raise_a_clear_error(tiny_ckpt, image, message):
    with pytest.raises(InputError, match=message):
        Stylizer.from_checkpoint(tiny_ckpt).stylize(image)


def test_bad_settings_models_and_backends_raise(tmp_path, tiny_ckpt, sketch_u8):
    stylizer = Stylizer.from_checkpoint(tiny_ckpt)
    with pytest.raises(TypeError, match="unknown setting.*ordr.*known: .*overlap"):
        stylizer.stylize(sketch_u8, ordr="raster")
    with pytest.raises(ValueError, match="order"):
        stylizer.stylize(sketch_u8, order="spiral")
    with pytest.raises(InputError, match=r"no shipped model for style 'nope' \(shipped: "):
        Stylizer.from_pretrained("nope")
    with pytest.raises(CheckpointError, match="not found"):
        Stylizer.from_checkpoint(tmp_path / "missing.ckpt")
    with pytest.raises(ValueError, match="backend must be one of"):
        Stylizer.from_checkpoint(tiny_ckpt, backend="tflite")
    with pytest.raises(ValueError, match=r"ink must be \(1, H, W\)"):
        stylizer.stylize_ink(np.zeros((3, 8, 8), np.float32), QuiltSettings())


@pytest.mark.slow
def test_import_sketchpatch_stays_light():
    code = (
        "import sys, sketchpatch; assert 'torch' not in sys.modules; "
        "assert sketchpatch.Stylizer.__module__ == 'sketchpatch.inference.stylizer'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_auto_backend_compiles_only_large_generators(monkeypatch):
    monkeypatch.delenv(BACKEND_ENV, raising=False)
    small = ResnetGenerator(1, 1, ngf=4, n_blocks=1)
    assert Stylizer(small, {}).backend == "eager"  # the shipped size: no build to pay off
    monkeypatch.setattr(sketchpatch.inference.stylizer, "AOT_MIN_PARAMETERS", 10)
    assert Stylizer(small, {}, precision="32").backend == "aot"
    assert Stylizer(small, {}, precision="bf16").backend == "aot"  # convolutions in bf16
    with pytest.raises(ValueError, match="backend must be one of"):
        Stylizer(small, {}, backend="fast")


@pytest.mark.parametrize("overlap", [26, 28, 30, 32])
def test_wide_overlaps_take_a_narrower_even_ring(tiny_ckpt, sketch_u8, overlap):
    # the default ring (8 px) does not fit beside these overlaps: the quilter takes the
    # widest even ring that does (an odd one would not pass the generator's two halvings)
    out = Stylizer.from_checkpoint(tiny_ckpt, backend="eager").stylize(sketch_u8, overlap=overlap)
    assert out.to_array().shape == sketch_u8.shape
