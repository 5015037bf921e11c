"""Unpaired styles end to end: plain domains, patch CycleGAN, pairing stage, caches, resume."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest
import torch

from helpers import compose_cfg, write_paper_png
from sketchpatch.data.io import InputError
from sketchpatch.data.mining import MiningConfig, load_patches
from sketchpatch.data.plain_domain import (
    build_plain_domain,
    check_widths,
    styled_stroke_width,
    target_stroke_width,
)
from sketchpatch.data.procedural import paired_exemplar
from sketchpatch.data.style_source import load_exemplars
from sketchpatch.models.cyclegan import PatchCycleGAN
from sketchpatch.runtime.config_utils import to_container
from sketchpatch.stages.centerline import CentrelineSettings, pair_by_centre_line
from sketchpatch.train import train

SMOKE = ["experiment=smoke", "preview.enabled=false"]
DEJAVU = Path("/usr/share/fonts/truetype/dejavu")


@pytest.fixture(scope="module")
def styled_png(tmp_path_factory) -> Path:
    styled, _ = paired_exemplar("beads", size=256, stroke_width=6, seed=3)
    return write_paper_png(tmp_path_factory.mktemp("style") / "beads.png", styled)


def _unpaired(png: Path) -> list[str]:
    return ["style=unpaired", f"style.styled={png}", "plain=strokes", *SMOKE]


def test_plain_domains_and_width_rules(tmp_path, caplog):
    assert target_stroke_width({"stroke_width": "auto", "width_ratio": 0.5}, 12.0) == 6.0
    assert target_stroke_width({"stroke_width": 4}, 12.0) == 4.0
    strokes = build_plain_domain({"kind": "strokes", "size": 256, "n_images": 2}, {}, 8.0)
    assert len(strokes.images) == 2 and abs(strokes.stroke_width - 8.0) < 2.5
    glyphs = build_plain_domain({"kind": "typeface", "charset": "OIL"}, {}, 0.0)
    assert len(glyphs.images) == 3 and 15 < glyphs.stroke_width < 30  # Aileron, 22.6 px
    write_paper_png(tmp_path / "a.png", strokes.images[0])
    folder = build_plain_domain({"kind": "folder", "images": str(tmp_path)}, {}, 0.0)
    assert folder.name == f"folder-{tmp_path.name}" and len(folder.images) == 1
    with pytest.raises(InputError, match="plain.images"):
        build_plain_domain({"kind": "folder", "images": "???"}, {}, 0.0)
    with caplog.at_level(logging.WARNING):
        assert check_widths(10.0, 12.0, 1.5)
        assert not check_widths(10.0, 30.0, 1.5)
    assert "styled 10.0 px, plain domain 30.0 px" in caplog.text


def test_body_width_sees_through_decoration():
    styled, plain = paired_exemplar("hatched", size=256, stroke_width=6, seed=0)
    lines = styled_stroke_width([styled], "lines")
    body = styled_stroke_width([styled], "body")
    assert lines < 4 < body  # thin hatching lines, thick decorated stroke body
    with pytest.raises(ValueError, match="width_measure"):
        styled_stroke_width([styled], "bogus")


@pytest.mark.slow
def test_unpaired_style_runs_every_stage_then_reuses_them(tmp_path, styled_png, caplog):
    cache = tmp_path / "cache"
    caplog.set_level(logging.INFO)
    first = train(compose_cfg("train", _unpaired(styled_png), tmp_path / "a", cache))
    pairs = load_patches(first["pairs"])
    assert pairs.ndim == 5 and pairs.shape[1:] == (2, 1, 64, 64) and pairs.dtype == np.uint8
    info = json.loads((tmp_path / "a" / "cyclegan" / "pairing.json").read_text())
    assert info["n_pairs"] == len(pairs) and info["plain_domain"] == "strokes"
    assert (tmp_path / "a" / "cyclegan" / "pairs.png").stat().st_size > 0
    assert list((tmp_path / "a" / "cyclegan").rglob("events.*")), "CycleGAN TensorBoard logs"
    ckpt = torch.load(first["checkpoint"], weights_only=True)
    assert ckpt["sketchpatch"]["kind"] == "st"
    assert ckpt["sketchpatch"]["exemplar_stroke_width"] == pytest.approx(first["stroke_width"])
    caplog.clear()
    second = train(compose_cfg("train", _unpaired(styled_png), tmp_path / "b", cache))
    assert "reusing finished CycleGAN stage" in caplog.text
    assert "paired patches from" in caplog.text and second["pairs"] == first["pairs"]
    caplog.clear()
    forced = compose_cfg(
        "train", [*_unpaired(styled_png), "pairing.force=true"], tmp_path / "c", cache
    )
    train(forced)
    assert "training the CycleGAN again" in caplog.text
    assert "reusing finished CycleGAN stage" not in caplog.text


@pytest.mark.slow
def test_interrupted_cyclegan_resumes(tmp_path, styled_png, caplog, monkeypatch):
    cache = tmp_path / "cache"
    original = PatchCycleGAN.training_step

    def power_cut(self, batch, batch_idx):
        if self.global_step >= 8:  # in the second epoch
            raise RuntimeError("power cut")
        return original(self, batch, batch_idx)

    monkeypatch.setattr(PatchCycleGAN, "training_step", power_cut)
    with pytest.raises(RuntimeError, match="power cut"):
        train(compose_cfg("train", _unpaired(styled_png), tmp_path / "a", cache))
    (stage,) = cache.glob("cyclegan-*")
    assert (stage / "last.ckpt").exists() and not (stage / "done.json").exists()
    saved = torch.load(stage / "last.ckpt", weights_only=True)["global_step"]
    assert saved == 8
    monkeypatch.setattr(PatchCycleGAN, "training_step", original)
    caplog.set_level(logging.INFO)
    train(compose_cfg("train", _unpaired(styled_png), tmp_path / "b", cache))
    assert "resuming the interrupted CycleGAN stage" in caplog.text
    done = json.loads((stage / "done.json").read_text())
    assert done["global_step"] == 12  # 2 epochs x 3 batches x (G, D): nothing repeated


@pytest.mark.slow
@pytest.mark.skipif(not (DEJAVU / "DejaVuSans.ttf").exists(), reason="no DejaVu fonts here")
def test_typeface_against_plain_typeface(tmp_path):
    cfg = compose_cfg(
        "train",
        [
            "style=typeface",
            f"style.font={DEJAVU / 'DejaVuSerif-BoldItalic.ttf'}",
            "style.charset=OSGIAB",
            "plain=typeface",
            f"plain.font={DEJAVU / 'DejaVuSans-Bold.ttf'}",
            *SMOKE,
        ],
        tmp_path / "run",
        tmp_path / "cache",
    )
    result = train(cfg)
    info = json.loads((tmp_path / "run" / "cyclegan" / "pairing.json").read_text())
    assert info["plain_domain"] == "typeface-DejaVuSans-Bold"
    assert Path(result["checkpoint"]).exists()


def test_named_typeface_without_font_is_one_actionable_error(tmp_path, monkeypatch, capsys):
    from test_failures import run_main

    monkeypatch.setenv("HOME", str(tmp_path))  # no ~/.local/share/sketchpatch/fonts
    monkeypatch.delenv("SKETCHPATCH_FONTS", raising=False)
    args = [
        "style=glazkrak",
        *SMOKE,
        f"paths.output_dir={tmp_path / 'run'}",
        f"paths.cache_dir={tmp_path / 'cache'}",
    ]
    code, errors, err = run_main("train", args, monkeypatch, capsys)
    assert code == 2 and len(errors) == 1 and "Traceback" not in err
    assert err.strip().splitlines()[-1] == errors[0]
    assert "Glazkrak.ttf" in errors[0] and "~/.local/share/sketchpatch/fonts" in errors[0]
    assert "style.font=PATH" in errors[0]


@pytest.mark.slow
def test_centerline_pairing_trains_without_cyclegan_and_reuses_its_stages(tmp_path, caplog):
    overrides = [
        "style=akronim",
        "style.charset=HEAT",
        "plain=typeface",
        "pairing=centerline",
        "pairing.min_score=0.9",
        *SMOKE,
    ]
    cfg = compose_cfg("train", overrides, tmp_path / "run", tmp_path / "cache")
    with caplog.at_level(logging.INFO):
        result = train(cfg)
    info = json.loads((tmp_path / "run" / "centerline" / "pairing.json").read_text())
    assert info["method"] == "centerline" and not (tmp_path / "run" / "cyclegan").exists()
    assert sorted(info["kept"] + info["dropped"]) == sorted("HEAT")
    assert {"HEAT"[s["index"]] for s in info["scores"] if s["score"] < 0.9} == set(info["dropped"])
    assert abs(result["stroke_width"] - 22.6) < 1.5  # Aileron at cap height 200
    pairs = load_patches(Path(result["pairs"]))
    assert pairs.shape[1:] == (2, 1, 64, 64) and pairs.dtype == np.uint8
    assert not list((tmp_path / "cache").glob("cyclegan*"))
    caplog.clear()
    cfg = compose_cfg("train", overrides, tmp_path / "run2", tmp_path / "cache")
    with caplog.at_level(logging.INFO):
        train(cfg)
    assert "reusing centre-line partners" in caplog.text and "patch cache hit" in caplog.text
    assert info["orientation"] in ("relative", "fixed")  # auto: measured on the pairs
    assert "style.orientation=auto" in caplog.text


def test_centerline_pairs_of_a_page_fixed_style_are_mined_with_the_half_turn(tmp_path):
    overrides = [
        "style=akronim",
        "style.charset=HE",
        "style.orientation=fixed",
        "plain=typeface",
        "pairing=centerline",
        "pairing.min_score=0.5",
        *SMOKE,
    ]
    cfg = compose_cfg("train", overrides, tmp_path / "run", tmp_path / "cache")
    pairs, _, orientation = pair_by_centre_line(
        load_exemplars(to_container(cfg.style), 1, 10**8),
        to_container(cfg.plain),
        to_container(cfg.style),
        MiningConfig(**to_container(cfg.data.mining)),
        CentrelineSettings.from_config(cfg),
        tmp_path / "cache",
        tmp_path / "run",
        orientation=str(cfg.style.orientation),
    )
    info = json.loads((tmp_path / "run" / "centerline" / "pairing.json").read_text())
    assert orientation == info["orientation"] == "fixed"
    assert info["mining"]["rotation_step"] == 180.0 and pairs.exists()


def test_pairing_method_is_checked(tmp_path, styled_png):
    cfg = compose_cfg(
        "train", [*_unpaired(styled_png), "pairing.method=magic"], tmp_path / "r", tmp_path / "c"
    )
    with pytest.raises(ValueError, match="cyclegan or centerline"):
        train(cfg)
