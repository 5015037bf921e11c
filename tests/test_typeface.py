"""Tests for typeface rendering (sketchpatch.data.typeface)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage
from skimage.morphology import skeletonize

from helpers import compose_cfg
from sketchpatch.data import typeface as tf
from sketchpatch.data.io import InputError
from sketchpatch.data.style_source import load_exemplars
from sketchpatch.data.typeface import (
    DEFAULT_CHARSET,
    FONTS_ENV,
    bundled_fonts_dir,
    default_fonts_dir,
    find_font,
    glyph_grid,
    load_font,
    render_glyphs,
)
from sketchpatch.imaging.ink import ink_bbox

BUNDLED = "Pillow's bundled font (Aileron Regular)"
AKRONIM = "Akronim-Regular.ttf"


def _box_hw(glyph: np.ndarray) -> tuple[int, int]:
    top, left, bottom, right = ink_bbox(glyph)
    return bottom - top, right - left


def _cap(glyphs: dict[str, np.ndarray]) -> float:
    return float(np.mean([_box_hw(glyphs[c])[0] for c in "OSGI"]))


def _stroke_width(glyph: np.ndarray) -> float:
    """Median of twice the distance transform on the skeleton of the binarised glyph."""
    mask = glyph[0] > 0.5
    return float(np.median(2 * ndimage.distance_transform_edt(mask)[skeletonize(mask)]))


@pytest.fixture(scope="module")
def bundled_glyphs() -> dict[str, np.ndarray]:
    return render_glyphs(None)


@pytest.fixture
def no_user_fonts(monkeypatch, tmp_path) -> Path:
    """HOME and $SKETCHPATCH_FONTS point at empty folders: only bundled fonts can be found."""
    empty = tmp_path / "fonts"
    empty.mkdir()
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv(FONTS_ENV, str(empty))
    return empty


@pytest.fixture(scope="module")
def system_ttf() -> Path:
    roots = [Path("/usr/share/fonts"), Path("/usr/local/share/fonts"), Path("/Library/Fonts")]
    preferred = [r / "truetype" / "dejavu" / "DejaVuSans.ttf" for r in roots]
    for path in preferred:
        if path.is_file():
            return path
    for root in roots:
        if root.is_dir():
            for path in sorted(root.rglob("*.ttf")):
                return path
    pytest.skip("no .ttf font installed on this machine")


def test_bundled_font_is_freetype_aileron():
    font = load_font(None, 40)
    assert font.getname() == ("Aileron", "Regular")
    assert font.size == 40


def test_bundled_glyphs_cap_height_and_centring(bundled_glyphs):
    assert list(bundled_glyphs) == list(DEFAULT_CHARSET)
    for char, glyph in bundled_glyphs.items():
        assert glyph.shape == (1, 400, 400) and glyph.dtype == np.float32, char
        assert glyph.min() >= 0.0 and glyph.max() <= 1.0
        assert glyph.max() == pytest.approx(1.0, abs=0.01), char  # solid ink strokes
        top, left, bottom, right = ink_bbox(glyph, threshold=0.0)
        assert abs((top + bottom) / 2 - 200) <= 1 and abs((left + right) / 2 - 200) <= 1, char
    assert abs(_cap(bundled_glyphs) - 200) <= 2
    for char in "OSG":  # antialiased: intermediate values along curved edges
        glyph = bundled_glyphs[char]
        assert ((glyph > 0.05) & (glyph < 0.95)).sum() > 100, char
    assert bundled_glyphs["O"][0, 0, 0] == 0.0  # paper


def test_bundled_stroke_weight_matches_documented(bundled_glyphs):
    widths = [_stroke_width(g) for g in bundled_glyphs.values()]
    assert np.median(widths) == pytest.approx(22.6, abs=1.5)
    assert _stroke_width(bundled_glyphs["O"]) == pytest.approx(23.3, abs=1.5)


def test_cap_height_scales(bundled_glyphs):
    small = render_glyphs(None, charset="OSGIW", canvas=150, cap_height=100)
    assert small["W"].shape == (1, 150, 150)
    assert abs(_cap(small) - 100) <= 2
    ratio = _box_hw(small["W"])[1] / _box_hw(bundled_glyphs["W"])[1]
    assert ratio == pytest.approx(0.5, abs=0.03)


def test_glyph_larger_than_canvas_is_an_error():
    with pytest.raises(InputError, match="larger than the 200x200 canvas") as err:
        render_glyphs(None, charset="OSGIW", canvas=200, cap_height=180)
    assert "'W'" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("fonttools", [True, False])
def test_missing_glyphs_listed_together(monkeypatch, fonttools):
    if not fonttools:
        monkeypatch.setattr(tf, "_fonttools_ttlib", lambda: None)  # compare renderings instead
    elif tf._fonttools_ttlib() is None:
        pytest.skip("fontTools not installed")
    with pytest.raises(InputError) as err:
        render_glyphs(None, charset="AB\u4e2dC\U0010fffd")
    assert str(err.value) == f"{BUNDLED}: missing or empty glyphs: '\u4e2d', '\\U0010fffd'"


def test_empty_glyph_is_missing():
    with pytest.raises(InputError, match=r"missing or empty glyphs: ' '$"):
        render_glyphs(None, charset="A B")


def test_find_font_error_text(monkeypatch, tmp_path):
    monkeypatch.delenv(FONTS_ENV, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    with pytest.raises(InputError) as err:
        find_font("Glazkrak.ttf")
    assert str(err.value) == (
        "font 'Glazkrak.ttf' not found: put it in ~/.local/share/sketchpatch/fonts "
        "(or a folder named by $SKETCHPATCH_FONTS), or pass style.font=PATH"
    )


def test_find_font_search_order(monkeypatch, tmp_path):
    home = tmp_path / "home"
    monkeypatch.setenv("HOME", str(home))
    assert default_fonts_dir() == home / ".local" / "share" / "sketchpatch" / "fonts"
    first, second, explicit = tmp_path / "env1", tmp_path / "env2", tmp_path / "explicit"
    for folder in (first, second, explicit, default_fonts_dir()):
        folder.mkdir(parents=True)
    (second / "Glazkrak.ttf").write_bytes(b"x")
    (default_fonts_dir() / "Glazkrak.ttf").write_bytes(b"x")
    (default_fonts_dir() / "Other.otf").write_bytes(b"x")
    monkeypatch.setenv(FONTS_ENV, os.pathsep.join([str(first), "", str(second)]))
    assert find_font("Glazkrak.ttf") == second / "Glazkrak.ttf"
    assert find_font("Glazkrak") == second / "Glazkrak.ttf"  # suffix optional
    assert find_font("Other.otf") == default_fonts_dir() / "Other.otf"
    (explicit / "Glazkrak.ttf").write_bytes(b"x")
    assert find_font("Glazkrak.ttf", fonts_dir=explicit) == explicit / "Glazkrak.ttf"
    assert find_font(str(first / "../env2/Glazkrak.ttf")) == first / "../env2/Glazkrak.ttf"


def test_load_font_errors(tmp_path, monkeypatch):
    bad = tmp_path / "Broken.ttf"
    bad.write_bytes(b"not a font" * 20)
    with pytest.raises(InputError, match=r"Broken\.ttf: cannot read font"):
        load_font(bad, 20)
    other = tmp_path / "Font.pfb"
    other.write_bytes(b"x")
    with pytest.raises(InputError, match=r"Font\.pfb: unsupported font type \.pfb"):
        load_font(other, 20)
    woff = tmp_path / "Font.woff2"
    woff.write_bytes(b"wOF2" + bytes(40))
    monkeypatch.setattr(tf, "_fonttools_ttlib", lambda: None)
    with pytest.raises(InputError, match=r"pip install 'sketchpatch\[woff\]'") as err:
        load_font(woff, 20)
    assert "Font.woff2" in str(err.value)


def test_glyph_grid(bundled_glyphs):
    grid = glyph_grid(bundled_glyphs, cols=6, cell=300)
    assert grid.shape == (1, 1800, 1800) and grid.dtype == np.float32
    for i, char in enumerate(DEFAULT_CHARSET):
        r, c = divmod(i, 6)
        cell = grid[:, r * 300 : (r + 1) * 300, c * 300 : (c + 1) * 300]
        assert _box_hw(cell) == _box_hw(bundled_glyphs[char]), char
        top, left, bottom, right = ink_bbox(cell, threshold=0.0)
        assert abs((top + bottom) / 2 - 150) <= 1 and abs((left + right) / 2 - 150) <= 1
    auto = glyph_grid(bundled_glyphs)
    assert auto.shape[1] == auto.shape[2] and auto.shape[1] % 6 == 0
    assert auto.shape[1] // 6 > max(max(_box_hw(g)) for g in bundled_glyphs.values())
    assert glyph_grid(dict(list(bundled_glyphs.items())[:7]), cols=6, cell=300).shape == (
        1,
        600,
        1800,
    )
    with pytest.raises(ValueError, match="larger than the 100 px cell"):
        glyph_grid(bundled_glyphs, cell=100)


def test_system_ttf(system_ttf):
    glyphs = render_glyphs(system_ttf, charset="OSGIAW7")
    assert abs(_cap(glyphs) - 200) <= 2
    assert all(ink_bbox(g) is not None for g in glyphs.values())
    with pytest.raises(InputError, match=rf"^{system_ttf.name}: missing or empty glyphs: "):
        render_glyphs(system_ttf, charset="OS\U0010fffd")


def test_woff_matches_ttf(system_ttf, tmp_path):
    ttlib = tf._fonttools_ttlib()
    if ttlib is None:
        pytest.skip("fontTools not installed")
    font = ttlib.TTFont(str(system_ttf))
    font.flavor = "woff"
    font.save(str(tmp_path / "Same.woff"))
    from_ttf = render_glyphs(system_ttf, charset="OSGI")
    from_woff = render_glyphs(tmp_path / "Same.woff", charset="OSGI")
    for char in "OSGI":
        assert np.array_equal(from_ttf[char], from_woff[char]), char


def test_akronim_is_bundled_with_its_licence():
    folder = bundled_fonts_dir()
    assert folder.parts[-3:] == ("sketchpatch", "assets", "fonts")
    assert (folder / AKRONIM).is_file()
    licence = (folder / "OFL.txt").read_text(encoding="utf-8")
    assert licence.startswith("Copyright (c) 2012 Grzegorz Klimczewski, Fonty.PL")
    assert "SIL OPEN FONT LICENSE Version 1.1" in licence
    font = load_font(AKRONIM, 40)  # TrueType: Pillow alone reads it, no woff extra
    assert font.getname() == ("Akronim", "Regular")


def test_bundled_fonts_come_last(no_user_fonts, tmp_path):
    assert find_font(AKRONIM) == bundled_fonts_dir() / AKRONIM
    assert find_font("Akronim-Regular") == bundled_fonts_dir() / AKRONIM
    user = default_fonts_dir()
    user.mkdir(parents=True)
    (user / AKRONIM).write_bytes(b"x")
    assert find_font(AKRONIM) == user / AKRONIM
    (no_user_fonts / AKRONIM).write_bytes(b"x")
    assert find_font(AKRONIM) == no_user_fonts / AKRONIM
    explicit = tmp_path / "explicit"
    explicit.mkdir()
    (explicit / AKRONIM).write_bytes(b"x")
    assert find_font(AKRONIM, fonts_dir=explicit) == explicit / AKRONIM
    with pytest.raises(InputError, match="^font 'Glazkrak.ttf' not found: put it in ~/"):
        find_font("Glazkrak.ttf")  # bring your own


@pytest.mark.parametrize("fonttools", [True, False])
def test_style_akronim_renders_bundled_glyphs(no_user_fonts, tmp_path, monkeypatch, fonttools):
    if not fonttools:  # the base dependencies alone: missing glyphs found by rendering
        monkeypatch.setattr(tf, "_fonttools_ttlib", lambda: None)
    cfg = compose_cfg(
        "train",
        ["style=akronim", "plain=typeface", "experiment=smoke"],
        tmp_path / "out",
        tmp_path / "cache",
    )
    assert cfg.style.kind == "typeface" and cfg.style.font == AKRONIM
    assert cfg.plain.kind == "typeface"
    exemplars = load_exemplars(cfg.style)
    assert exemplars.name == "akronim" and not exemplars.paired
    glyphs = dict(zip(cfg.style.charset, exemplars.styled, strict=True))
    assert len(glyphs) == 36 and "".join(glyphs) == DEFAULT_CHARSET
    for char, glyph in glyphs.items():
        assert glyph.shape == (1, 400, 400) and glyph.dtype == np.float32, char
        assert glyph.min() >= 0.0 and glyph.max() <= 1.0, char
        assert (glyph > 0.5).sum() > 1000, char  # ink, not the missing-glyph box
    assert abs(_cap(glyphs) - 200) <= 2
    # a rough brush face: its ink differs from the plain bundled font's
    plain = render_glyphs(None, charset="O")["O"]
    assert np.abs(glyphs["O"] - plain).mean() > 0.02
