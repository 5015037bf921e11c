"""The web demo: its JSON API in-process, and the page driven in a real headless Chromium."""

from __future__ import annotations

import base64
import importlib.util
import io as _io
import json
import os
import re
import select
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
import torch
from PIL import Image

from helpers import TINY
from sketchpatch.assets import CHECKPOINT_DIR
from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.models.st_gan import SeamlessTranslationGAN
from sketchpatch.quilting.orders import ORDERS
from sketchpatch.web.app import (
    MAX_UPLOAD_BYTES,
    PAGE,
    REFUSED_CHECKPOINT,
    Demo,
    DemoError,
    host_allowed,
    make_server,
)
from sketchpatch.web.headless import find_chromium, stylize_in_browser

pytestmark = pytest.mark.usefixtures("one_thread")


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


@contextmanager
def _serving(demo: Demo, **kwargs) -> Iterator[str]:
    """``demo`` on a free port of 127.0.0.1, serving in a thread; yields its URL."""
    srv = make_server(demo, port=0, **kwargs)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{srv.server_port}/"
    finally:
        srv.shutdown()
        srv.server_close()


@pytest.fixture(scope="module")
def server(tiny_ckpt):
    """The demo with the tiny checkpoint, socket reads timing out after 1 s."""
    with _serving(Demo(checkpoints={"tiny": tiny_ckpt}), timeout=1.0) as url:
        yield url


@pytest.fixture()
def house(tmp_path) -> Path:
    path = tmp_path / "house.png"
    io.write_ink(path, sample_sketches()["house"])
    return path


def _post(url: str, body: dict, **headers: str) -> tuple[int, dict]:
    """POST ``body`` to the stylize route as the page does (with its ``Origin``)."""
    headers = {"Origin": url.rstrip("/"), **headers}
    req = urllib.request.Request(
        url + "api/stylize", data=json.dumps(body).encode(), headers=headers, method="POST"
    )
    return _open(req)


def _open(req: urllib.request.Request | str) -> tuple[int, dict]:
    """Status and JSON reply of a request."""
    try:
        with urllib.request.urlopen(req, timeout=60) as reply:
            return reply.status, json.loads(reply.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read() or b"{}")


def _raw(url: str, headers: str, body: bytes = b"", close: bool = False) -> tuple[int, float]:
    """POST a hand-made request (``headers``: lines after Host and Origin); its status and
    the seconds until the reply. ``close``: shut the sending side after ``body``."""
    host = urlparse(url).netloc
    head = f"POST /api/stylize HTTP/1.1\r\nHost: {host}\r\nOrigin: http://{host}\r\n"
    head += "".join(f"{line}\r\n" for line in headers.splitlines() if line) + "\r\n"
    with socket.create_connection(("127.0.0.1", urlparse(url).port), timeout=20) as conn:
        start = time.perf_counter()
        conn.sendall(head.encode() + body)
        if close:
            conn.shutdown(socket.SHUT_WR)
        reply = b""
        while chunk := conn.recv(65536):
            reply += chunk
    return int(reply.split()[1]), time.perf_counter() - start


