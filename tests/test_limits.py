"""One table of limits for every stylize option (``sketchpatch.inference.limits``): the
command line's config check, the Python API and the web demo accept and refuse the same
values, with the same message (each naming the option as it spells it)."""

from __future__ import annotations

import base64
import io as _io
import re
from dataclasses import fields
from typing import Any

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf
from PIL import Image

from sketchpatch.api import Stylizer
from sketchpatch.app.config_check import STYLIZE_RULES, check_config
from sketchpatch.app.configs import register_configs
from sketchpatch.app.methods import build_method
from sketchpatch.inference.limits import LIMITS, MAX_SEED
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.runtime.config_utils import CONFIG_DIR, ConfigError
from sketchpatch.web.app import WEB_OPTIONS, Demo, DemoError

pytestmark = pytest.mark.usefixtures("one_thread")

# (options by LIMITS name, accepted?): each through the config check + the command line's
# method, the API and (options the web's JSON takes) the web demo
CASES: list[tuple[dict[str, Any], bool]] = [
    ({"order": "raster"}, True),
    ({"order": "bfs_mst"}, True),
    ({"order": "zigzag"}, False),
    ({"order": 3}, False),
    ({"seed": 0}, True),
    ({"seed": MAX_SEED}, True),
    ({"seed": MAX_SEED + 1}, False),
    ({"seed": -1}, False),
    ({"seed": 1.5}, False),
    ({"seed": True}, False),
    ({"seed": "1e3"}, False),
    ({"stroke_adjust": "auto"}, True),
    ({"stroke_adjust": "scale"}, True),
    ({"stroke_adjust": "morphology"}, True),
    ({"stroke_adjust": 10}, True),
    ({"stroke_adjust": -10}, True),
    ({"stroke_adjust": 11}, False),
    ({"stroke_adjust": -11}, False),
    ({"stroke_adjust": 2.5}, False),
    ({"stroke_adjust": "big"}, False),
    ({"seam": "straight"}, True),
    ({"seam": "foo"}, False),
    ({"overlap": 1}, True),
    ({"overlap": 32}, True),
    ({"overlap": 0}, False),
    ({"overlap": 33}, False),
    ({"overlap": 64}, False),
    ({"overlap": 16.5}, False),
    ({"strip": None}, True),
    ({"strip": 1}, True),
    ({"strip": 16}, True),
    ({"strip": 0}, False),
    ({"strip": 17}, False),
    ({"overlap": 24, "strip": 20}, True),
    ({"overlap": 8, "strip": 12}, False),
    ({"pad": 0}, True),
    ({"pad": -1}, False),
    ({"pad": 1025}, False),
    ({"paste_keep": 0.0}, True),
    ({"paste_keep": 1}, True),
    ({"paste_keep": 1.5}, False),
    ({"paste_keep": float("nan")}, False),
    ({"clean_paper": 0.0}, True),
    ({"clean_paper": -0.1}, False),
    ({"clean_paper": 1.5}, False),
    ({"clean_detached": "auto"}, True),
    ({"clean_detached": 0}, True),
    ({"clean_detached": 7.5}, True),
    ({"clean_detached": -1}, False),
    ({"clean_detached": float("inf")}, False),
    ({"clean_detached": "far"}, False),
    ({"margins": False}, True),
    ({"margins": 1}, False),
    ({"margins": "yes"}, False),
    ({"wavefront": False}, True),
    ({"seed_orientation": True}, True),
    ({"crop": True}, True),
    ({"crop": 1}, False),
    ({"crop_margin": 0}, True),
    ({"crop_margin": -1}, False),
    ({"max_batch": 1}, True),
    ({"max_batch": 0}, False),
    ({"record_frames": True}, True),
    ({"record_frames": "no"}, False),
]
# max_pixels values (the API also reads the 40 x 40 px sketch: 1600 px fit exactly)
MAX_PIXELS_CASES = [
    (1600, True),
    (10**9, True),
    (0, False),
    (-5, False),
    (2.5, False),
    (True, False),
]


def _id(case: tuple[dict[str, Any], bool]) -> str:
    values, ok = case
    return ",".join(f"{k}={v}" for k, v in values.items()) + ("-ok" if ok else "-bad")


def _png_url(paper: np.ndarray) -> str:
    """A black-on-white uint8 image as the page sends it: a PNG data URL."""
    buf = _io.BytesIO()
    Image.fromarray(paper).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


SKETCH = np.full((40, 40), 255, np.uint8)
SKETCH[18:23, 6:34] = 0  # one short black stroke


@pytest.fixture(scope="module")
def base_cfg() -> DictConfig:
    """``python -m sketchpatch.stylize style=beads`` composed (CPU, eager torch)."""
    register_configs()  # what the command's entry point does first
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base="1.3"):
        return compose(
            "stylize",
            ["style=beads", "input=in", "output=out", "device=cpu", "backend=eager"],
        )


@pytest.fixture(scope="module")
def stylizer() -> Stylizer:
    """The shipped beads model through the API (eager torch, the CPU)."""
    return Stylizer.from_pretrained("beads", backend="eager", device="cpu")


