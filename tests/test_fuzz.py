"""Bounded property tests (Hypothesis, derandomized): whatever image bytes, SVG text or option
values the stylize API and command line get, they raise only their documented errors, write
nothing outside the output folder and change no input file.

Budgets: tiny sketches (at most 96 px a side, ``max_pixels`` 96 x 96), the shipped ``beads``
model on eager torch, 60 examples per API property and 6 command lines; the whole file runs
in about 15 s on two cores (``--hypothesis-show-statistics`` shows how the examples ended).
"""

from __future__ import annotations

import hashlib
import io as _io
import tempfile
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from PIL import Image

from helpers import run_main
from sketchpatch.api import Stylizer
from sketchpatch.data.io import InputError
from sketchpatch.inference.limits import LIMITS, STROKE_MODES, check_options
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.runtime.config_utils import ConfigError, Rule

pytestmark = pytest.mark.usefixtures("one_thread")

SIDE = 96  # largest sketch side the examples draw
MAX_PIXELS = SIDE * SIDE


def budget(examples: int) -> settings:
    """Hypothesis settings: ``examples`` derandomized examples, no deadline, no database."""
    return settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


# -- the file tree every example runs in -----------------------------------------------------
@pytest.fixture(scope="module")
def root() -> Path:
    """One temporary tree for the module: each example gets a fresh folder in it, beside
    ``secret.png`` (a black square that no SVG may reach)."""
    with tempfile.TemporaryDirectory(prefix="sketchpatch-fuzz-") as tmp:
        path = Path(tmp).resolve()
        Image.fromarray(np.zeros((16, 16), np.uint8)).save(path / "secret.png")
        yield path


