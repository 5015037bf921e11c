"""The evaluation runner on a fake stylization run folder written with Pillow."""

from __future__ import annotations

import json
import logging
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from PIL import Image

from sketchpatch.data.io import InputError
from sketchpatch.evaluate import evaluate, main
from sketchpatch.evaluation.contact_sheet import contact_sheet
from sketchpatch.evaluation.report import align_offset, load_run, read_ink_as_is, score_run
from sketchpatch.imaging.ink import ink_bbox
from sketchpatch.imaging.strokes import resample

CONF = Path(__file__).resolve().parents[1] / "conf"
SIZE = 192
HALF_WIDTH = 5
STRIDE, OVERLAP = 48, 16
LINES = [
    ((20, 16), (20, 176)),
    ((40, 30), (170, 150)),
    ((176, 20), (60, 24)),
    ((90, 170), (180, 110)),
]
EX_LINES = [((16, 20), (170, 40)), ((30, 170), (160, 30)), ((100, 10), (110, 180))]


def draw(lines, hatch=True, phase=0.0, slant=1.0) -> np.ndarray:
    """``(1, SIZE, SIZE)`` ink: thick lines, optionally cut into slanted hatching."""
    yy, xx = np.mgrid[:SIZE, :SIZE].astype(np.float64)
    out = np.zeros((SIZE, SIZE), np.float32)
    for (y0, x0), (y1, x1) in lines:
        length = math.hypot(y1 - y0, x1 - x0)
        uy, ux = (y1 - y0) / length, (x1 - x0) / length
        s = (yy - y0) * uy + (xx - x0) * ux
        t = -(yy - y0) * ux + (xx - x0) * uy
        mask = (np.abs(t) <= HALF_WIDTH) & (s >= -HALF_WIDTH) & (s <= length + HALF_WIDTH)
        if hatch:
            mask &= ((s + slant * t + phase) % 8.0) < 4.0
        out = np.maximum(out, mask.astype(np.float32))
    return out[None]


def seamed() -> np.ndarray:
    """Hatching whose phase and slant are drawn per grid cell (cuts at 8 + 48 k)."""
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[:SIZE, :SIZE]
    cy, cx = (yy - OVERLAP // 2) // STRIDE + 1, (xx - OVERLAP // 2) // STRIDE + 1
    phase = rng.uniform(0, 8, (6, 6))[cy, cx]
    slant = rng.choice([-1.0, 1.0], (6, 6))[cy, cx]
    return draw(LINES, phase=1.0 + phase, slant=slant)


def save(path: Path, ink: np.ndarray) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.rint(255 * (1 - ink[0])).astype(np.uint8)).save(path)
    return str(path)


