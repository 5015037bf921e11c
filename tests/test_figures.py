"""Figures and their provenance: every committed figure carries the commit and the command
that made it (PNG text chunks ``sketchpatch:commit`` / ``sketchpatch:command``, written by
``experiments.common.stamp_png``); stamping keeps the pixels; ``python -m experiments.figures
--list`` names every rebuild step, whose outputs are in the repository. Fast (no training),
but they start processes (git, the experiment scripts), hence ``slow``."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, PngImagePlugin

ROOT = Path(__file__).resolve().parents[1]
KEYS = ("sketchpatch:commit", "sketchpatch:command")
# tracked PNGs that are data, not figures: the package's sketches and the tests' fixtures
NOT_FIGURES = ("src/", "tests/")
COPIES = "/outputs/"  # the runs' output copies that figure steps redraw from

pytestmark = pytest.mark.slow


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=300
    )


def tracked_figures() -> list[str]:
    """``git ls-files '*.png'`` but for the package's data; skips without git."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "*.png"], cwd=ROOT, capture_output=True, text=True, timeout=30
        )
    except (OSError, subprocess.SubprocessError) as err:
        pytest.skip(f"git is unavailable here ({err}): the tracked figures are unknown")
    if out.returncode != 0:
        pytest.skip(f"not a git checkout ({out.stderr.strip()}): the tracked figures are unknown")
    return [p for p in out.stdout.split() if not p.startswith(NOT_FIGURES) and COPIES not in p]


def stamp_of(path: Path) -> dict[str, str]:
    with Image.open(path) as im:
        return {k: v for k, v in im.text.items() if k in KEYS}


def unstamped(paths: list[str]) -> list[str]:
    return [p for p in paths if not all(stamp_of(ROOT / p).get(k, "").strip() for k in KEYS)]


def test_every_tracked_figure_carries_its_commit_and_command():
    figures = tracked_figures()
    assert len(figures) >= 40, figures  # the experiments' figures, not a partial listing
    missing = unstamped(figures)
    assert missing == [], "make figures stamps what it rebuilds (experiments.common.stamp_png)"


def _pictures(folder: Path) -> dict[str, Path]:
    """PNGs of every mode the figures use (and a palette one), one with a text chunk and dpi."""
    rng = np.random.default_rng(0)
    paths = {}
    for mode, shape in (("L", (30, 40)), ("RGB", (30, 40, 3)), ("RGBA", (30, 40, 4))):
        paths[mode] = folder / f"{mode}.png"
        Image.fromarray(rng.integers(0, 256, shape, dtype=np.uint8), mode).save(paths[mode])
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", "a plotting library")
    paths["RGBA"].unlink()
    Image.fromarray(rng.integers(0, 256, (30, 40, 4), dtype=np.uint8), "RGBA").save(
        paths["RGBA"], pnginfo=info, dpi=(90, 90)
    )
    paths["P"] = folder / "P.png"
    Image.fromarray(rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)).quantize(16).save(
        paths["P"]
    )
    return paths


def test_stamp_round_trips_and_keeps_the_pixels(tmp_path):
    paths = _pictures(tmp_path)
    before = {}
    for mode, path in paths.items():
        with Image.open(path) as im:
            before[mode] = (im.mode, im.size, im.tobytes(), im.getpalette())
    unmarked = run("-m", "experiments.stamp", "show", str(paths["L"]))
    assert unmarked.returncode == 0, unmarked.stderr
    assert json.loads(unmarked.stdout) == {"path": str(paths["L"])}  # no stamp: nothing
    command = "python -m experiments.some.figure --flag 'a b' ü"
    files = [str(p) for p in paths.values()]
    for _ in range(2):  # stamping again replaces the stamp, it does not add a second one
        done = run("-m", "experiments.stamp", "write", *files, "--command", command,
                   "--commit", "0123abc (with uncommitted changes)")  # fmt: skip
        assert done.returncode == 0, done.stderr
    shown = [json.loads(line) for line in done.stdout.splitlines()]
    assert shown == [
        {"path": f, KEYS[0]: "0123abc (with uncommitted changes)", KEYS[1]: command} for f in files
    ]
    for mode, path in paths.items():
        with Image.open(path) as im:
            assert (im.mode, im.size, im.tobytes(), im.getpalette()) == before[mode], mode
            assert im.text[KEYS[1]] == command
    with Image.open(paths["RGBA"]) as im:
        assert im.text["Software"] == "a plotting library"  # other chunks and dpi kept
        assert round(im.info["dpi"][0]) == 90
    default = run("-m", "experiments.stamp", "write", files[0], "--command", "python -m x")
    assert default.returncode == 0, default.stderr
    commit = json.loads(default.stdout)[KEYS[0]]
    assert commit.strip() and commit != "0123abc (with uncommitted changes)"  # HEAD's


