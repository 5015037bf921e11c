"""The stylization step's methods: ST and the paper's baselines, with tiny untrained networks."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from PIL import Image
from torch import nn

from helpers import CONF, TINY, write_paper_png
from sketchpatch.app.methods import MethodUnavailable, build_method
from sketchpatch.baselines.fscg import fit_square, rotated_stack, translate_whole, unfit
from sketchpatch.baselines.nst import (
    NSTSettings,
    NSTUnavailable,
    layer_names,
    load_vgg19_features,
    style_transfer,
    vgg_features,
)
from sketchpatch.baselines.patchwise import cut_tiles, join_tiles, translate_tiles
from sketchpatch.data.glyph_grids import aligned_grid, procedural_glyphs
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import load_generator
from sketchpatch.models.cyclegan import PatchCycleGAN
from sketchpatch.models.fscg import FullSketchCycleGAN
from sketchpatch.models.st_gan import SeamlessTranslationGAN
from sketchpatch.nn import ResnetGenerator
from sketchpatch.quilting.grid import build_canvas
from sketchpatch.stylize import stylize

PROCEDURAL = {"kind": "procedural", "pattern": "double"}


pytestmark = pytest.mark.usefixtures("one_thread")


def _save(module: nn.Module, path: Path) -> Path:
    """A checkpoint as the Trainer writes it: state dict + the module's metadata hook."""
    ckpt = {"state_dict": module.state_dict()}
    module.on_save_checkpoint(ckpt)
    torch.save(ckpt, path)
    return path


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory) -> dict[str, Path]:
    """Untrained tiny checkpoints of every kind the methods read."""
    torch.manual_seed(0)
    root = tmp_path_factory.mktemp("ckpts")
    return {
        "st": _save(
            SeamlessTranslationGAN(**TINY, style="double", style_info=PROCEDURAL),
            root / "st.ckpt",
        ),
        "cyclegan": _save(PatchCycleGAN(**TINY, style="double"), root / "cg.ckpt"),
        "fscg": _save(
            FullSketchCycleGAN(**TINY, resolution=32, style="double", style_info=PROCEDURAL),
            root / "fscg.ckpt",
        ),
    }


@pytest.fixture()
def sketch_dir(tmp_path, paired_images) -> Path:
    _, plain = paired_images
    folder = tmp_path / "in"
    folder.mkdir()
    write_paper_png(folder / "a.png", plain)
    write_paper_png(folder / "b.png", np.ascontiguousarray(plain[:, :101, :133]))
    return folder


def _cfg(overrides: list[str]):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("stylize", overrides=[*overrides, "progress=false", "precision=32"])


class Identity(nn.Module):
    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x


# -- independent patches (PBCG, pix2pix) --------------------------------------------------
def test_tiles_cut_and_join_round_trip(paired_images):
    canvas, grid = build_canvas(paired_images[1], 64, 0, 40)
    tiles = cut_tiles(canvas, grid)
    assert grid.overlap == 0 and tiles.shape == (grid.rows * grid.cols, 1, 64, 64)
    assert np.array_equal(tiles[grid.cols + 1], canvas[:, 64:128, 64:128])
    assert np.array_equal(join_tiles(tiles, grid), canvas)


