"""Tests for image file input / output (sketchpatch.data.io)."""

from __future__ import annotations

import io
import logging
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageFile

from sketchpatch.data import io as sio
from sketchpatch.data.io import (
    IMAGE_SUFFIXES,
    SKETCH_SUFFIXES,
    InputError,
    list_images,
    read_ink,
    read_pairs,
    read_sketch,
    write_ink,
)


def _paper(h: int = 40, w: int = 60) -> np.ndarray:
    """Black-on-white uint8 test drawing: white paper with a black bar and a grey square."""
    img = np.full((h, w), 255, dtype=np.uint8)
    img[10:14, 5:50] = 0
    img[20:30, 20:30] = 128
    return img


def _save(path: Path, array: np.ndarray) -> Path:
    """Save (H, W) as L, (H, W, 2) as LA, (H, W, 3) as RGB, (H, W, 4) as RGBA."""
    Image.fromarray(array).save(path)
    return path


def _one_line(err: pytest.ExceptionInfo) -> str:
    text = str(err.value)
    assert "\n" not in text
    return text


def test_suffix_lists():
    assert set(IMAGE_SUFFIXES) == {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"}
    assert set(SKETCH_SUFFIXES) == set(IMAGE_SUFFIXES) | {".svg"}
    assert issubclass(InputError, ValueError)
    assert str(InputError("a.png: bad\nthing")) == "a.png: bad thing"


def test_read_grayscale_polarity_and_values(tmp_path):
    path = _save(tmp_path / "a.png", _paper())
    ink = read_ink(path)
    assert ink.shape == (1, 40, 60) and ink.dtype == np.float32
    assert ink[0, 0, 0] == 0.0  # paper
    assert ink[0, 11, 10] == 1.0  # black stroke is ink
    assert ink[0, 25, 25] == pytest.approx(1 - 128 / 255)


def test_list_images(tmp_path):
    for name in ("b.png", "a.JPG", "c.txt", ".hidden.png"):
        (tmp_path / name).write_bytes(b"x")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "d.png").write_bytes(b"x")
    assert [p.name for p in list_images(tmp_path)] == ["a.JPG", "b.png"]
    assert list_images(tmp_path / "b.png") == [tmp_path / "b.png"]
    with pytest.raises(InputError, match=r"c\.txt: unsupported file type \.txt") as err:
        list_images(tmp_path / "c.txt")
    _one_line(err)


def test_named_pipe_is_listed_and_refused_unopened(tmp_path):
    os.mkfifo(tmp_path / "p.png")
    os.mkfifo(tmp_path / "q.svg")
    assert [p.name for p in list_images(tmp_path, SKETCH_SUFFIXES)] == ["p.png", "q.svg"]
    for name in ("p.png", "q.svg"):  # opening a pipe would wait here for a writer forever
        with pytest.raises(InputError) as err:
            read_sketch(tmp_path / name)
        assert _one_line(err) == (
            f"{tmp_path / name}: not a regular file (a named pipe); refused without reading it"
        )


def test_missing_path(tmp_path):
    with pytest.raises(InputError, match="nope.png: no such file") as err:
        read_ink(tmp_path / "nope.png")
    _one_line(err)
    with pytest.raises(InputError, match="no such file or folder"):
        list_images(tmp_path / "nope")


