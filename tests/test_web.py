"""The web demo: its JSON API in-process, and the page driven in a real headless Chromium."""

from __future__ import annotations

import base64
import importlib.util
import io as _io
import json
import re
import threading
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.models.st_gan import SeamlessTranslationGAN
from sketchpatch.web.app import PAGE, Demo, make_server
from sketchpatch.web.headless import find_chromium, stylize_in_browser

TINY = {
    "generator": {"ngf": 4, "n_blocks": 1},
    "discriminator": {"ndf": 4, "n_layers": 2},
    "loss": {"w_disc": 0.0},
    "optim": {},
    "schedule": {"n_constant": 1, "n_decay": 1},
    "channels_last": False,
}


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """Tiny nets run fastest on one thread (two spin-wait each other on a busy 2-core CPU)."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def tiny_ckpt(tmp_path_factory) -> Path:
    """An untrained tiny ST checkpoint (the page shows whatever it draws)."""
    torch.manual_seed(0)
    module = SeamlessTranslationGAN(
        **TINY, style="double", style_info={"kind": "procedural", "pattern": "double"}
    )
    ckpt = {"state_dict": module.state_dict()}
    module.on_save_checkpoint(ckpt)
    path = tmp_path_factory.mktemp("web") / "tiny.ckpt"
    torch.save(ckpt, path)
    return path


@pytest.fixture(scope="module")
def server(tiny_ckpt):
    """The demo on a free port of 127.0.0.1, serving in a thread."""
    srv = make_server(Demo(checkpoints={"tiny": tiny_ckpt}), port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_port}/"
    srv.shutdown()
    srv.server_close()


@pytest.fixture()
def house(tmp_path) -> Path:
    path = tmp_path / "house.png"
    io.write_ink(path, sample_sketches()["house"])
    return path


def _post(url: str, body: dict) -> tuple[int, dict]:
    req = urllib.request.Request(
        url + "api/stylize", data=json.dumps(body).encode(), method="POST"
    )
    try:
        with urllib.request.urlopen(req, timeout=60) as reply:
            return reply.status, json.loads(reply.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read())


def _image(url: str) -> Image.Image:
    return Image.open(_io.BytesIO(base64.b64decode(url.split(",", 1)[1])))


def test_page_is_self_contained():
    """Nothing on the page comes from another host: it renders with no network."""
    page = PAGE.read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert not re.search(r"@import|url\(\s*['\"]?(https?:)?//", page)


def test_api_stylizes_an_upload(server, tiny_ckpt, house):
    with urllib.request.urlopen(server + "api/options") as reply:
        options = json.loads(reply.read())
    assert {"id": "ckpt:tiny", "label": f"tiny ({tiny_ckpt})"} in options["models"]
    assert options["orders"] == ["raster", "bfs", "bfs_mst"] and "house" in options["samples"]
    image = "data:image/png;base64," + base64.b64encode(house.read_bytes()).decode()
    status, r = _post(
        server, {"image": image, "model": "ckpt:tiny", "order": "raster", "stroke_adjust": "1"}
    )
    assert status == 200, r
    w, h = Image.open(house).size
    assert _image(r["png"]).size == (w, h) and r["info"]["size"] == [w, h]
    assert _image(r["gif"]).n_frames > 1 and _image(r["order_png"]).mode == "RGB"
    assert r["info"]["patches"] > 0 and r["info"]["stroke_iterations"] == 1
    if options["svg"]:
        assert re.search(rf'<svg[^>]* width="{w}" height="{h}"', r["svg"])
    # the path box names the same checkpoint
    status, r = _post(server, {"image": image, "ckpt": str(tiny_ckpt), "order": "bfs_mst"})
    assert status == 200, r


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ({"model": "ckpt:tiny"}, "upload or draw"),
        ({"model": "ckpt:tiny", "image": "data:text/plain;base64,aGk="}, "unsupported image"),
        ({"model": "ckpt:tiny", "image": "data:image/png;base64,aGk="}, "image"),
        ({"model": "style:nope", "image": "x"}, "no shipped model"),
        ({"ckpt": "/no/such.ckpt", "image": "x"}, "no such checkpoint"),
        ({"model": "ckpt:tiny", "order": "zigzag", "image": "x"}, "order must be"),
        ({"model": "ckpt:tiny", "stroke_adjust": "big", "image": "x"}, "stroke adjust"),
    ],
)
def test_api_bad_requests_say_why(server, body, message):
    status, r = _post(server, body)
    assert status == 400 and message in r["error"]


def test_sample_sketch_route(server):
    with urllib.request.urlopen(server + "api/sample?name=cat") as reply:
        assert Image.open(_io.BytesIO(reply.read())).mode == "L"
    with pytest.raises(urllib.error.HTTPError):
        urllib.request.urlopen(server + "api/sample?name=dog")


@pytest.mark.skipif(
    find_chromium() is None,
    reason="no system Chromium (/usr/bin/chromium): apt-get install chromium for the browser test",
)
def test_page_in_headless_chromium(server, house, tmp_path):
    """Load the page, upload a sample sketch, stylize, wait for the result, screenshot."""
    shot = tmp_path / "screenshot.png"
    seen = stylize_in_browser(server, house, shot, model="ckpt:tiny", timeout=45)
    assert seen["status"] == "done"
    assert seen["result"] == list(Image.open(house).size)
    assert seen["gif"] and seen["order_png"]
    assert seen["hosts"] == ["127.0.0.1"]  # nothing fetched from elsewhere
    assert seen["svg"] == (importlib.util.find_spec("vtracer") is not None)
    w, h = Image.open(shot).size
    assert w == 1280 and h > 600


@pytest.mark.skipif(find_chromium() is None, reason="no system Chromium (/usr/bin/chromium)")
def test_drawing_in_headless_chromium(server, tmp_path):
    """Draw a zigzag with the mouse on the blank canvas and stylize it."""
    zigzag = [(0.1 + 0.08 * i, 0.3 + 0.4 * (i % 2)) for i in range(11)]
    circle = [(0.5 + 0.15 * np.cos(t), 0.5 + 0.2 * np.sin(t)) for t in np.linspace(0, 6.3, 40)]
    seen = stylize_in_browser(
        server, None, tmp_path / "drawn.png", strokes=[zigzag, circle], model="ckpt:tiny"
    )
    assert seen["status"] == "done" and seen["result"] == [512, 384] and seen["order_png"]
