"""Shared fixtures: synthetic exemplars drawn in code (no files, no downloads)."""

from __future__ import annotations

import os

import numpy as np
import pytest
import torch
from skimage.draw import disk, line_aa

# `make test` runs two pytest-xdist workers on a 2-core CPU: each worker, and every process it
# starts, then runs one thread (two OpenMP pools on two cores spin-wait each other)
PARALLEL = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) > 1
if PARALLEL:
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"
torch.set_num_threads(1 if PARALLEL else 2)
# stylize runs eager in tests unless a test asks for another backend: an AOT package build
# takes about half a minute per checkpoint (tests/test_aot_backend.py covers it)
os.environ.setdefault("SKETCHPATCH_BACKEND", "eager")
# ONNX runs float32 in tests on every CPU unless a test asks for int8 (tests/test_onnx_int8.py):
# the same choices on a CPU with int8 dot products as on one without
os.environ.setdefault("SKETCHPATCH_CPU_INT8", "0")


def draw_strokes(size: int = 160, width: int = 5, seed: int = 0) -> np.ndarray:
    """A ``(1, size, size)`` plain ink drawing of random thick lines (ink = 1)."""
    rng = np.random.default_rng(seed)
    img = np.zeros((size, size), np.float32)
    for _ in range(6):
        r0, c0, r1, c1 = rng.integers(10, size - 10, 4)
        rr, cc, val = line_aa(r0, c0, r1, c1)
        img[rr, cc] = np.maximum(img[rr, cc], val)
    from scipy.ndimage import grey_dilation

    img = grey_dilation(img, size=(width, width))
    return img[None]


def stripe_style(plain: np.ndarray) -> np.ndarray:
    """A crude 'styled' version: the stroke thickened with stripes cut out of it."""
    from scipy.ndimage import grey_dilation

    thick = grey_dilation(plain[0], size=(5, 5))
    yy, xx = np.mgrid[: plain.shape[1], : plain.shape[2]]
    stripes = ((yy + xx) % 6 < 3).astype(np.float32)
    styled = thick * stripes
    rr, cc = disk((10, 10), 4, shape=plain.shape[1:])
    styled[rr, cc] = 1.0
    return styled[None].astype(np.float32)


@pytest.fixture(scope="module")
def one_thread():
    """Tiny nets run fastest on one thread (two spin-wait each other on a busy 2-core CPU);
    a module opts in with ``pytestmark = pytest.mark.usefixtures("one_thread")``."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="session")
def paired_images() -> tuple[np.ndarray, np.ndarray]:
    """(styled, plain) ``(1, 160, 160)`` aligned synthetic exemplar."""
    plain = draw_strokes()
    return stripe_style(plain), plain


@pytest.fixture()
def cache_dir(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv("SKETCHPATCH_CACHE", str(path))
    return path


@pytest.fixture(autouse=True)
def _slow_work_is_marked(request, monkeypatch):
    """A test that starts a process or trains a network must carry ``@pytest.mark.slow``, so
    that ``pytest -m "not slow"`` is the fast part (``make test`` runs both)."""
    if request.node.get_closest_marker("slow"):
        return
    import subprocess
    import sys

    def refuse(*args, **kwargs):
        raise AssertionError(
            f"{request.node.nodeid} starts a process or trains: mark it @pytest.mark.slow"
        )

    monkeypatch.setattr(subprocess.Popen, "_execute_child", refuse)
    trainer = sys.modules.get("lightning.pytorch.trainer.trainer")
    if trainer is not None:
        monkeypatch.setattr(trainer.Trainer, "fit", refuse)


def pytest_collection_modifyitems(config, items):
    """Modules with the most ``slow`` tests run first (each module's tests stay together, in
    their order, so module fixtures are built once): under pytest-xdist the last tests to
    finish are then short ones, and no worker idles while the other ends a long run."""
    modules: dict[str, list] = {}
    for item in items:
        modules.setdefault(item.nodeid.split("::")[0], []).append(item)

    def slow_count(group: list) -> int:
        return sum(1 for item in group if item.get_closest_marker("slow"))

    ordered = sorted(modules.values(), key=slow_count, reverse=True)
    items[:] = [item for group in ordered for item in group]