def _svg_url(svg: str) -> str:
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()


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
    assert options["orders"] == list(ORDERS) and "house" in options["samples"]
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
        ({"model": "style:nope", "image": "x"}, "pick one of the offered models"),
        ({"ckpt": "/no/such.ckpt", "image": "x"}, REFUSED_CHECKPOINT),
        ({"model": "ckpt:tiny", "order": "zigzag", "image": "x"}, "order=zigzag: must be one of"),
        ({"model": "ckpt:tiny", "stroke_adjust": "big", "image": "x"}, "stroke_adjust=big"),
        # malformed fields (once HTTP 500)
        ({"model": ["ckpt:tiny"], "image": "x"}, "model must be a string"),
        ({"ckpt": {"path": "x"}, "image": "x"}, "ckpt must be a string"),
        ({"model": "ckpt:tiny", "order": 3, "image": "x"}, "order=3: must be one of"),
        ({"model": "ckpt:tiny", "seed": "1e3", "image": "x"}, "seed=1e3: must be an integer"),
        ({"model": "ckpt:tiny", "seed": 1.5, "image": "x"}, "seed=1.5: must be an integer"),
        ({"model": "ckpt:tiny", "seed": True, "image": "x"}, "seed=true: must be an integer"),
        ({"model": "ckpt:tiny", "seed": -1, "image": "x"}, "seed=-1: must be an integer in [0,"),
        ({"model": "ckpt:tiny", "seed": 2**64, "image": "x"}, "must be an integer in [0,"),
        ({"model": "ckpt:tiny", "seed": "9" * 5000, "image": "x"}, "99...: must be an integer"),
        ({"model": "ckpt:tiny", "stroke_adjust": [1], "image": "x"}, "stroke_adjust=[1]"),
        ({"model": "ckpt:tiny", "image": 5}, "upload or draw"),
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


@pytest.mark.slow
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


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None, reason="no system Chromium (/usr/bin/chromium)")
def test_drawing_in_headless_chromium(server, tmp_path):
    """Draw a zigzag with the mouse on the blank canvas and stylize it."""
    zigzag = [(0.1 + 0.08 * i, 0.3 + 0.4 * (i % 2)) for i in range(11)]
    circle = [(0.5 + 0.15 * np.cos(t), 0.5 + 0.2 * np.sin(t)) for t in np.linspace(0, 6.3, 40)]
    seen = stylize_in_browser(
        server, None, tmp_path / "drawn.png", strokes=[zigzag, circle], model="ckpt:tiny"
    )
    assert seen["status"] == "done" and seen["result"] == [512, 384] and seen["order_png"]


@pytest.mark.parametrize(
    "href",
    ["{secret}", "../../../../../../../..{secret}", "file://{secret}", "http://127.0.0.1:9/s.png"],
)
def test_uploaded_svg_may_reference_nothing(server, tmp_path, href):
    """A local PNG an uploaded SVG names is not drawn: the upload is refused."""
    pytest.importorskip("resvg_py")
    secret = tmp_path / "secret.png"
    checks = np.indices((64, 64)).sum(0) % 16 < 8
    Image.fromarray(np.where(checks, 0, 255).astype(np.uint8)).save(secret)
    svg = (
        '<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64">'
        '<image href="{}" width="64" height="64"/></svg>'
    )
    upload = _svg_url(svg.format(href.format(secret=secret)))
    status, r = _post(server, {"image": upload, "model": "ckpt:tiny"})
    assert status == 400 and "it may reference no files or URLs" in r["error"], r
    assert "png" not in r and str(tmp_path) not in r["error"].replace(str(secret), "")
    # the same picture embedded in the upload is drawn, so a referenced one would show
    embedded = "data:image/png;base64," + base64.b64encode(secret.read_bytes()).decode()
    status, r = _post(server, {"image": _svg_url(svg.format(embedded)), "model": "ckpt:tiny"})
    assert status == 200 and not r["info"]["empty"] and r["info"]["patches"] > 0


def test_host_names_the_bound_address():
    assert host_allowed("127.0.0.1:8000", "127.0.0.1", 8000)
    assert host_allowed("LOCALHOST:8000", "127.0.0.1", 8000)
    assert host_allowed("[::1]:8000", "::1", 8000) and host_allowed("localhost:8000", "::1", 8000)
    assert host_allowed("127.0.0.1", "127.0.0.1", 80)
    for header in ("evil.example:8000", "127.0.0.1:8001", "127.0.0.1", "[::1]:8000", ""):
        assert not host_allowed(header, "127.0.0.1", 8000), header
    # bound to every address: any IP address or localhost with the port, never a DNS name
    assert host_allowed("192.168.1.5:8000", "0.0.0.0", 8000)
    assert host_allowed("[fe80::1]:8000", "::", 8000)
    assert not host_allowed("rebind.example:8000", "0.0.0.0", 8000)
    assert not host_allowed("192.168.1.5:8001", "0.0.0.0", 8000)


