"""A normal (non-editable) install: stylizing with a shipped model never writes inside the
installed package, whatever the backend; its caches go to the user cache folder."""

from __future__ import annotations

import hashlib
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
BACKENDS = [("eager", "32"), ("onnx", "32"), ("onnx", "int8"), ("aot", "32")]


def tree_digest(folder: Path) -> dict[str, str]:
    """``{relative path: blake2b of its bytes}`` of every file below ``folder``."""
    return {
        str(p.relative_to(folder)): hashlib.blake2b(p.read_bytes(), digest_size=16).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def make_read_only(folder: Path) -> None:
    """Clear every write bit below ``folder`` (root may still write: the digest is the check)."""
    for p in [folder, *folder.rglob("*")]:
        mode = p.stat().st_mode
        p.chmod(mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The package installed from this checkout into a read-only folder of its own."""
    target = tmp_path_factory.mktemp("site-packages")
    done = subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation"]
        + ["--no-compile", "--target", str(target), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert (target / "sketchpatch" / "assets" / "checkpoints" / "beads.ckpt").is_file()
    make_read_only(target)
    yield target
    for p in [target, *target.rglob("*")]:  # let pytest remove it again
        p.chmod(p.stat().st_mode | stat.S_IWUSR)


@pytest.mark.slow
@pytest.mark.parametrize(("backend", "precision"), BACKENDS)
def test_stylize_writes_nothing_inside_the_installed_package(
    installed, tmp_path, backend, precision
):
    before = tree_digest(installed / "sketchpatch")
    ink = np.zeros((96, 128), np.uint8)
    ink[40:48, 8:120] = 255
    Image.fromarray(255 - ink).save(tmp_path / "s.png")
    cache = tmp_path / "user-cache"
    env = {
        **os.environ,
        "PYTHONPATH": str(installed),  # ahead of the editable install of this checkout
        "SKETCHPATCH_CACHE": str(cache),
        "SKETCHPATCH_BACKEND": backend,
        "OMP_NUM_THREADS": "1",
    }
    code = (
        "import sys, sketchpatch.stylize as s; "
        "print('FROM=' + s.__file__, file=sys.stderr); "
        "sys.argv = ['sketchpatch.stylize', *sys.argv[1:]]; s.main()"
    )
    args = ["style=beads", "input=s.png", "output=out", "progress=false", "device=cpu"]
    done = subprocess.run(
        [sys.executable, "-c", code, *args, f"precision={precision}"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"FROM={installed}" in done.stderr  # the installed copy ran, not this checkout
    assert (tmp_path / "out" / "s.png").is_file()
    assert tree_digest(installed / "sketchpatch") == before
    if backend == "aot":
        assert any(cache.rglob("*.pt2")), sorted(cache.rglob("*"))  # the AOT package's home