def test_empty_folder(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(InputError, match="folder holds no image files") as err:
        list_images(tmp_path)
    assert str(tmp_path) in _one_line(err)


def test_non_image_bytes_with_png_suffix(tmp_path):
    path = tmp_path / "styled.png"
    path.write_bytes(b"this is not a picture at all" * 10)
    with pytest.raises(InputError) as err:
        read_ink(path)
    assert _one_line(err) == f"{path}: not an image file (cannot identify image format)"


def test_float_tiff_with_nan_pixels_is_refused(tmp_path):
    """A mode-F TIFF may hold NaN: refused on reading, not later when the result is written."""
    pixels = np.ones((8, 8), np.float32)
    pixels[2:4, 1:7] = np.nan
    path = tmp_path / "nan.tiff"
    Image.fromarray(pixels, mode="F").save(path)
    with pytest.raises(InputError, match=r"nan\.tiff: image holds NaN pixel values"):
        read_sketch(path)


def test_truncated_png(tmp_path):
    rng = np.random.default_rng(0)
    buf = io.BytesIO()
    Image.fromarray(rng.integers(0, 255, (64, 64), dtype=np.uint8)).save(buf, format="PNG")
    path = tmp_path / "cut.png"
    path.write_bytes(buf.getvalue()[: len(buf.getvalue()) // 2])
    with pytest.raises(InputError, match=r"cut\.png: cannot decode image.*truncated") as err:
        read_ink(path)
    _one_line(err)


def test_pixel_limit_checked_before_decoding(tmp_path, monkeypatch):
    path = _save(tmp_path / "big.png", _paper(100, 100))
    decoded = []
    original_load = ImageFile.ImageFile.load

    def spy_load(self):
        decoded.append(self.size)
        return original_load(self)

    monkeypatch.setattr(ImageFile.ImageFile, "load", spy_load)
    with pytest.raises(InputError, match=r"big\.png: image is 100x100 .* limit") as err:
        read_ink(path, max_pixels=9_999)
    _one_line(err)
    assert decoded == []
    assert read_ink(path, max_pixels=10_000).shape == (1, 100, 100)
    assert decoded  # the spy does see decoding


def test_pillow_decompression_bomb_becomes_input_error(tmp_path, monkeypatch):
    path = _save(tmp_path / "bomb.png", _paper(100, 100))
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)  # Pillow errors above 2x this
    with pytest.raises(InputError, match=r"bomb\.png: image is") as err:
        read_ink(path, max_pixels=10**9)
    _one_line(err)


def test_no_ink(tmp_path):
    path = _save(tmp_path / "blank.png", np.full((20, 20), 250, dtype=np.uint8))
    with pytest.raises(InputError) as err:
        read_ink(path)
    assert _one_line(err) == f"{path}: image has no ink (all background)"
    assert read_ink(path, require_ink=False).max() < 0.05
    # read_sketch allows an empty sketch
    assert read_sketch(path).shape == (1, 20, 20)


def test_rgba_composited_on_white(tmp_path):
    rgba = np.zeros((10, 12, 4), dtype=np.uint8)  # fully transparent black
    rgba[2:5, 2:5] = (0, 0, 0, 255)  # opaque black
    rgba[6:8, 6:8] = (0, 0, 0, 128)  # half transparent black
    ink = read_ink(_save(tmp_path / "t.png", rgba))
    assert ink[0, 0, 0] == pytest.approx(0.0)  # transparent -> white paper
    assert ink[0, 3, 3] == pytest.approx(1.0)
    assert ink[0, 7, 7] == pytest.approx(128 / 255, abs=1e-3)


def test_la_p_16bit_and_1bit_modes(tmp_path):
    paper = _paper()
    expected = read_ink(_save(tmp_path / "l.png", paper))
    la = np.stack([paper, np.full_like(paper, 255)], axis=-1)
    assert np.allclose(read_ink(_save(tmp_path / "la.png", la)), expected, atol=1e-6)
    Image.fromarray(paper).convert("P").save(tmp_path / "p.png")
    assert np.allclose(read_ink(tmp_path / "p.png"), expected, atol=1 / 255)
    Image.fromarray(paper.astype(np.uint16) * 257).save(tmp_path / "i16.png")
    assert np.allclose(read_ink(tmp_path / "i16.png"), expected, atol=1e-4)
    Image.fromarray(paper).convert("1").save(tmp_path / "bw.png")
    bw = read_ink(tmp_path / "bw.png")
    assert set(np.unique(bw)) <= {0.0, 1.0} and bw[0, 11, 10] == 1.0


def test_channels(tmp_path):
    rgb = np.full((8, 8, 3), 255, dtype=np.uint8)
    rgb[2:6, 2:6] = (255, 0, 0)  # red stroke
    path = _save(tmp_path / "red.png", rgb)
    colour = read_ink(path, channels=3)
    assert colour.shape == (3, 8, 8)
    assert np.allclose(colour[:, 3, 3], [0.0, 1.0, 1.0])  # ink = 1 - rgb per channel
    grey = read_ink(path, channels=1)
    assert grey[0, 3, 3] == pytest.approx(1 - 0.299, abs=1e-3)  # luminance
    replicated = read_ink(_save(tmp_path / "g.png", _paper()), channels=3)
    assert replicated.shape == (3, 40, 60)
    assert np.array_equal(replicated[0], replicated[2])
    with pytest.raises(ValueError):
        read_ink(path, channels=2)


def test_white_on_black_is_flipped(tmp_path, caplog):
    paper = _paper()
    path = _save(tmp_path / "neg.png", 255 - paper)
    with caplog.at_level(logging.INFO, logger=sio.__name__):
        ink = read_ink(path)
    assert np.allclose(ink, read_ink(_save(tmp_path / "pos.png", paper)))
    assert any("neg.png" in r.getMessage() and "invert" in r.getMessage() for r in caplog.records)
    assert np.allclose(read_ink(path, auto_invert=False), 1 - ink)


def test_dark_frame_is_not_flipped(tmp_path):
    paper = np.full((50, 50), 255, dtype=np.uint8)
    paper[:2], paper[-2:], paper[:, :2], paper[:, -2:] = 0, 0, 0, 0  # a drawn frame
    paper[20:30, 20:22] = 0
    ink = read_ink(_save(tmp_path / "frame.png", paper))
    assert ink[0, 0, 0] == 1.0 and ink[0, 25, 25] == 0.0


def test_write_read_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    grey = rng.integers(0, 256, (1, 30, 20)).astype(np.float32) / 255
    grey[0, :3] = 1.0  # enough ink, no flip: most of it is random, so check values only
    out = tmp_path / "deep" / "er" / "g.png"
    write_ink(out, grey)
    with Image.open(out) as im:
        assert im.mode == "L" and im.size == (20, 30)
        assert np.asarray(im)[0, 0] == 0  # ink is written black
    assert np.allclose(read_ink(out, auto_invert=False), grey, atol=0.5 / 255)
    colour = np.zeros((3, 10, 10), dtype=np.float32)
    colour[:, 3:6, 3:6] = [[[1.0]], [[0.25]], [[0.5]]]
    write_ink(tmp_path / "c.png", colour)
    with Image.open(tmp_path / "c.png") as im:
        assert im.mode == "RGB"
    assert np.allclose(read_ink(tmp_path / "c.png", channels=3), colour, atol=0.5 / 255)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_write_ink_replaces_and_validates(tmp_path):
    out = tmp_path / "x.png"
    write_ink(out, np.ones((1, 4, 4), dtype=np.float32))
    write_ink(out, np.zeros((1, 5, 5), dtype=np.float32))
    with Image.open(out) as im:
        assert im.size == (5, 5)
    with pytest.raises(ValueError):
        write_ink(out, np.zeros((2, 5, 5)))
    with pytest.raises(ValueError):
        write_ink(out, np.full((1, 5, 5), np.nan))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.png"]


def _pair_dirs(tmp_path: Path, styled: list[str], plain: list[str]) -> tuple[Path, Path]:
    s_dir, p_dir = tmp_path / "styled", tmp_path / "plain"
    s_dir.mkdir()
    p_dir.mkdir()
    for name in styled:
        _save(s_dir / name, _paper())
    for name in plain:
        _save(p_dir / name, 255 - (255 - _paper()) // 2)
    return s_dir, p_dir


def test_read_pairs_folders(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["b.png", "a.png"], ["a.jpg", "b.png"])
    pairs = read_pairs(s_dir, p_dir)
    assert [name for name, _, _ in pairs] == ["a", "b"]
    name, styled, plain = pairs[0]
    assert styled.shape == plain.shape == (1, 40, 60)
    assert styled[0, 11, 10] == 1.0 and plain[0, 11, 10] == pytest.approx(128 / 255, abs=0.05)


def test_read_pairs_files(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["a.png"], ["a.png"])
    pairs = read_pairs(s_dir / "a.png", p_dir / "a.png", channels=3)
    assert len(pairs) == 1 and pairs[0][0] == "a" and pairs[0][1].shape == (3, 40, 60)


def test_read_pairs_unmatched_names(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["a.png", "b.png", "c.png"], ["a.png", "d.png"])
    with pytest.raises(InputError) as err:
        read_pairs(s_dir, p_dir)
    text = _one_line(err)
    assert "'b', 'c'" in text and "'d'" in text
    assert f"only in {s_dir}" in text and f"only in {p_dir}" in text


def test_read_pairs_size_mismatch(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["a.png"], [])
    _save(p_dir / "a.png", _paper(40, 61))
    with pytest.raises(InputError, match="a.png: styled is 60x40 but plain is 61x40") as err:
        read_pairs(s_dir, p_dir)
    _one_line(err)


def test_read_pairs_file_and_folder(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["a.png"], ["a.png"])
    with pytest.raises(InputError, match="is a file but .* is a folder") as err:
        read_pairs(s_dir / "a.png", p_dir)
    _one_line(err)


def test_read_pairs_duplicate_stems(tmp_path):
    s_dir, p_dir = _pair_dirs(tmp_path, ["a.png", "a.jpg"], ["a.png"])
    with pytest.raises(InputError, match="two files share the name 'a'"):
        read_pairs(s_dir, p_dir)


_SVG = (
    '<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'
    '<path d="M5 5 L45 35" stroke="black" stroke-width="4" fill="none"/></svg>'
)


def test_read_sketch_svg(tmp_path):
    pytest.importorskip("resvg_py")
    path = tmp_path / "s.svg"
    path.write_text(_SVG.format(w=50, h=40))
    ink = read_sketch(path)
    assert ink.shape == (1, 40, 50)
    assert ink[0, 0, 49] == 0.0  # background rendered as white paper
    assert ink[0, 20, 25] > 0.9  # on the stroke
    with pytest.raises(InputError, match=r"s\.svg: image is 5000x4000"):
        path.write_text(_SVG.format(w=5000, h=4000))
        read_sketch(path, max_pixels=1_000_000)
    path.write_text("<svg garbage")
    with pytest.raises(InputError, match=r"s\.svg: cannot render SVG") as err:
        read_sketch(path)
    _one_line(err)


def test_read_sketch_svg_without_resvg(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_resvg(name, *args, **kwargs):
        if name == "resvg_py":
            raise ImportError("no resvg_py")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_resvg)
    path = tmp_path / "x.svg"
    path.write_text(_SVG.format(w=10, h=10))
    with pytest.raises(InputError) as err:
        read_sketch(path)
    assert _one_line(err) == (
        f"{path}: SVG input needs the optional 'svg' extra: pip install 'sketchpatch[svg]'"
    )
