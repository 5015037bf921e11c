"""A plain ``stylize`` run skips ``@hydra.main`` but leaves the run folder Hydra would leave."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf
from PIL import Image

import sketchpatch.app.cli
from sketchpatch import stylize as stylize_cli

LOG_LINE = re.compile(r"^\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}\]\[[\w.]+\]\[[A-Z]+\] - ")


@pytest.fixture()
def direct_calls(monkeypatch) -> list[int]:
    """Counts the runs that took the direct path."""
    calls: list[int] = []
    real = sketchpatch.app.cli._run_job

    def spy(task, cfg):
        calls.append(1)
        return real(task, cfg)

    monkeypatch.setattr(sketchpatch.app.cli, "_run_job", spy)
    return calls


def run(folder: Path, args: list[str], monkeypatch) -> int:
    folder.mkdir()
    ink = np.full((80, 100), 255, np.uint8)
    ink[30:40, 10:90] = 0
    Image.fromarray(ink).save(folder / "s.png")
    monkeypatch.chdir(folder)
    monkeypatch.setattr(sys, "argv", ["sketchpatch.stylize", *args])
    try:
        stylize_cli.main()
    except SystemExit as exit_:
        return int(exit_.code or 0)
    return 0


def hydra_files(folder: Path) -> dict[str, dict]:
    out = {}
    for name in ("config", "hydra", "overrides"):
        cfg = OmegaConf.to_container(OmegaConf.load(folder / "out" / ".hydra" / f"{name}.yaml"))
        out[name] = cfg
    runtime = out["hydra"]["hydra"]["runtime"]
    runtime.pop("output_dir"), runtime.pop("cwd")
    return out


def test_direct_run_writes_what_hydra_writes(tmp_path, monkeypatch, direct_calls):
    args = ["style=double", "input=s.png", "output=out", "backend=eager", "progress=false"]
    assert run(tmp_path / "direct", args, monkeypatch) == 0
    assert direct_calls == [1]
    # a hydra.* override goes through @hydra.main (the value is Hydra's default anyway)
    assert run(tmp_path / "hydra", [*args, "hydra.job.chdir=false"], monkeypatch) == 0
    assert direct_calls == [1]
    direct, hydra = hydra_files(tmp_path / "direct"), hydra_files(tmp_path / "hydra")
    assert direct["config"] == hydra["config"] and direct["overrides"] == hydra["overrides"]
    assert hydra["hydra"]["hydra"]["overrides"]["hydra"] == [
        "hydra.job.chdir=false",
        "hydra.mode=RUN",
    ]
    assert direct["hydra"]["hydra"]["overrides"]["hydra"] == ["hydra.mode=RUN"]
    for side in (direct, hydra):
        side["hydra"]["hydra"]["overrides"]["hydra"] = []
    assert direct["hydra"] == hydra["hydra"]
    for side in ("direct", "hydra"):
        files = {p.name for p in (tmp_path / side / "out").iterdir()}
        assert files == {".hydra", "s.png", "manifest.json", "stylize.log"}
        lines = (tmp_path / side / "out" / "stylize.log").read_text().splitlines()
        assert lines and all(LOG_LINE.match(line) for line in lines), lines


def test_flags_go_through_hydra(tmp_path, monkeypatch, capsys, direct_calls):
    assert run(tmp_path / "cfg", ["input=s.png", "--cfg", "job"], monkeypatch) == 0
    assert "backend:" in capsys.readouterr().out and direct_calls == []
    assert not (tmp_path / "cfg" / "stylized").exists()


@pytest.mark.slow
def test_stdout_lists_the_written_files_and_a_closed_reader_is_no_error(tmp_path):
    for name in ("a", "b"):
        ink = np.full((80, 100), 255, np.uint8)
        ink[30:40, 10:90] = 0
        (tmp_path / "in").mkdir(exist_ok=True)
        Image.fromarray(ink).save(tmp_path / "in" / f"{name}.png")
    src = str(Path(stylize_cli.__file__).resolve().parents[1])
    env = {"PYTHONPATH": src, "OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
    cmd = [sys.executable, "-m", "sketchpatch.stylize", "style=double", "input=in"]
    cmd += ["output=out", "backend=onnx", "progress=false"]
    done = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == ["out/a.png", "out/b.png"]  # no log lines there
    assert any(LOG_LINE.match(line) for line in done.stderr.splitlines())  # the log is here
    # a reader that is gone before the listing (``| head -0``): exit 0, no traceback
    read, write = os.pipe()
    os.close(read)
    closed = subprocess.run(cmd, cwd=tmp_path, env=env, stdout=write, stderr=subprocess.PIPE)
    os.close(write)
    assert closed.returncode == 0 and b"Traceback" not in closed.stderr, closed.stderr