def test_requests_from_elsewhere_are_refused(server):
    """DNS rebinding (a foreign Host) and cross-origin POSTs get 403."""
    port = urlparse(server).port
    for host in (f"rebind.example:{port}", f"127.0.0.1:{port + 1}"):
        req = urllib.request.Request(server + "api/options", headers={"Host": host})
        assert _open(req) == (403, {"error": "unexpected Host header"})
    req = urllib.request.Request(server + "api/options", headers={"Host": f"localhost:{port}"})
    assert _open(req)[0] == 200
    for origin in ("http://evil.example", "null", f"https://127.0.0.1:{port}"):
        assert _post(server, {}, Origin=origin) == (403, {"error": "cross-origin request refused"})
    assert _raw(server.replace("127.0.0.1", "localhost"), "Content-Length: 2", b"{}")[0] == 400
    # no Origin: the Referer decides
    req = urllib.request.Request(server + "api/stylize", data=b"{}", method="POST")
    assert _open(req)[0] == 403
    req.add_header("Referer", server + "index.html")
    assert _open(req)[0] == 400


def test_models_are_picked_from_the_offered_names(tiny_ckpt):
    """``--no-paths``: a model name is looked up, never joined into a path."""
    demo = Demo(checkpoints={"tiny": tiny_ckpt}, allow_paths=False)
    escape = os.path.relpath(tiny_ckpt.with_suffix(""), CHECKPOINT_DIR)
    assert (CHECKPOINT_DIR / f"{escape}.ckpt").resolve() == tiny_ckpt.resolve()
    for model in (f"style:{escape}", "ckpt:../tiny", f"ckpt:{tiny_ckpt}", "style:", None):
        with pytest.raises(DemoError, match="pick one of the offered models"):
            demo.stylize({"model": model, "image": "x"})
    with pytest.raises(DemoError, match="--no-paths"):
        demo.stylize({"ckpt": str(tiny_ckpt), "image": "x"})


def test_refused_checkpoint_paths_read_alike(tmp_path):
    """Missing, a folder, not a checkpoint, a bad ``~user``: one message, whatever exists."""
    (tmp_path / "junk.ckpt").write_bytes(b"not a checkpoint")
    demo, messages = Demo(), set()
    for path in ("missing.ckpt", ".", "junk.ckpt", "~no-such-user-x/a.ckpt"):
        with pytest.raises(DemoError) as err:
            demo.stylize({"ckpt": str(tmp_path / path) if path[0] != "~" else path, "image": "x"})
        messages.add(str(err.value))
    assert messages == {REFUSED_CHECKPOINT}


@pytest.mark.parametrize(
    ("headers", "body", "close", "status"),
    [
        ("", b"{}", True, 411),
        ("Content-Length: -1", b"{}", True, 400),
        ("Content-Length: 2x", b"{}", True, 400),
        ("Content-Length: 2\nContent-Length: 3", b"{}", True, 400),
        ("Content-Length: 2\nTransfer-Encoding: chunked", b"{}", True, 400),
        (f"Content-Length: {MAX_UPLOAD_BYTES + 1}", b"", False, 413),
        ("Content-Length: 100", b"{}", True, 400),  # shorter than declared, then closed
        ("Content-Length: 100", b"{}", False, 408),  # shorter, left open: the timeout
        ("Content-Length: 9", b"{not json", True, 400),
        ("Content-Length: 2", b"\xff\xfe", True, 400),
        ("Content-Length: 3", b"[1]", True, 400),
        ("Content-Length: 200000", b"[" * 200_000, True, 400),  # too deep for the parser
    ],
)
def test_malformed_requests_get_4xx_quickly(server, headers, body, close, status):
    got, seconds = _raw(server, headers, body, close)
    assert got == status and seconds < 5


