"""experiments/paper_table.py: independent-patch translation, training overrides, a tiny run."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from helpers import compose_cfg

SCRIPT = Path(__file__).resolve().parents[1] / "experiments" / "paper_table.py"


@pytest.fixture(scope="module")
def paper_table():
    spec = importlib.util.spec_from_file_location("paper_table", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["paper_table"] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop("paper_table", None)


def _sketch() -> np.ndarray:
    ink = np.zeros((1, 150, 170), np.float32)
    ink[0, 30:36, 20:150] = 1.0  # a horizontal bar
    ink[0, 30:120, 100:106] = 0.8  # a vertical bar
    return ink


def test_independent_identity_reproduces_the_sketch(paper_table):
    sketch = _sketch()
    calls = []

    def identity(batch: np.ndarray) -> np.ndarray:
        calls.append(batch.shape[0])
        return batch.copy()

    out, origin = paper_table.translate_independent(sketch, identity, patch=64, pad=40)
    assert out.shape == sketch.shape and out.dtype == np.float32
    np.testing.assert_array_equal(out, sketch)
    assert origin == (30 - 40, 20 - 40)
    # ink box 90 x 130 + 2 * 40 pad -> 3 x 4 tiles; only the tiles holding ink are translated
    assert sum(calls) < 12 and all(n <= 64 for n in calls)


def test_independent_pastes_whole_tiles_without_stitching(paper_table):
    sketch = _sketch()

    def solid(batch: np.ndarray) -> np.ndarray:
        return np.ones_like(batch)

    out, (y0, x0) = paper_table.translate_independent(sketch, solid, patch=64, pad=40)
    ys, xs = np.nonzero(out[0])
    # every inked pixel lies on a tile that is all ink, tiles start on the 64 px lattice
    assert (out[0][sketch[0] > 0.5] == 1).all()
    assert set(np.unique((ys - y0) // 64)) <= {0, 1, 2}
    tiles = {((y - y0) // 64, (x - x0) // 64) for y, x in zip(ys, xs, strict=True)}
    for r, c in tiles:
        window = out[
            0, max(y0 + 64 * r, 0) : y0 + 64 * (r + 1), max(x0 + 64 * c, 0) : x0 + 64 * (c + 1)
        ]
        assert (window == 1).all()
    blank = np.zeros_like(sketch)
    same, origin = paper_table.translate_independent(blank, solid)
    assert not same.any() and origin == (0, 0)


@pytest.mark.parametrize(
    ("training", "loss", "rule", "steps"),
    [("recon", "recon", "reference", 40), ("full", "full", "reference", 80),
     ("full_nohybrid", "full", "none", 80), ("recon_disc", "recon_disc", "reference", 80)],
)  # fmt: skip
def test_train_overrides_compose_to_the_same_batches(
    paper_table, tmp_path, training, loss, rule, steps
):
    args = paper_table.parse_args(["--steps", "40", "--ngf", "8", "--out", str(tmp_path)])
    overrides = paper_table.train_overrides("hatched", training, args)
    cfg = compose_cfg("train", overrides, tmp_path / "run", tmp_path / "cache")
    assert cfg.style.pattern == "hatched" and cfg.data.hybrid.rule == rule
    expected = {"recon": (0, 0), "recon_disc": (1, 0), "recon_blur": (0, 1), "full": (1, 1)}
    assert (cfg.loss.w_disc > 0, cfg.loss.w_blur > 0) == tuple(map(bool, expected[loss]))
    # optimiser steps: 2 per batch with a discriminator, so every loss set sees 40 batches
    assert cfg.trainer.max_steps == steps
    assert cfg.model.schedule.n_constant + cfg.model.schedule.n_decay == 40
    assert cfg.model.generator.ngf == 8 and cfg.model.schedule.unit == "step"


@pytest.mark.slow
def test_tiny_run_writes_tables_and_reuses_checkpoints(paper_table, tmp_path, monkeypatch):
    threads = torch.get_num_threads()
    monkeypatch.chdir(tmp_path)
    argv = ["--styles", "double", "--sketches", "spiral", "--sketch-size", "160",
            "--exemplar-size", "160", "--steps", "2", "--ngf", "4", "--n-blocks", "1",
            "--ndf", "4", "--batch", "8", "--cell", "96"]  # fmt: skip
    argv += ["--out", str(tmp_path / "table")]
    try:
        results = paper_table.main(argv)
        out = tmp_path / "table"
        stored = json.loads((out / "results.json").read_text())
        assert set(stored["metrics"]["double"]) == set(paper_table.CELLS)
        assert "### Style `double`" in (out / "results.md").read_text()
        for name in stored["contact_sheets"]:
            assert (out / name).is_file()
        cells = results["metrics"]["double"]
        truth, plain = cells["truth"]["mean"], cells["input"]["mean"]
        assert truth["gt_blur_l1"] == 0 and truth["gt_ssim"] == pytest.approx(1.0)
        assert plain["content_score"] == pytest.approx(1.0) and plain["gt_blur_l1"] > 0
        records = results["trainings"]["double"]
        assert records["recon"]["global_step"] == 2 and records["full"]["global_step"] == 4
        timing = results["timing"]["double"]["spiral"]
        assert timing["wavefront_fp32"]["forward_calls"] < timing["sequential_fp32"]["patches"]
        # a second call finds the checkpoint with the same overrides and does not retrain
        args = paper_table.parse_args(argv)
        again = paper_table.train_or_load("double", "full", args)
        assert again["loaded"] and again["checkpoint"] == records["full"]["checkpoint"]
    finally:
        torch.set_num_threads(threads)


def test_independent_matches_the_patchwise_baseline_when_present(paper_table):
    patchwise = pytest.importorskip("sketchpatch.baselines.patchwise")
    sketch = _sketch()

    def invert(batch: np.ndarray) -> np.ndarray:
        return 1.0 - batch

    ours, origin = paper_table.translate_independent(sketch, invert, patch=64, pad=40)
    theirs = patchwise.translate_tiles(sketch, invert, patch=64, pad=40)
    # the same tiling (build_canvas with overlap 0) and the same inked tiles translated
    assert tuple(theirs.grid.origin) == origin
    np.testing.assert_array_equal(ours, theirs.styled)


def test_independent_clean_level_removes_faint_grey_on_paper_only(paper_table):
    sketch = _sketch()

    def greyish(batch: np.ndarray) -> np.ndarray:
        return np.maximum(batch, 0.1)

    raw, _ = paper_table.translate_independent(sketch, greyish)
    clean, _ = paper_table.translate_independent(sketch, greyish, clean_level=0.15)
    assert (raw[sketch == 0] > 0).any()  # inked tiles left faint grey on the paper
    assert not clean[sketch == 0].any()
    np.testing.assert_array_equal(clean[sketch > 0], raw[sketch > 0])