def snapshot(root: Path) -> dict[str, str]:
    """Every file under ``root``: its path relative to ``root`` -> sha256 of its bytes."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def changed(before: dict[str, str], after: dict[str, str]) -> set[str]:
    """Paths added, removed or rewritten between two snapshots."""
    return {p for p in before.keys() | after.keys() if before.get(p) != after.get(p)}


def example_folder(root: Path) -> tuple[Path, Path]:
    """A fresh ``(input folder, output folder)`` pair under ``root`` (the output not made);
    the input folder holds ``ink.png``, a small black-on-white stroke an SVG may reference."""
    work = Path(tempfile.mkdtemp(dir=root))
    (work / "in").mkdir()
    paper = np.full((24, 24), 255, np.uint8)
    paper[10:14, 2:22] = 0
    Image.fromarray(paper).save(work / "in" / "ink.png")
    return work / "in", work / "out"


def run_confined(root: Path, out: Path, call: Callable[[], Any]) -> Any:
    """``call()``'s result (or the exception it raised, returned); asserts that it changed
    nothing under ``root`` outside ``out``."""
    before = snapshot(root)
    try:
        result = call()
    except Exception as err:  # noqa: BLE001 - returned for the caller to judge
        result = err
    outside = {p for p in changed(before, snapshot(root)) if not (root / p).is_relative_to(out)}
    assert not outside, f"changed outside the output folder: {sorted(outside)}"
    return result


@pytest.fixture(scope="module")
def stylizer() -> Stylizer:
    """The shipped beads model (eager torch, the CPU)."""
    return Stylizer.from_pretrained("beads", backend="eager", device="cpu")


# -- strategies ------------------------------------------------------------------------------
# (mode, format, suffix) of the real images drawn: every mode the sketch reader converts
IMAGE_KINDS = [
    ("L", "PNG", ".png"),
    ("RGB", "PNG", ".png"),
    ("RGBA", "PNG", ".png"),
    ("LA", "PNG", ".png"),
    ("P", "PNG", ".png"),
    ("1", "PNG", ".png"),
    ("I;16", "PNG", ".png"),
    ("F", "TIFF", ".tiff"),
    ("I", "TIFF", ".tif"),
    ("CMYK", "JPEG", ".jpg"),
    ("RGB", "BMP", ".bmp"),
    ("L", "WEBP", ".webp"),
]


def encoded_image(mode: str, fmt: str, width: int, height: int, seed: int) -> bytes:
    """A ``width x height`` image in ``mode``: paper with a random block of ink, encoded as
    ``fmt``."""
    rng = np.random.default_rng(seed)
    paper = np.full((height, width), 255, np.uint8)
    top, left = rng.integers(0, height), rng.integers(0, width)
    paper[top : top + 1 + height // 4, left : left + 1 + width // 2] = rng.integers(0, 128)
    if mode == "F":
        image = Image.fromarray(paper.astype(np.float32) / 255, mode="F")
    elif mode == "I;16":
        image = Image.fromarray(paper.astype(np.uint16) * 257)
    elif mode == "I":
        image = Image.fromarray(paper.astype(np.int32) * int(rng.integers(-3, 300)))
    else:
        image = Image.fromarray(paper).convert(mode)
    return encoded(image, fmt)


def encoded(image: Image.Image, fmt: str) -> bytes:
    """The bytes of ``image`` saved as ``fmt``."""
    buf = _io.BytesIO()
    image.save(buf, format=fmt)
    return buf.getvalue()


@st.composite
def image_files(draw: st.DrawFn) -> tuple[bytes, str]:
    """``(bytes, suffix)`` of a sketch file: random bytes, a float TIFF of any float pixels
    (NaN, infinities), or a real tiny image, whole, truncated or with some bytes changed."""
    how = draw(st.sampled_from(["random", "float", "whole", "truncated", "mutated"]))
    if how == "random":
        suffix = draw(st.sampled_from([".png", ".jpg", ".bmp", ".tiff", ".webp", ".svg"]))
        return draw(st.binary(max_size=300)), suffix
    if how == "float":  # a few drawn values (the odd ones often) tiled over the image
        odd = st.sampled_from([np.nan, np.inf, -np.inf, -1.0, 0.0, 1.0, 2.0, 255.0, 1e30])
        values = draw(st.lists(st.one_of(odd, st.floats(width=32)), min_size=1, max_size=8))
        shape = (draw(st.integers(1, SIDE)), draw(st.integers(1, SIDE)))
        pixels = np.resize(np.array(values, np.float32), shape)
        return encoded(Image.fromarray(pixels, mode="F"), "TIFF"), ".tiff"
    mode, fmt, suffix = draw(st.sampled_from(IMAGE_KINDS))
    width, height = draw(st.integers(1, SIDE)), draw(st.integers(1, SIDE))
    data = bytearray(encoded_image(mode, fmt, width, height, draw(st.integers(0, 2**16))))
    if how == "truncated":
        data = data[: draw(st.integers(0, len(data) - 1))]
    elif how == "mutated":
        for at in draw(st.lists(st.integers(0, len(data) - 1), min_size=1, max_size=6)):
            data[at] ^= draw(st.integers(1, 255))
    return bytes(data), suffix


# hrefs: allowed (fragments, data: URLs, files in the SVG's folder) and outside ones
# ({root}: the module's tree, where secret.png lies beside each example's folder)
INSIDE_REFS = ["#a", "ink.png", "./ink.png", "sub/../ink.png", "", "data:image/png;base64,"]
OUTSIDE_REFS = [
    "../../secret.png",
    "../secret.png",
    "{root}/secret.png",
    "file://{root}/secret.png",
    "file:ink.png",
    "http://127.0.0.1:9/x.png",
    "http:ink.png",
    "/etc/passwd",
]
# sizes: mostly drawable ones (repeated: drawn more often), then the odd ones
LENGTHS = ["40", "40", "64", "96px", "0.5in", "2cm", "", "1", "0", "-5", "1e400", "abc", "1e5"]
BOXES = ["", "", "0 0 40 40", "0 0 40 40", "0 0 0 0", "0 0 1e999 5", "a b c d"]
CSS = ["rect{fill:black}", "path{stroke:black;stroke-width:4}", "@import url(x.css);"]
ATTRIBUTES = {
    "fill": ["black", "none", "#000", "url(#a)", "url(http://127.0.0.1:9/x)"],
    "stroke-width": ["0", "3", "-1", "1e9", "nan"],
    "style": ["", "fill:black", "fill:url(#a)", "background:url(../secret.png)"],
    "transform": ["", "scale(2)", "rotate(45)", "scale(1e30)", "matrix(0 0 0 0 0 0)"],
}


@st.composite
def svg_documents(draw: st.DrawFn) -> tuple[str, bool]:
    """``(text, outside)``: a small SVG with random sizes, shapes, attributes and
    ``href``s; ``outside``: it references something outside its folder."""
    outside = False

    def attrs() -> str:
        keys = draw(st.lists(st.sampled_from(sorted(ATTRIBUTES)), max_size=2, unique=True))
        picked = {k: draw(st.sampled_from(ATTRIBUTES[k])) for k in keys}
        return "".join(f' {k}="{v}"' for k, v in picked.items())

    def ref() -> str:
        nonlocal outside
        if draw(st.booleans()):
            return draw(st.sampled_from(INSIDE_REFS))
        outside = True
        return draw(st.sampled_from(OUTSIDE_REFS))

    parts = []
    for shape in draw(st.lists(st.sampled_from(["rect", "path", "image", "use", "style"]),
                               max_size=4)):  # fmt: skip
        if shape == "rect":
            parts.append(f'<rect id="a" x="4" y="8" width="30" height="6"{attrs()}/>')
        elif shape == "path":
            parts.append(f'<path d="M2 2 L{draw(st.integers(-10, 200))} 30"{attrs()}/>')
        elif shape == "style":
            css = draw(st.sampled_from(CSS))
            parts.append(f"<style>{css}</style>")
        else:
            key = draw(st.sampled_from(["href", "xlink:href"]))
            size = 'width="24" height="24"' if shape == "image" else ""
            parts.append(f'<{shape} {key}="{ref()}" {size}{attrs()}/>')
    width, height = draw(st.sampled_from(LENGTHS)), draw(st.sampled_from(LENGTHS))
    box = draw(st.sampled_from(BOXES))
    head = (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
        + (f' width="{width}"' if width else "")
        + (f' height="{height}"' if height else "")
        + (f' viewBox="{box}"' if box else "")
        + ">"
    )
    text = head + "".join(parts) + "</svg>"
    if draw(st.integers(0, 7)) == 0 and len(text) > 1:  # sometimes cut short: not XML
        text = text[: draw(st.integers(1, len(text) - 1))]
    return text, outside


def option_values() -> st.SearchStrategy[Any]:
    """Values an option may be given: in and out of range, of the wrong type, words."""
    words = ["auto", "bfs", "raster", "mincut", "straight", *STROKE_MODES, "", "abc"]
    return st.one_of(
        st.integers(-3, 70),
        st.integers(-(2**70), 2**70),
        st.floats(-2, 70, allow_nan=False, allow_infinity=False),
        st.sampled_from([float("nan"), float("inf"), -0.0, 1e300]),
        st.booleans(),
        st.none(),
        st.sampled_from(words),
    )


def allowed_values(rule: Rule) -> st.SearchStrategy[Any]:
    """Values ``rule`` allows (numbers near the low end: a big pad or margin only costs
    time)."""
    words = st.sampled_from(rule.choices) if rule.choices else st.nothing()
    if rule.kind == "bool":
        return st.booleans()
    if rule.kind == "choice":
        return words
    low = -(2**40) if rule.low is None else rule.low
    high = low + 16 if rule.high is None else min(rule.high, low + 16)
    numbers = st.integers(int(low), int(high)) if rule.kind == "int" else st.floats(low, high)
    return st.one_of(numbers, words, st.none() if rule.nullable else st.nothing())


# options the examples vary
FUZZED_OPTIONS = sorted(set(LIMITS) - {"max_pixels"})
DEFAULTS = {f.name: getattr(QuiltSettings(), f.name) for f in fields(QuiltSettings)}


@st.composite
def options(draw: st.DrawFn) -> dict[str, Any]:
    """A few stylize options, each with an allowed value (two times in three) or any value."""
    names = draw(st.lists(st.sampled_from(FUZZED_OPTIONS), max_size=4, unique=True))
    allowed = {n: draw(st.integers(0, 2)) > 0 for n in names}
    return {
        n: draw(allowed_values(LIMITS[n].rule) if allowed[n] else option_values()) for n in names
    }


def is_allowed(values: dict[str, Any]) -> bool:
    """Whether the limits table allows ``values`` beside the defaults of the others (the
    oracle of the option property)."""
    try:
        check_options({**DEFAULTS, **values}, patch_size=64)
    except ConfigError:
        return False
    return True


# -- properties: the API ---------------------------------------------------------------------
def stylize_file(stylizer: Stylizer, path: Path, root: Path, out: Path) -> InputError | None:
    """Stylize the file ``path`` into ``out/styled.png`` (confined: :func:`run_confined`);
    returns the error, asserting that it is an ``InputError`` if any."""

    def call() -> None:
        stylizer.stylize(path, max_pixels=MAX_PIXELS, pad=8).save(out / "styled.png")

    result = run_confined(root, out, call)
    event("written" if result is None else type(result).__name__)  # --hypothesis-show-statistics
    assert result is None or isinstance(result, InputError), repr(result)
    return result


@budget(60)
@given(image=image_files())
def test_api_reads_any_bytes_safely(image, stylizer, root):
    data, suffix = image
    folder, out = example_folder(root)
    path = folder / f"sketch{suffix}"
    path.write_bytes(data)
    stylize_file(stylizer, path, root, out)
    assert path.read_bytes() == data


@budget(60)
@given(document=svg_documents())
def test_api_svg_references_stay_inside_its_folder(document, stylizer, root):
    text, outside = document
    folder, out = example_folder(root)
    path = folder / "sketch.svg"
    path.write_text(text.replace("{root}", str(root)))
    before = path.read_bytes()
    result = stylize_file(stylizer, path, root, out)
    if outside:  # every reference out of the folder is refused, none is rendered
        assert isinstance(result, InputError), text
    assert path.read_bytes() == before


SKETCH = np.full((40, 48), 255, np.uint8)
SKETCH[16:22, 6:42] = 0


@budget(60)
@given(values=options())
def test_api_options_follow_the_limits(values, stylizer):
    event("allowed" if is_allowed(values) else "refused")
    kwargs = {"frames" if k == "record_frames" else k: v for k, v in values.items()}
    try:
        out = stylizer.stylize(SKETCH, max_pixels=MAX_PIXELS, **kwargs)
    except ConfigError as err:
        assert not is_allowed(values), f"{values}: {err}"
        name = str(err).split("=", 1)[0]
        assert name in values, str(err)
    else:
        assert is_allowed(values), values
        assert out.to_array().dtype == np.uint8


# -- properties: the command line, in-process (few examples: each composes and loads) ------
CLI_VALUES = ["0", "1", "-1", "33", "abc", "null", "true", "1e3", "0.5", "auto", "scale"]


@budget(6)
@given(
    image=image_files(),
    overrides=st.lists(
        st.tuples(st.sampled_from(sorted(LIMITS)), st.sampled_from(CLI_VALUES)), max_size=2
    ),
)
def test_command_line_fails_only_as_documented(image, overrides, root, monkeypatch, capsys):
    data, suffix = image
    folder, out = example_folder(root)
    (folder / "ink.png").unlink()
    path = folder / f"sketch{suffix}"
    path.write_bytes(data)
    monkeypatch.chdir(folder.parent)
    args = ["style=beads", "input=in", "output=out", "backend=eager", "device=cpu"]
    args += [f"max_pixels={MAX_PIXELS}", *(f"{LIMITS[k].key}={v}" for k, v in overrides)]
    result = run_confined(root, out, lambda: run_main("stylize", args, monkeypatch, capsys))
    assert not isinstance(result, BaseException), repr(result)
    code, errors, stderr = result
    event(f"exit {code}")
    assert code in (0, 1, 2) and "Traceback" not in stderr, stderr[-2000:]
    assert (code == 0) == (not errors), stderr[-2000:]
    assert path.read_bytes() == data