def registered_steps() -> list[str]:
    """The names of the ``Figure(...)`` entries of ``experiments/figures.py`` (read, not run)."""
    tree = ast.parse((ROOT / "experiments" / "figures.py").read_text())
    return [
        node.args[0].value
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", None) == "Figure"
        and node.args
        and isinstance(node.args[0], ast.Constant)
    ]


def test_figures_list_names_every_step_and_its_outputs_exist():
    listed = run("-m", "experiments.figures", "--list")
    assert listed.returncode == 0, listed.stderr
    steps: dict[str, list[str]] = {}
    name = ""
    for line in listed.stdout.splitlines():
        if line.startswith("    "):
            steps[name].append(line.strip())
        elif line.strip():
            name = line.split(":", 1)[0]
            steps[name] = []
    assert list(steps) == registered_steps()
    assert {"learning-curves", "heldout-styles", "builtin-styles"} <= set(steps)
    for name, outputs in steps.items():
        assert outputs, name
        assert [o for o in outputs if not (ROOT / o).is_file()] == [], name
    only = run("-m", "experiments.figures", "--list", "--only", "heldout-styles")
    assert only.stdout.splitlines()[0].startswith("heldout-styles: python -m ")
    bad = run("-m", "experiments.figures", "--only", "no-such-step")
    assert bad.returncode == 2 and "no-such-step" in bad.stderr


def test_readme_captions_name_the_commit_their_figures_carry():
    import re

    text = (ROOT / "README.md").read_text()
    captions = re.findall(r"\*Made at commit `([0-9a-f]{7})[^`]*` by `([^`]+)`\.\* "
                          r"<!-- figure-commit: (\S+) -->", text)  # fmt: skip
    images = re.findall(r"!\[[^\]]*\]\((experiments/[^)]+\.png)\)", text)
    assert images and sorted(c[2] for c in captions) == sorted(images)  # one under each
    listed = subprocess.run(
        ["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True, text=True, timeout=30
    ).stdout.split()
    pages = [
        ROOT / n for n in listed if n != "README.md" and "figure-commit:" in (ROOT / n).read_text()
    ]
    assert pages  # the experiments' pages carry captions too
    for page in pages:
        captions += re.findall(r"\*Made at commit `([0-9a-f]{7})[^`]*` by `([^`]+)`\.\* "
                               r"<!-- figure-commit: (\S+) -->", page.read_text())  # fmt: skip
    for commit, command, path in captions:
        stamp = stamp_of(ROOT / path)
        assert stamp["sketchpatch:commit"].startswith(commit), (path, stamp)
        assert stamp["sketchpatch:command"] == command


def test_every_tracked_figure_is_rebuilt_by_a_figures_step():
    # make figures redraws every committed figure: none is a picture nothing can remake
    listed = run("-m", "experiments.figures", "--list")
    assert listed.returncode == 0, listed.stderr
    outputs = {line.strip() for line in listed.stdout.splitlines() if line.startswith("    ")}
    figures = tracked_figures()
    assert [f for f in figures if f not in outputs] == []
    # each step's command names the script that stamps it: the stamp and the step agree
    for path in figures:
        assert stamp_of(ROOT / path)["sketchpatch:command"].startswith("python -m "), path