def test_identity_generator_reproduces_the_input(paired_images):
    plain = paired_images[1]
    result = translate_tiles(plain, torch_translator(Identity()), max_batch=3)
    assert result.styled.shape == plain.shape
    assert np.abs(result.styled - plain).max() <= 1e-6
    assert result.grid.overlap == 0 and result.info.translated > 0
    assert result.info.calls == -(-result.info.translated // 3)


def _roomy(plain: np.ndarray) -> np.ndarray:
    """The sketch with enough paper around it that the whole tile canvas lies inside."""
    return np.pad(plain, ((0, 0), (110, 110), (110, 110)))


def test_each_non_empty_patch_is_translated_on_its_own(paired_images):
    plain = _roomy(paired_images[1])
    seen: list[int] = []

    def mean_fill(batch: np.ndarray) -> np.ndarray:
        seen.append(len(batch))
        return np.broadcast_to(batch.mean(axis=(1, 2, 3), keepdims=True), batch.shape).copy()

    result = translate_tiles(plain, mean_fill)
    canvas, grid = build_canvas(plain, 64, 0, 40)
    tiles, out = cut_tiles(canvas, grid), cut_tiles(_canvas_of(result.styled, grid), grid)
    for tile, styled in zip(tiles, out, strict=True):
        if tile.max() > 50 / 255:
            assert np.allclose(styled, tile.mean(), atol=1e-6)
        else:
            assert np.array_equal(styled, tile)  # empty patches are left alone
    assert sum(seen) == result.info.translated == int((tiles.max(axis=(1, 2, 3)) > 50 / 255).sum())


def _canvas_of(image: np.ndarray, grid) -> np.ndarray:
    """The grid's canvas cut out of an input-frame image (inverse of place_back)."""
    canvas = np.zeros((image.shape[0], *grid.canvas_shape), np.float32)
    (oy, ox), (h, w) = grid.origin, grid.canvas_shape
    y0, y1 = max(oy, 0), min(oy + h, image.shape[1])
    x0, x1 = max(ox, 0), min(ox + w, image.shape[2])
    canvas[:, y0 - oy : y1 - oy, x0 - ox : x1 - ox] = image[:, y0:y1, x0:x1]
    return canvas


def test_changing_one_patch_changes_only_that_patch(paired_images):
    torch.manual_seed(0)
    translate = torch_translator(ResnetGenerator(ngf=4, n_blocks=1))
    plain = _roomy(paired_images[1])
    a = translate_tiles(plain, translate)
    grid = a.grid
    edited = plain.copy()
    # scribble in the middle of the inkiest patch (inside the ink box: the grid stays)
    canvas, _ = build_canvas(plain, 64, 0, 40)
    first = int(np.argmax(cut_tiles(canvas, grid).sum(axis=(1, 2, 3))))
    r, c = divmod(first, grid.cols)
    y, x = r * 64 + grid.origin[0] + 28, c * 64 + grid.origin[1] + 28
    edited[:, y : y + 8, x : x + 8] = 1.0
    b = translate_tiles(edited, translate)
    assert b.grid == grid
    ta, tb = (
        cut_tiles(_canvas_of(a.styled, grid), grid),
        cut_tiles(_canvas_of(b.styled, grid), grid),
    )
    changed = np.flatnonzero(np.abs(ta - tb).max(axis=(1, 2, 3)) > 1e-6)
    assert changed.tolist() == [first]


def test_empty_sketch_comes_back_unchanged():
    blank = np.zeros((1, 40, 50), np.float32)
    result = translate_tiles(blank, torch_translator(Identity()))
    assert result.empty and result.grid is None and np.array_equal(result.styled, blank)


# -- full-sketch CycleGAN --------------------------------------------------
def test_fit_square_and_back(paired_images):
    plain = paired_images[1]
    square, place = fit_square(plain, 256, fill=0.8)
    assert square.shape == (1, 256, 256)
    back = unfit(square, place, plain.shape[1:])
    assert back.shape == plain.shape and np.abs(back - plain).mean() < 0.01
    result = translate_whole(plain, torch_translator(Identity()), 64)
    assert result.styled.shape == plain.shape and result.grid is None
    assert np.corrcoef(result.styled.ravel(), plain.ravel())[0, 1] > 0.8


def test_rotated_stack_and_glyph_sets():
    styled, plain = procedural_glyphs("double", 4.0, charset="AO", seed=0)
    assert styled[0].shape == plain[0].shape == (1, 112, 112)
    stack = rotated_stack(plain, rotation_step=90, resolution=32)
    assert stack.shape == (8, 1, 1, 32, 32) and stack.dtype == np.uint8
    assert all(im.max() > 200 for im in stack[:, 0, 0])
    grid_s, grid_p = aligned_grid(styled, plain, cols=2)
    assert grid_s.shape == grid_p.shape and grid_s.shape[1] * 2 == grid_s.shape[2]
    # the plain strokes lie inside the styled ones' ornament (aligned cells)
    from scipy.ndimage import binary_dilation

    reach = binary_dilation(grid_s[0] > 0.2, iterations=10)
    assert ((grid_p[0] > 0.5) & ~reach).sum() == 0


def test_style_image_sources(tmp_path, paired_images):
    from sketchpatch.data.io import InputError
    from sketchpatch.data.style_source import style_images

    styled, plain = paired_images
    files = {
        "styled": str(write_paper_png(tmp_path / "s.png", styled)),
        "plain": str(write_paper_png(tmp_path / "p.png", plain)),
    }
    pair = style_images(files)
    assert pair.aligned and pair.styled[0].shape == pair.plain[0].shape == styled.shape
    grids = style_images({"builtin": "double", "glyphs": True, "stroke_width": 3})
    assert grids.aligned and grids.styled[0].shape == grids.plain[0].shape
    assert grids.style_info == PROCEDURAL
    with pytest.raises(InputError, match="no style exemplar"):
        style_images({})


# -- every method through the stylization step --------------------------------------------------
METHOD_ARGS = {
    "st": lambda ck: [f"ckpt={ck['st']}"],
    "pbcg": lambda ck: [f"ckpt={ck['cyclegan']}"],
    "pix2pix": lambda ck: [f"ckpt={ck['st']}"],
    "fscg": lambda ck: [f"ckpt={ck['fscg']}"],
    "image_analogies": lambda ck: [
        "image_analogies.exemplar.builtin=double",
        "image_analogies.exemplar.size=96",
        "image_analogies.levels=1",
    ],
    "gpdm": lambda ck: [
        "gpdm.exemplar.builtin=double",
        "gpdm.exemplar.size=96",
        "gpdm.steps=2",
        "gpdm.coarsest=48",
        "gpdm.n_patches=256",
    ],
}


@pytest.mark.parametrize("method", list(METHOD_ARGS))
def test_method_writes_aligned_outputs_and_manifest(method, checkpoints, sketch_dir, tmp_path):
    out = tmp_path / "out"
    cfg = _cfg(
        [f"method={method}", *METHOD_ARGS[method](checkpoints), f"input={sketch_dir}"]
        + [f"output={out}", "truth=true"]
    )
    manifest = stylize(cfg)
    assert [i["stem"] for i in manifest["items"]] == ["a", "b"] and not manifest["failures"]
    for stem in "ab":
        assert Image.open(out / f"{stem}.png").size == Image.open(sketch_dir / f"{stem}.png").size
        assert (out / f"{stem}_truth.png").exists()
    saved = json.loads((out / "manifest.json").read_text())
    assert saved["method"] == method
    grid = saved["items"][0].get("grid")
    if method in ("pbcg", "pix2pix"):
        assert grid["overlap"] == 0 and grid["patch"] == 64
    elif method == "st":
        assert grid["overlap"] == 16
    else:
        assert grid is None


def test_checkpoint_kinds_are_checked(checkpoints, sketch_dir, tmp_path):
    from sketchpatch.models.checkpoint import CheckpointError

    cfg = _cfg(["method=pbcg", f"ckpt={checkpoints['st']}", f"input={sketch_dir}"])
    with pytest.raises(CheckpointError, match="expected 'cyclegan'"):
        build_method(cfg)
    cfg = _cfg(["method=image_analogies", f"input={sketch_dir}"])
    with pytest.raises(Exception, match="no style exemplar"):
        build_method(cfg)


# -- neural style transfer --------------------------------------------------
VGG19_WEIGHTS = os.environ.get("SKETCHPATCH_VGG19")


def _nst_unavailable_reason() -> str:
    try:
        load_vgg19_features(VGG19_WEIGHTS)
    except NSTUnavailable as err:
        return str(err)
    return ""


def test_nst_without_weights_is_a_clear_one_line_error(sketch_dir):
    with pytest.raises(MethodUnavailable) as info:
        build_method(_cfg(["method=nst", f"input={sketch_dir}"]))
    message = str(info.value)
    assert "\n" not in message and "unavailable" in message and "nst.weights=PATH" in message
    with pytest.raises(MethodUnavailable, match="not found"):
        build_method(_cfg(["method=nst", "nst.weights=/no/such/vgg19.pth"]))


def test_nst_rejects_weights_of_another_network(tmp_path):
    path = tmp_path / "other.pth"
    torch.save({"features.0.weight": torch.zeros(3, 3, 3, 3)}, path)
    with pytest.raises(NSTUnavailable, match="not VGG-19 features"):
        load_vgg19_features(path)


TINY_VGG = (4, "M", 6, "M", 8, 8, "M")


def test_nst_optimisation_lowers_the_loss_with_a_tiny_random_vgg(paired_images):
    torch.manual_seed(0)
    features = vgg_features(TINY_VGG).requires_grad_(False)
    assert layer_names(TINY_VGG)[:5] == ["conv1_1", "relu1_1", "pool1", "conv2_1", "relu2_1"]
    styled, plain = paired_images
    settings = NSTSettings(
        steps=12,
        optimizer="adam",
        lr=0.05,
        style_weight=1e3,
        content_layers=("relu3_1",),
        style_layers=("relu1_1", "relu2_1", "relu3_2"),
        max_side=64,
    )
    history: list[float] = []
    out = style_transfer(plain, styled, features, settings, cfg=TINY_VGG, history=history)
    assert out.shape == plain.shape and out.dtype == np.float32
    assert out.min() >= 0.0 and out.max() <= 1.0
    assert len(history) == 12 and history[-1] < history[0]


NST_REASON = _nst_unavailable_reason()


@pytest.mark.skipif(bool(NST_REASON), reason=NST_REASON)
def test_nst_method_with_vgg19_weights(sketch_dir, tmp_path):
    cfg = _cfg(
        ["method=nst", f"nst.weights={VGG19_WEIGHTS}", "nst.steps=5", "nst.max_side=128"]
        + ["nst.exemplar.builtin=double", f"input={sketch_dir}", f"output={tmp_path / 'o'}"]
    )
    manifest = stylize(cfg)
    assert len(manifest["items"]) == 2 and (tmp_path / "o" / "a.png").exists()


# -- training entry of the baselines --------------------------------------------------
@pytest.mark.slow
def test_train_fscg_writes_a_loadable_checkpoint(tmp_path):
    from sketchpatch.train_baseline import train_baseline

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            "train_baseline",
            overrides=[
                "baseline=fscg",
                "style=double",
                "style.stroke_width=3",
                "experiment=smoke",
                "fscg.resolution=32",
                "fscg.rotation_step=120",
                "fscg.batch_size=4",
                "fscg.model.generator.ngf=4",
                "fscg.model.generator.n_blocks=1",
                "fscg.model.discriminator.ndf=4",
                "fscg.model.discriminator.n_layers=2",
                "fscg.model.channels_last=false",
                "fscg.model.log_images_every_n_steps=0",
                "fscg.trainer.max_steps=4",
                "trainer.enable_progress_bar=false",
                "~logger",
                f"paths.output_dir={tmp_path / 'run'}",
                f"paths.cache_dir={tmp_path / 'cache'}",
            ],
        )
    result = train_baseline(cfg)
    assert np.load(result["styled"], mmap_mode="r").shape == (36 * 3, 1, 1, 32, 32)
    generator, meta = load_generator(result["checkpoint"], kind="fscg")
    assert meta["resolution"] == 32 and meta["style_info"] == PROCEDURAL
    assert (tmp_path / "run" / "checkpoint.txt").read_text().strip() == result["checkpoint"]
    assert isinstance(generator, ResnetGenerator)