def grid(origin=(0, 0)) -> dict:
    return {"patch": 64, "overlap": 16, "origin": list(origin)}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A run folder: good, seamed, blank and cropped outputs of one sketch (relative paths)."""
    root = tmp_path_factory.mktemp("run")
    plain, good = draw(LINES, hatch=False), draw(LINES, phase=1.0)
    save(root / "inputs" / "sketch.png", plain)
    save(root / "truth" / "sketch.png", draw(LINES))
    save(root / "exemplar.png", draw(EX_LINES))
    top, left, bottom, right = ink_bbox(good)
    y0, x0 = top - 4, left - 4  # the stylizer crops to the ink plus 4 px
    outputs = {
        "good": good,
        "seamed": seamed(),
        "blank": np.zeros_like(good),
        "cropped": good[:, y0 : bottom + 4, x0 : right + 4],
    }
    items = []
    for stem, ink in outputs.items():
        save(root / f"{stem}.png", ink)
        origin = (-y0, -x0) if stem == "cropped" else (0, 0)
        items.append(
            {
                "stem": stem,
                "input": "inputs/sketch.png",
                "output": f"{stem}.png",
                "truth": "truth/sketch.png",
                "grid": grid(origin),
            }
        )
    manifest = {"style": "hatched", "exemplar": "exemplar.png", "method": "st", "items": items}
    (root / "manifest.json").write_text(json.dumps(manifest))
    return root


def config(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(
            "evaluate",
            overrides=[
                "metrics.style.n_patches=800",
                "metrics.style.n_projections=32",
                *overrides,
            ],
        )


@pytest.fixture(scope="module")
def results(run_dir):
    return evaluate(config(f"run='{run_dir}'"))


def test_evaluate_writes_reports(run_dir, results, capsys):
    for name in ("metrics.json", "metrics.md", "contact_sheet.png"):
        assert (run_dir / name).is_file()
    stored = json.loads((run_dir / "metrics.json").read_text(), parse_constant=float.__call__)
    assert [item["stem"] for item in stored["items"]] == ["good", "seamed", "blank", "cropped"]
    assert stored["style"] == "hatched" and stored["method"] == "st"
    blank = stored["items"][2]["metrics"]
    assert blank["style_distance"] is None  # inf is stored as null
    assert blank["orientation_consistency"] is None  # nan likewise
    table = (run_dir / "metrics.md").read_text()
    assert "| good |" in table and "| **mean** |" in table and "inf" in table
    sheet = Image.open(run_dir / "contact_sheet.png")
    assert sheet.width > 3 * 256 and sheet.height > 4 * 256  # input | output | truth, 4 rows
    assert not (run_dir / ".hydra").exists()


def test_evaluate_ranks_items(results):
    by_stem = {item["stem"]: item["metrics"] for item in results["items"]}
    good, bad, blank = by_stem["good"], by_stem["seamed"], by_stem["blank"]
    assert bad["seam_visibility"] > 1.5 * good["seam_visibility"]
    assert good["orientation_consistency"] > 0.9 > 0.5 > bad["orientation_consistency"]
    assert good["gt_blur_l1"] < bad["gt_blur_l1"] < blank["gt_blur_l1"]
    assert good["gt_ssim"] > bad["gt_ssim"] > blank["gt_ssim"]
    assert good["content_score"] > 0.95 and blank["content_score"] == 0.0
    assert good["style_distance"] < blank["style_distance"] == math.inf
    assert results["mean"]["style_distance"] == math.inf


def test_cropped_output_is_aligned_with_its_input(results):
    by_stem = {item["stem"]: item for item in results["items"]}
    cropped, good = by_stem["cropped"], by_stem["good"]
    assert cropped["offsets"]["input"] == [0, 0]
    assert cropped["grid"]["origin"] == [0, 0]
    for key in ("seam_visibility", "content_score", "orientation_consistency", "gt_ssim"):
        assert cropped["metrics"][key] == pytest.approx(good["metrics"][key], abs=1e-6)


def test_override_folders(run_dir, tmp_path):
    other = tmp_path / "run"
    other.mkdir()
    (other / "good.png").write_bytes((run_dir / "good.png").read_bytes())
    manifest = {
        "style": "x",
        "exemplar": None,
        "method": "y",
        "items": [{"stem": "good", "input": "/nowhere/good.png", "grid": grid()}],
    }
    (other / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError, match="input file /nowhere/good.png does not exist"):
        evaluate(config(f"run='{other}'"))
    save(tmp_path / "plain" / "good.png", draw(LINES, hatch=False))
    save(tmp_path / "styled" / "good.png", draw(LINES))
    out = evaluate(
        config(
            f"run='{other}'",
            f"inputs='{tmp_path / 'plain'}'",
            f"truth='{tmp_path / 'styled'}'",
            f"exemplar='{run_dir / 'exemplar.png'}'",
        )
    )
    metrics = out["items"][0]["metrics"]
    assert {"style_distance", "gt_ssim"} <= set(metrics) and metrics["content_score"] > 0.95


def test_bad_runs_raise_one_line_errors(tmp_path):
    with pytest.raises(InputError, match="run=RUN_DIR is required"):
        evaluate(config())
    with pytest.raises(InputError, match="no such run folder"):
        evaluate(config(f"run='{tmp_path / 'missing'}'"))
    with pytest.raises(InputError, match="no manifest.json"):
        evaluate(config(f"run='{tmp_path}'"))
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(InputError, match="cannot read the manifest"):
        evaluate(config(f"run='{tmp_path}'"))
    (tmp_path / "manifest.json").write_text(json.dumps({"items": [{"stem": "a", "input": "a"}]}))
    with pytest.raises(InputError, match="output file a.png does not exist"):
        evaluate(config(f"run='{tmp_path}'"))
    save(tmp_path / "white.png", np.zeros((1, 20, 20), np.float32))
    with pytest.raises(InputError, match="exemplar holds no ink"):
        evaluate(config(f"run='{tmp_path}'", f"exemplar='{tmp_path / 'white.png'}'"))


def test_main_exits_2_without_traceback(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["evaluate", f"run='{tmp_path / 'missing'}'"])
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    try:
        with pytest.raises(SystemExit) as exc:
            main()
    finally:  # Hydra configured logging and its global state in this process: undo both
        GlobalHydra.instance().clear()
        root.handlers[:] = handlers
        root.setLevel(level)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "no such run folder" in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err


@pytest.mark.slow
def test_cli_subprocess(run_dir, tmp_path):
    small = tmp_path / "run"
    small.mkdir()
    manifest = json.loads((run_dir / "manifest.json").read_text())
    manifest["items"] = [
        {**item, "input": str(run_dir / item["input"]), "truth": None}
        for item in manifest["items"][:1]
    ]
    manifest["exemplar"] = None
    (small / "manifest.json").write_text(json.dumps(manifest))
    (small / "good.png").write_bytes((run_dir / "good.png").read_bytes())
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    env = {**os.environ, "OMP_NUM_THREADS": "2"}
    proc = subprocess.run(
        [sys.executable, "-m", "sketchpatch.evaluate", f"run={small}"],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "| good |" in proc.stdout
    assert (small / "metrics.json").is_file() and (small / "contact_sheet.png").is_file()
    assert list(cwd.iterdir()) == []  # Hydra wrote nothing into the working directory


def test_read_ink_as_is_align_and_sheet(tmp_path):
    ink = draw(LINES)
    path = save(tmp_path / "a.png", ink)
    back = read_ink_as_is(path)
    assert back.shape == (1, SIZE, SIZE) and np.array_equal(back, ink)
    rgb = tmp_path / "c.png"
    Image.fromarray(np.full((8, 8, 3), (255, 0, 0), np.uint8)).save(rgb)
    assert read_ink_as_is(rgb).shape == (3, 8, 8)
    moved = np.roll(ink, (7, -5), axis=(1, 2))[:, 20:150, 10:170]
    # moved[y, x] = ink[y + 20 - 7, x + 10 + 5] -> its (0, 0) sits at ink's (13, 15)
    assert align_offset(ink, moved) == (13, 15)
    sheet = contact_sheet(
        [[ink, None], [ink[:, :50], ink]],
        ["a", "b"],
        tmp_path / "s.png",
        columns=["x", "y"],
        cell=64,
    )
    assert sheet.shape[2] == 3 and sheet.dtype == np.uint8 and (tmp_path / "s.png").is_file()
    with pytest.raises(ValueError, match="labels"):
        contact_sheet([[ink]], [], tmp_path / "t.png")


def test_items_quilted_at_another_scale_are_scored_where_their_patches_met(tmp_path):
    # quilted at half the asked size (stroke.adjust=scale: a sketch with twice the training
    # stroke width), written back at twice that
    at_scale, plain = seamed(), draw(LINES, hatch=False)
    save(tmp_path / "in.png", resample(plain, 2.0))
    save(tmp_path / "out.png", resample(at_scale, 2.0))
    entry = {"stem": "out", "input": "in.png", "output": "out.png", "grid": grid()}
    scores = {}
    for scale in (None, 0.5):
        item = entry if scale is None else {**entry, "stroke_scale": scale}
        (tmp_path / "manifest.json").write_text(json.dumps({"items": [item]}))
        run = load_run(tmp_path)
        scores[scale] = score_run(run)["items"][0]["metrics"]["seam_visibility"]
        assert run.items[0].output.shape[1:] == (
            at_scale.shape[1:] if scale else (2 * SIZE, 2 * SIZE)
        )
    assert scores[0.5] > 1.5 and scores[0.5] > scores[None] + 0.3
    (tmp_path / "manifest.json").write_text(json.dumps({"items": [{**entry, "stroke_scale": 0}]}))
    with pytest.raises(InputError, match="bad 'stroke_scale' 0"):
        load_run(tmp_path)


def test_contact_sheet_of_ink_is_saved_with_one_grey_channel(tmp_path):
    ink = np.zeros((1, 32, 32), np.float32)
    ink[0, 8:24, 14:18] = 1.0
    pixels = contact_sheet([[ink, None]], ["row"], tmp_path / "s.png", cell=32)
    saved = Image.open(tmp_path / "s.png")
    assert saved.mode == "L" and np.array_equal(np.asarray(saved), pixels[..., 0])
    colour = np.stack([ink[0], ink[0] * 0, ink[0] * 0])  # a red stroke keeps its colour
    contact_sheet([[colour]], ["row"], tmp_path / "c.png", cell=32)
    assert Image.open(tmp_path / "c.png").mode == "RGB"
