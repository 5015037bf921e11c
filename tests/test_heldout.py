"""The held-out plain sketches (``sketchpatch.data.heldout``): two disjoint splits of clean
uniform-width line drawings, each file with its source and a permissive licence, shipped as
package data."""

from __future__ import annotations

import fnmatch
from collections import Counter

import numpy as np
import pytest
from PIL import Image

from sketchpatch.data.heldout import (
    HELDOUT_SPLITS,
    heldout_dir,
    heldout_manifest,
    heldout_names,
    load_heldout,
)
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.imaging.strokes import estimate_stroke_width

PERMISSIVE = {"MIT", "ISC", "Apache-2.0", "BSD-2-Clause", "BSD-3-Clause", "CC0-1.0"}
SIZE = 384


@pytest.fixture(scope="module")
def sketches() -> dict[str, dict[str, np.ndarray]]:
    return {split: load_heldout(split) for split in HELDOUT_SPLITS}


@pytest.fixture(scope="module")
def manifest() -> dict:
    return heldout_manifest()


def test_splits_are_large_enough_and_disjoint():
    names = {split: heldout_names(split) for split in HELDOUT_SPLITS}
    assert HELDOUT_SPLITS == ("validation", "test")
    assert all(len(n) >= 32 for n in names.values()), {s: len(n) for s, n in names.items()}
    assert not set(names["validation"]) & set(names["test"])


def test_unknown_split_is_refused():
    with pytest.raises(ValueError, match="validation"):
        heldout_names("train")
    with pytest.raises(ValueError, match="unknown held-out split"):
        load_heldout("../test")


def test_every_file_has_a_manifest_entry_with_a_permissive_licence(manifest):
    entries = {e["file"]: e for e in manifest["files"]}
    files = {f"{s}/{n}.png" for s in HELDOUT_SPLITS for n in heldout_names(s)}
    assert set(entries) == files
    for file, entry in entries.items():
        assert entry["split"] == file.split("/")[0]
        assert entry["licence"] in PERMISSIVE, file
        assert entry["version"] and entry["source"].endswith(".svg"), file
        assert entry["stroke_width_px"] == 6 and entry["canvas"] == [SIZE, SIZE], file
        text = (heldout_dir() / entry["licence_file"]).read_text(encoding="utf-8")
        assert entry["licence_file"].startswith("LICENSES/") and "copyright" in text.lower()


def test_splits_are_stratified_by_package(manifest):
    by_split = {
        split: Counter(e["package"] for e in manifest["files"] if e["split"] == split)
        for split in HELDOUT_SPLITS
    }
    assert by_split["validation"] == by_split["test"]
    assert len(by_split["test"]) >= 4


def test_files_are_8_bit_grey_pngs():
    for split in HELDOUT_SPLITS:
        for name in heldout_names(split):
            with Image.open(heldout_dir() / split / f"{name}.png") as im:
                assert (im.format, im.mode, im.size) == ("PNG", "L", (SIZE, SIZE)), name


def test_sketches_are_clean_uniform_line_drawings(sketches):
    for split, images in sketches.items():
        assert list(images) == heldout_names(split)
        for name, ink in images.items():
            assert ink.shape == (1, SIZE, SIZE) and ink.dtype == np.float32, name
            assert ink.min() >= 0.0 and ink.max() <= 1.0 and ink.max() > 0.99, name
            mask = ink[0] > 0.5
            assert 0.01 <= mask.mean() <= 0.25, (name, mask.mean())
            assert 5.0 <= estimate_stroke_width(ink) <= 7.0, name
            rows, cols = np.flatnonzero(mask.any(1)), np.flatnonzero(mask.any(0))
            margin = min(rows[0], cols[0], SIZE - 1 - rows[-1], SIZE - 1 - cols[-1])
            assert margin >= 16, (name, margin)  # fitted with ~24 px of paper around it


def test_no_heldout_sketch_repeats_a_bundled_sample_or_another(sketches):
    samples = sample_sketches()
    images = [(n, ink) for split in sketches.values() for n, ink in split.items()]
    for name, ink in images:
        for sample_name, sample in samples.items():
            if sample.shape == ink.shape:
                assert np.abs(sample - ink).mean() > 0.01, (name, sample_name)
    stacked = np.stack([ink[0] > 0.5 for _, ink in images])
    for i, (name, _) in enumerate(images):
        overlap = (stacked[i] != stacked[i + 1 :]).mean(axis=(1, 2))
        assert (overlap > 0.005).all(), name


def test_the_set_ships_as_package_data():
    tomllib = pytest.importorskip("tomllib")
    root = heldout_dir().parents[3]
    if not (root / "pyproject.toml").is_file():
        pytest.skip("installed package: no pyproject.toml beside it")
    config = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = config["tool"]["setuptools"]["package-data"]["sketchpatch"]
    package = heldout_dir().parents[1]
    shipped = [p for p in heldout_dir().rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    for path in shipped:
        relative = path.relative_to(package).as_posix()
        assert any(fnmatch.fnmatch(relative, pattern) for pattern in patterns), relative
    assert {p.name for p in shipped} >= {"MANIFEST.json", "README.md"}