def _outcome(call: Any) -> str | None:
    """None when ``call()`` succeeds, else the message of its ``ConfigError`` / ``DemoError``
    (any other exception fails the test)."""
    try:
        call()
    except (ConfigError, DemoError) as err:
        return str(err)
    return None


def _as_names(message: str) -> str:
    """A command-line message with each ``stylize.yaml`` key written as the API's name."""
    for limit in LIMITS.values():
        message = re.sub(rf"(?<![\w.]){re.escape(limit.key)}(?==)", limit.name, message)
    return message


def _command_line(cfg: DictConfig, values: dict[str, Any]) -> str | None:
    """The command line's decision: its config check, then its ST method on the sketch."""
    cfg = cfg.copy()
    for name, value in values.items():
        OmegaConf.update(cfg, LIMITS[name].key, value, force_add=True)

    def run() -> None:
        check_config(cfg)
        ink = (1 - SKETCH[None] / 255).astype(np.float32)
        build_method(cfg).stylize_fn(ink, "cpu")

    return _outcome(run)


def test_every_setting_has_one_limit_and_the_command_line_checks_it():
    names = {f.name for f in fields(QuiltSettings)}
    assert set(LIMITS) == names | {"max_pixels"}
    for limit in LIMITS.values():
        assert STYLIZE_RULES[limit.key] is limit.rule
    assert set(WEB_OPTIONS) == names - {"max_batch", "record_frames"}


@pytest.mark.parametrize("case", CASES, ids=[_id(c) for c in CASES])
def test_command_line_api_and_web_decide_alike(case, base_cfg, stylizer):
    values, ok = case
    cli = _command_line(base_cfg, values)
    api = _outcome(lambda: stylizer.stylize(SKETCH, **_api_kwargs(values)))
    outcomes = {"cli": cli, "api": api}
    if set(values) <= set(WEB_OPTIONS):
        request = {"image": _png_url(SKETCH), "model": "style:beads", **values}
        outcomes["web"] = _outcome(lambda: Demo().stylize(request))
    assert all((m is None) == ok for m in outcomes.values()), outcomes
    if not ok:  # one message: the command line's keys, the API's and the web's names
        assert cli is not None and re.match(r"[\w.]+=", cli)
        assert {_as_names(cli)} == {m for k, m in outcomes.items() if k != "cli"}, outcomes


def _api_kwargs(values: dict[str, Any]) -> dict[str, Any]:
    """``Stylizer.stylize`` keywords of ``values`` (``record_frames`` is ``frames``)."""
    kwargs = dict(values)
    if "record_frames" in kwargs:
        kwargs["frames"] = kwargs.pop("record_frames")
    return kwargs


@pytest.mark.parametrize(("value", "ok"), MAX_PIXELS_CASES)
def test_max_pixels_limit_is_one(value, ok, base_cfg, stylizer):
    cfg = base_cfg.copy()
    cfg.max_pixels = value
    outcomes = {
        "cli": _outcome(lambda: check_config(cfg)),
        "api": _outcome(lambda: stylizer.stylize(SKETCH, max_pixels=value)),
        "web": _outcome(lambda: Demo(max_pixels=value)),
    }
    assert all((m is None) == ok for m in outcomes.values()), outcomes
    if not ok:
        assert len(set(outcomes.values())) == 1, outcomes


def test_an_image_over_max_pixels_is_refused_alike(stylizer, tmp_path):
    """40 x 40 px with max_pixels=1599: the API and the web name the same limit."""
    path = tmp_path / "sketch.png"
    Image.fromarray(SKETCH).save(path)
    for image in (path, SKETCH, Image.fromarray(SKETCH)):
        with pytest.raises(ValueError, match="more than max_pixels=1599"):
            stylizer.stylize(image, max_pixels=1599)
    request = {"image": _png_url(SKETCH), "model": "style:beads"}
    with pytest.raises(DemoError, match="more than max_pixels=1599"):
        Demo(max_pixels=1599).stylize(request)


def test_web_form_text_stands_for_its_number():
    """The page's inputs send text: ``"3"`` is 3, blank is the default."""
    from sketchpatch.web.app import quilt_settings

    settings = quilt_settings({"seed": "7", "stroke_adjust": "-2", "paste_keep": ".25"})
    assert (settings.seed, settings.stroke_adjust, settings.paste_keep) == (7, -2, 0.25)
    assert quilt_settings({"seed": "", "order": None}).seed == QuiltSettings().seed
    with pytest.raises(DemoError, match=r"^seed=1e3: must be an integer"):
        quilt_settings({"seed": "1e3"})


def test_overlap_is_checked_against_the_model_patch():
    settings = QuiltSettings(overlap=20)
    settings.check_patch(64)
    with pytest.raises(ConfigError, match=r"^overlap=20: must be at most half .* 32"):
        settings.check_patch(32)
    with pytest.raises(ConfigError, match=r"^grid.overlap=20: "):
        settings.check_patch(32, keys=True)


def test_numpy_numbers_are_accepted_as_plain_ones():
    settings = QuiltSettings(seed=np.int64(3), paste_keep=np.float32(0.25), overlap=np.int32(8))
    assert type(settings.seed) is int and type(settings.overlap) is int
    assert type(settings.paste_keep) is float and settings.paste_keep == 0.25
