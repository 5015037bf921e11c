"""The code base's shape: the layer order of docs/architecture.md, no import cycles (module
or package), entry points imported by nothing, one place for each default, stylize's help
listing only what stylization reads.

Every import statement counts, wherever it stands in a file: at module level, inside a
function (deferred for start-up time, it is still a dependency when the function runs) and
under ``TYPE_CHECKING`` (a reader of the annotation needs the other package too). Imports by
name at run time (``importlib``, ``preload``, ``_target_`` strings in ``conf/``) do not."""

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

# The package's layers, top to bottom (docs/architecture.md, "Layers"): a package imports
# only packages of the layers below its own, none of its own layer or above. The root's
# modules count as one package each (api); the entry points sit above every layer.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("app", "web"),  # the command line's contract, config checks, methods; the web demo
    ("api",),  # Stylizer, the Python API
    ("baselines",),  # the methods the paper compares with, and their training
    ("inference", "stages"),  # the stylization engine; the stages before ST training
    ("training",),  # Lightning Trainer wiring, callbacks, orientation augmentation
    ("runtime",),  # backends, precision, CPU facts, caches, atomic files, config helpers
    ("models", "evaluation"),  # LightningModules, checkpoints; metrics and reports
    ("quilting", "data"),  # numpy quilting; image I/O, exemplars, mining, datasets
    ("nn", "imaging", "assets"),  # plain nn.Modules; ink helpers; shipped files
)
ROOT_MODULES = {"__init__", "api", "train", "stylize", "evaluate", "train_baseline"}

# The upward imports that stay, as (importing module, imported module). The test fails when
# any other appears, and when one of these is gone (then delete it here).
ALLOWED_UPWARD: set[tuple[str, str]] = set()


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


def package_of(module: str) -> str | None:
    """The package a module belongs to for the layer order: ``sketchpatch.data.io`` -> ``data``,
    a root module is its own (``sketchpatch.api`` -> ``api``); None for the package root."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def layer_of(package: str) -> int:
    """Index of ``package``'s layer in :data:`LAYERS` (0 = top)."""
    return next(i for i, layer in enumerate(LAYERS) if package in layer)


def cross_package_imports(graph: dict[str, set[str]]) -> set[tuple[str, str]]:
    """``(importer, imported)`` module pairs of ``graph`` in two different packages, entry
    points left out (they may import anything and are imported by nothing)."""
    pairs = set()
    for module, deps in graph.items():
        if module in ENTRY_POINTS or package_of(module) is None:
            continue
        for dep in deps:
            if package_of(dep) not in (None, package_of(module)):
                pairs.add((module, dep))
    return pairs


def upward_imports(graph: dict[str, set[str]]) -> set[tuple[str, str]]:
    """The cross-package imports of ``graph`` into the importer's own layer or above."""
    return {
        (a, b)
        for a, b in cross_package_imports(graph)
        if layer_of(package_of(b)) <= layer_of(package_of(a))
    }


def package_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """Package -> the packages it imports, the allowed upward imports left out."""
    packages: dict[str, set[str]] = {p: set() for layer in LAYERS for p in layer}
    for a, b in cross_package_imports(graph) - ALLOWED_UPWARD:
        packages[package_of(a)].add(package_of(b))
    return packages


def test_package_root_holds_the_api_and_the_entry_points_only():
    assert {p.stem for p in (SRC / PACKAGE).glob("*.py")} <= ROOT_MODULES


def test_every_package_has_one_layer():
    listed = [p for layer in LAYERS for p in layer]
    assert len(listed) == len(set(listed))
    packages = {package_of(m) for m in import_graph()} - {None}
    packages -= {m.split(".")[1] for m in ENTRY_POINTS if m.count(".") == 1}
    assert packages == set(listed), "place each package in LAYERS (and docs/architecture.md)"


def test_no_package_imports_its_own_layer_or_above():
    found = upward_imports(import_graph())
    assert found - ALLOWED_UPWARD == set(), "an import against the layer order"
    assert ALLOWED_UPWARD - found == set(), "gone: remove it from ALLOWED_UPWARD"


def test_no_package_cycles():
    assert find_cycle(package_graph(import_graph())) is None


def test_layer_check_finds_an_upward_import():
    graph = {
        "sketchpatch.data.io": {"sketchpatch.imaging.ink", "sketchpatch.inference.sketch"},
        "sketchpatch.quilting.grid": {"sketchpatch.data.io"},  # same layer
        "sketchpatch.inference.sketch": {"sketchpatch.data.io"},
    }
    assert upward_imports(graph) == {
        ("sketchpatch.data.io", "sketchpatch.inference.sketch"),
        ("sketchpatch.quilting.grid", "sketchpatch.data.io"),
    }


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


def test_stylize_settings_have_one_home():
    """conf/stylize.yaml writes none of the stylization settings: they come from the fields of
    QuiltSettings (app/configs.py, through Hydra's ConfigStore), so a composed config holds
    exactly the code's defaults and there is nothing to keep in sync."""
    from hydra import compose, initialize_config_dir

    from sketchpatch.app.configs import register_configs, stylize_defaults
    from sketchpatch.data.io import DEFAULT_MAX_PIXELS
    from sketchpatch.inference.limits import LIMITS

    yaml = OmegaConf.load(CONF / "stylize.yaml")
    written = [lim.key for lim in LIMITS.values() if OmegaConf.select(yaml, lim.key) is not None]
    assert written == [], "stylize.yaml restates a setting of QuiltSettings"
    register_configs()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("stylize", overrides=["input=x", "grid.overlap=12"])
    d = QuiltSettings()
    assert cfg.grid.overlap == 12  # overrides still apply
    assert (cfg.grid.pad, cfg.grid.strip, cfg.paste_keep) == (d.pad, d.strip, d.paste_keep)
    assert (cfg.margins, cfg.batch, cfg.seam) == (d.margins, d.max_batch, d.seam)
    assert (cfg.clean_paper, cfg.clean_detached) == (d.clean_paper, d.clean_detached)
    assert (cfg.crop.enabled, cfg.crop.margin) == (d.crop, d.crop_margin)
    assert (cfg.stroke.adjust, cfg.seed_orientation) == (d.stroke_adjust, d.seed_orientation)
    assert (cfg.order.name, cfg.max_pixels) == (d.order, DEFAULT_MAX_PIXELS)
    assert OmegaConf.to_container(cfg)["grid"].keys() == stylize_defaults()["grid"].keys()
    assert "max_pixels" not in OmegaConf.load(CONF / "data" / "default.yaml")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        assert compose("train").data.max_pixels == DEFAULT_MAX_PIXELS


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


def test_hydra_is_used_through_its_public_api_only():
    """No module imports Hydra's private ``hydra._internal`` (an upgrade may change it)."""
    private = []
    for path in sorted((SRC / "sketchpatch").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            private += [f"{path.name}: {n}" for n in names if n.startswith("hydra._internal")]
    assert not private, private