def test_stylize_jobs_are_bounded(tiny_ckpt, monkeypatch):
    """With ``max_jobs`` requests in hand one more gets 503 at once; none is queued."""
    demo = Demo(checkpoints={"tiny": tiny_ckpt}, max_jobs=1)
    entered, release = threading.Event(), threading.Event()

    def held(request: dict) -> dict:
        entered.set()
        release.wait(20)
        return {"held": True}

    monkeypatch.setattr(demo, "_stylize", held)
    with _serving(demo) as url:
        first: list = []
        thread = threading.Thread(target=lambda: first.append(_post(url, {})))
        thread.start()
        assert entered.wait(20)
        status, reply = _post(url, {})
        release.set()
        thread.join(20)
        assert (status, first) == (503, [(200, {"held": True})]) and "busy" in reply["error"]
        assert _post(url, {}) == (200, {"held": True})


def test_connections_are_bounded():
    """Past ``max_connections`` open connections a new one is answered 503 and closed."""
    with _serving(Demo(), max_connections=1, timeout=1.0) as url:
        # accepted first, it holds the one slot until it closes or its read times out
        idle = socket.create_connection(("127.0.0.1", urlparse(url).port))
        try:
            assert _open(url + "api/options")[0] == 503
        finally:
            idle.close()
        status, deadline = 503, time.monotonic() + 5
        while status == 503 and time.monotonic() < deadline:  # until its thread has ended
            status = _open(url + "api/options")[0]
        assert status == 200


def _peak_rss_mib(pid: int) -> float | None:
    """A process's peak resident memory (``VmHWM``) in MiB; None off Linux."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    return int(re.search(r"VmHWM:\s*(\d+) kB", status).group(1)) / 1024


@pytest.mark.slow
def test_load_four_clients(tiny_ckpt, tmp_path):
    """4 clients POST a tiny sketch for ~3 s to the demo started as from the command line,
    on loopback: no errors (a 503 when both job slots are taken is expected)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}
    command = [sys.executable, "-m", "sketchpatch.web", "--port", "0", "--no-paths"]
    proc = subprocess.Popen(
        [*command, "--ckpt", str(tiny_ckpt)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    try:
        assert select.select([proc.stdout], [], [], 60)[0], "the demo did not start"
        url = re.search(r"http://\S+/", proc.stdout.readline()).group(0)
        sketch = np.zeros((1, 48, 48), np.float32)
        sketch[0, 10:38, 22:26] = sketch[0, 22:26, 10:38] = 1
        io.write_ink(tmp_path / "plus.png", sketch)
        image = base64.b64encode((tmp_path / "plus.png").read_bytes()).decode()
        body = {"image": f"data:image/png;base64,{image}", "model": "ckpt:tiny"}
        assert _post(url, body)[0] == 200  # warm: the model is loaded once
        results: list[tuple[int, float]] = []
        deadline = time.monotonic() + 3

        def client() -> None:
            while time.monotonic() < deadline:
                start = time.perf_counter()
                try:
                    status = _post(url, body)[0]
                except OSError:
                    status = 0
                results.append((status, time.perf_counter() - start))
                if status == 503:
                    time.sleep(0.02)  # as Retry-After asks, briefly

        clients = [threading.Thread(target=client) for _ in range(4)]
        for thread in clients:
            thread.start()
        for thread in clients:
            thread.join()
        peak = _peak_rss_mib(proc.pid)
    finally:
        proc.terminate()
        proc.wait(10)
    ok = [seconds for status, seconds in results if status == 200]
    busy = sum(status == 503 for status, _ in results)
    errors = len(results) - len(ok) - busy
    p50, p99 = np.percentile(ok, [50, 99]) * 1000
    print(
        f"\nload, 4 clients x 3 s: {len(ok)} ok, {busy} busy (503), {errors} errors; "
        f"latency p50 {p50:.0f} ms, p99 {p99:.0f} ms; server peak RSS "
        + (f"{peak:.0f} MiB" if peak is not None else "n/a")
    )
    assert errors == 0 and ok