@pytest.mark.slow
def test_cli_nst_unavailable_exits_2_with_one_line(sketch_dir, tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpatch.stylize",
            "method=nst",
            f"input={sketch_dir}",
            f"output={tmp_path / 'o'}",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1].startswith("error: method nst is unavailable")


@pytest.mark.slow
def test_train_pbcg_on_a_paired_style_gives_a_cyclegan_checkpoint(tmp_path):
    from sketchpatch.train_baseline import train_baseline

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            "train_baseline",
            overrides=[
                "baseline=pbcg",
                "style=double",
                "style.size=160",
                "experiment=smoke",
                "pairing.model.generator.ngf=4",
                "pairing.model.log_images_every_n_steps=0",
                "pairing.trainer.max_epochs=1",
                "trainer.limit_train_batches=1",
                "trainer.enable_progress_bar=false",
                "~logger",
                f"paths.output_dir={tmp_path / 'run'}",
                f"paths.cache_dir={tmp_path / 'cache'}",
            ],
        )
    result = train_baseline(cfg)
    g_ba, meta = load_generator(result["checkpoint"], kind="cyclegan")
    assert meta["style"] == "double" and meta["patch_size"] == 64
    assert (tmp_path / "run" / "checkpoint.txt").read_text().strip() == result["checkpoint"]
