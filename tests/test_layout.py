"""The code base's shape: no import cycles, entry points imported by nothing, one place for
each default, stylize's help listing only what stylization reads."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from helpers import CONF
from sketchpatch.inference.sketch import QuiltSettings

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "sketchpatch"
ENTRY_POINTS = {
    f"{PACKAGE}.{name}"
    for name in ("train", "stylize", "evaluate", "train_baseline", "web.__main__")
}
TESTS = Path(__file__).resolve().parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (anywhere in the file)."""
    files = {_module_name(p): p for p in (SRC / PACKAGE).rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            deps |= {t for t in targets if t in files and t != name}
        graph[name] = deps
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (as a list of modules), or None."""
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                return [*stack[stack.index(dep) :], dep]
            if dep not in state and (cycle := visit(dep)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_no_import_cycles():
    assert find_cycle(import_graph()) is None


def test_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def test_no_module_imports_an_entry_point():
    graph = import_graph()
    assert {m: deps & ENTRY_POINTS for m, deps in graph.items() if deps & ENTRY_POINTS} == {}


def test_no_test_imports_an_experiment_script():
    for path in TESTS.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("experiments"), path
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("experiments") for a in node.names), path
            elif isinstance(node, ast.Attribute):  # importlib's spec_from_file_location
                assert node.attr != "spec_from_file_location", path


def test_stylize_yaml_defaults_are_the_settings_defaults():
    """conf/stylize.yaml writes the numbers of QuiltSettings (quilting constants) once more:
    they must agree."""
    cfg = OmegaConf.load(CONF / "stylize.yaml")
    d = QuiltSettings()
    assert (cfg.grid.overlap, cfg.grid.pad) == (d.overlap, d.pad)
    assert (cfg.paste_keep, cfg.margins, cfg.batch) == (d.paste_keep, d.margins, d.max_batch)
    assert (cfg.clean_paper, cfg.clean_detached) == (d.clean_paper, d.clean_detached)
    assert (cfg.crop.enabled, cfg.crop.margin) == (d.crop, d.crop_margin)
    assert (cfg.stroke.adjust, cfg.seed_orientation) == (d.stroke_adjust, d.seed_orientation)


@pytest.mark.slow
def test_stylize_help_lists_only_stylization_groups():
    proc = subprocess.run(
        [sys.executable, "-m", "sketchpatch.stylize", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    groups = proc.stdout.split("== Configuration groups ==")[1].split("== Config ==")[0]
    listed = {
        line.split(":")[0]: line.split(":")[1].strip()
        for line in groups.splitlines()
        if ":" in line and not line.startswith("Compose")
    }
    names = ("method", "order")
    expected = {g: ", ".join(sorted(p.stem for p in (CONF / g).glob("*.yaml"))) for g in names}
    assert listed == expected
