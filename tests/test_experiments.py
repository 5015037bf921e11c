"""The recorded experiments still run: a tiny paper-table run as a command line (tests never
import an experiment script)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TINY_TABLE = ["--styles", "double", "--sketches", "spiral", "--sketch-size", "160",
              "--exemplar-size", "160", "--steps", "2", "--ngf", "4", "--n-blocks", "1",
              "--ndf", "4", "--batch", "8", "--cell", "96"]  # fmt: skip


def _paper_table(out: Path, cwd: Path) -> dict:
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.quality.paper_table.run", *TINY_TABLE]
        + ["--out", str(out)],
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "src")])},
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((out / "results.json").read_text())


@pytest.mark.slow
def test_tiny_paper_table_writes_tables_and_reuses_checkpoints(tmp_path):
    out = tmp_path / "table"
    results = _paper_table(out, tmp_path)
    cells = results["metrics"]["double"]
    assert {"recon", "full", "full_indep", "nohyb", "truth", "input"} <= set(cells)
    assert "### Style `double`" in (out / "results.md").read_text()
    for name in results["contact_sheets"]:
        assert (out / name).is_file()
    truth, plain = cells["truth"]["mean"], cells["input"]["mean"]
    assert truth["gt_blur_l1"] == 0 and truth["gt_ssim"] == pytest.approx(1.0)
    assert plain["content_score"] == pytest.approx(1.0) and plain["gt_blur_l1"] > 0
    records = results["trainings"]["double"]
    assert records["recon"]["global_step"] == 2 and records["full"]["global_step"] == 4
    assert not records["full"]["loaded"]
    timing = results["timing"]["double"]["spiral"]
    assert timing["wavefront_fp32"]["forward_calls"] < timing["sequential_fp32"]["patches"]
    # a second run finds the checkpoints trained with the same overrides and does not retrain
    again = _paper_table(out, tmp_path)["trainings"]["double"]
    assert again["full"]["loaded"] and again["full"]["checkpoint"] == records["full"]["checkpoint"]


@pytest.mark.slow
def test_learning_curves_replot_a_held_out_record_with_its_defect_measures(tmp_path):
    metrics = ("seam_visibility", "gt_ssim", "style_distance", "content_spurious",
               "content_coverage", "seam_excess", "recall_2px", "knot_peak", "fragments",
               "element_error", "joint_recall")  # fmt: skip
    rows = [
        {"style": "ticks", "size": "small", "variant": "", "batches": b, "cpu_s": 60.0 * b,
         "split": "validation", "truth_seams": 1.0, "mean": {m: 0.5 + b / 10 for m in metrics}}
        for b in (250, 500)
    ]  # fmt: skip
    results = tmp_path / "heldout_validation.json"
    results.write_text(json.dumps({"machine": "test CPU", "rows": rows}))
    proc = subprocess.run(
        [sys.executable, "-m", "experiments.quality.learning_curve.run", "--replot",
         "--results", str(results)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
        env={**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "src")])},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "heldout_validation_ticks.png").is_file()  # its own curve file
    assert not (tmp_path / "curve_ticks.png").exists()
    table = (tmp_path / "heldout_validation.md").read_text()
    assert "| recall_2px | knot_peak | fragments | element_error | joint_recall |" in table
