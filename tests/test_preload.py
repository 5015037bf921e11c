"""Background imports (sketchpatch.runtime.preload) and what a plain stylize call imports before
its first patch is translated."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from sketchpatch.runtime.preload import preload

SRC = Path(__file__).resolve().parents[1] / "src"


def test_preload_imports_in_a_thread_and_skips_what_is_there(tmp_path, monkeypatch):
    (tmp_path / "preload_probe_module.py").write_text("VALUE = 42\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "preload_probe_module", raising=False)
    thread = preload(["preload_probe_module", "no_such_module_anywhere"])
    assert thread is not None and thread.daemon
    thread.join(timeout=30)
    assert not thread.is_alive()
    assert sys.modules["preload_probe_module"].VALUE == 42  # the missing one did not stop it
    assert "no_such_module_anywhere" not in sys.modules
    assert preload(["preload_probe_module", "json"]) is None  # all there: no thread


@pytest.mark.slow
def test_no_scipy_or_skimage_before_translation():
    # the CLI's modules, the canvas and the BFS traversal of a sketch: what runs before the
    # first patch is translated (scipy.ndimage is then preloaded beside the translation)
    code = (
        "import sys, numpy as np\n"
        "import sketchpatch.stylize, sketchpatch.app.methods, sketchpatch.inference.run\n"
        "from sketchpatch.quilting import build_canvas, make_traversal\n"
        "ink = np.zeros((1, 200, 260), np.float32); ink[0, 40:48, 10:250] = 1\n"
        "ink[0, 120:180, 100:106] = 1\n"
        "canvas, grid = build_canvas(ink)\n"
        "t = make_traversal('bfs', canvas, grid, 0)\n"
        "assert len(t.roots) == 2, t.roots\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('scipy', 'skimage')))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"  # neither imported at all
