"""The local web demo: one page (``page.html``) and a small JSON API on the standard library's
HTTP server.

No web framework and nothing fetched at run time: the page is one self-contained HTML file
(system fonts, no scripts or styles from elsewhere), so it works with no network at all.
Routes:

* ``GET /``: the page;
* ``GET /api/options``: the models to pick from (shipped styles, checkpoints given at start),
  orders, sample sketch names, whether SVG output is available;
* ``GET /api/sample?name=NAME``: a built-in sample sketch as a PNG;
* ``POST /api/stylize``: JSON ``{"image": data URL, "model": id, "ckpt": path, "order",
  "stroke_adjust", "seed"}`` -> JSON ``{"png", "gif", "order_png": data URLs, "svg": text or
  null, "info": {...}}`` or ``{"error": message}`` (status 400).

Stylization is the library's: an ST checkpoint (loaded once, kept) through
:func:`sketchpatch.inference.translator.torch_translator` and
:func:`sketchpatch.inference.sketch.stylize_array`; one request at a time.
"""

from __future__ import annotations

import base64
import binascii
import io as _io
import json
import logging
import re
import tempfile
import threading
import time
from dataclasses import dataclass, field
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlparse

import numpy as np
import torch
from PIL import Image

from sketchpatch.assets import shipped_checkpoint, shipped_styles
from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.inference.methods import load_st_generator
from sketchpatch.inference.sketch import QuiltSettings, stylize_array
from sketchpatch.inference.svg import SVGUnavailable, ink_to_svg, require_vtracer
from sketchpatch.inference.translator import torch_translator
from sketchpatch.models.checkpoint import CheckpointError
from sketchpatch.quilting.orders import ORDERS
from sketchpatch.quilting.render import order_image, save_gif

logger = logging.getLogger(__name__)

PAGE = Path(__file__).resolve().parent / "page.html"
DEFAULT_PORT = 7860
MAX_UPLOAD_BYTES = 32 * 1024 * 1024  # a request body larger than this is refused
MAX_PIXELS = 4_000_000  # largest sketch the demo stylizes (width x height)
# data URL media types the page may send, and the file suffix the reader needs
MEDIA_SUFFIX = {
    "image/png": ".png",
    "image/jpeg": ".jpg",
    "image/bmp": ".bmp",
    "image/tiff": ".tiff",
    "image/webp": ".webp",
    "image/svg+xml": ".svg",
}


class DemoError(ValueError):
    """A request the demo cannot serve (bad image, unknown model); the message is shown."""


@dataclass
class LoadedModel:
    """An ST checkpoint ready to quilt with (see :func:`load_st_generator`)."""

    generator: torch.nn.Module
    meta: dict[str, Any]
    seed_patch: np.ndarray | None
    mtime: float


@dataclass
class Demo:
    """The demo's state: the models to offer and those loaded so far.

    Args:
        checkpoints: extra ST checkpoints offered by name (``ckpt:<stem>``) beside the
            shipped styles (``style:<name>``).
        allow_paths: let the page name any checkpoint file on this machine (the path box).
        device: torch device to stylize on.
    """

    checkpoints: dict[str, Path] = field(default_factory=dict)
    allow_paths: bool = True
    device: str = "cpu"
    _models: dict[str, LoadedModel] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def options(self) -> dict[str, Any]:
        """What the page offers: ``models`` [{id, label}], ``orders``, ``samples``, ``svg``."""
        models = [{"id": f"style:{s}", "label": f"{s} (shipped)"} for s in shipped_styles()]
        models += [{"id": f"ckpt:{n}", "label": f"{n} ({p})"} for n, p in self.checkpoints.items()]
        try:
            require_vtracer()
            svg = True
        except SVGUnavailable:
            svg = False
        return {
            "models": models,
            "orders": list(ORDERS),
            "samples": list(sample_sketches()),
            "svg": svg,
            "allow_paths": self.allow_paths,
        }

    def checkpoint_path(self, model: str | None, ckpt: str | None) -> Path:
        """The checkpoint file of a request: the path box when filled, else the picked model.

        Raises:
            DemoError: nothing picked, an unknown model, or a missing file.
        """
        if ckpt and ckpt.strip():
            if not self.allow_paths:
                raise DemoError("this demo was started without checkpoint paths (--no-paths)")
            path = Path(ckpt.strip()).expanduser()
        elif model and model.startswith("style:"):
            found = shipped_checkpoint(model[len("style:") :])
            if found is None:
                raise DemoError(f"no shipped model for {model[len('style:') :]!r}")
            path = found
        elif model and model.startswith("ckpt:") and model[len("ckpt:") :] in self.checkpoints:
            path = self.checkpoints[model[len("ckpt:") :]]
        else:
            raise DemoError("pick a model or give the path of a checkpoint")
        if not path.is_file():
            raise DemoError(f"{path}: no such checkpoint file")
        return path

    def load(self, path: Path) -> LoadedModel:
        """The ST model of ``path``, loaded once (again when the file changes)."""
        key, mtime = str(path.resolve()), path.stat().st_mtime
        cached = self._models.get(key)
        if cached is None or cached.mtime != mtime:
            try:
                generator, meta, seed = load_st_generator(path)
            except CheckpointError as err:
                raise DemoError(str(err)) from None
            cached = LoadedModel(generator, meta, seed if seed.any() else None, mtime)
            self._models[key] = cached
        return cached

    def stylize(self, request: dict[str, Any]) -> dict[str, Any]:
        """Serve one ``POST /api/stylize`` body (see the module docstring).

        Raises:
            DemoError: a bad request (its message is for the page).
        """
        model = self.load(self.checkpoint_path(request.get("model"), request.get("ckpt")))
        order = str(request.get("order") or "bfs")
        if order not in ORDERS:
            raise DemoError(f"order must be one of {', '.join(ORDERS)}")
        adjust = parse_adjust(request.get("stroke_adjust", 0))
        try:
            seed = int(request.get("seed") or 0)
        except (TypeError, ValueError):
            raise DemoError("seed must be an integer") from None
        channels = int(model.meta["channels"])
        with tempfile.TemporaryDirectory(prefix="sketchpatch-web-") as tmp:
            sketch = read_data_url(request.get("image"), Path(tmp), channels)
            settings = QuiltSettings(
                order=order, seed=seed, stroke_adjust=adjust, record_frames=True
            )
            start = time.perf_counter()
            with self._lock, torch.inference_mode():
                translate = torch_translator(model.generator, self.device)
                result = stylize_array(
                    sketch,
                    translate,
                    settings,
                    int(model.meta["patch_size"]),
                    float(model.meta.get("exemplar_stroke_width", 0.0)),
                    seed_patch=model.seed_patch,
                )
            seconds = time.perf_counter() - start
            out = Path(tmp)
            io.write_ink(out / "styled.png", result.styled)
            reply: dict[str, Any] = {
                "png": data_url(out / "styled.png", "image/png"),
                "gif": None,
                "order_png": None,
                "svg": None,
            }
            if result.frames and result.canvas is not None:
                save_gif([result.canvas, *result.frames], out / "quilting.gif")
                reply["gif"] = data_url(out / "quilting.gif", "image/gif")
            if result.grid is not None and result.traversal is not None:
                picture = order_image(result.canvas, result.grid, result.traversal)
                rgb = (np.clip(picture, 0, 1) * 255).round().astype(np.uint8)
                Image.fromarray(np.moveaxis(rgb, 0, -1)).save(out / "order.png")
                reply["order_png"] = data_url(out / "order.png", "image/png")
        try:
            reply["svg"] = ink_to_svg(result.styled)
        except SVGUnavailable as err:
            reply["svg_error"] = str(err)
        h, w = result.styled.shape[1:]
        reply["info"] = {
            "size": [w, h],
            "patches": result.info.translated if result.info is not None else 0,
            "stroke_iterations": result.stroke_iterations,
            "seconds": round(seconds, 2),
            "style": model.meta.get("style", ""),
            "empty": result.empty,
        }
        return reply


def parse_adjust(value: Any) -> int | str:
    """``stroke_adjust`` from the page: ``"auto"`` or an integer (dilate > 0, erode < 0)."""
    if str(value).strip() == "auto":
        return "auto"
    try:
        n = int(str(value).strip() or 0)
    except ValueError:
        raise DemoError("stroke adjust must be auto or an integer") from None
    if abs(n) > 10:
        raise DemoError("stroke adjust must lie in -10..10")
    return n


def read_data_url(url: Any, folder: Path, channels: int = 1) -> np.ndarray:
    """Decode an uploaded image (``data:<type>;base64,...``) with the sketch reader.

    Returns:
        ``(channels, H, W)`` float32 ink (ink = 1; white-on-black is flipped).

    Raises:
        DemoError: not a data URL of a supported image, or an unreadable one.
    """
    if not isinstance(url, str) or not url:
        raise DemoError("upload or draw a sketch first")
    match = re.fullmatch(r"data:([\w/+.-]+)(?:;[\w=.-]+)*;base64,(.*)", url, flags=re.S)
    if match is None or match.group(1) not in MEDIA_SUFFIX:
        raise DemoError(f"unsupported image; send one of {', '.join(MEDIA_SUFFIX.values())}")
    try:
        raw = base64.b64decode(match.group(2), validate=False)
    except (binascii.Error, ValueError):
        raise DemoError("the image is not valid base64") from None
    path = folder / f"sketch{MEDIA_SUFFIX[match.group(1)]}"
    path.write_bytes(raw)
    try:
        return io.read_sketch(path, channels, MAX_PIXELS)
    except io.InputError as err:
        raise DemoError(str(err).replace(str(path), "the image")) from None


def data_url(path: Path, media: str) -> str:
    """A file as a ``data:`` URL."""
    return f"data:{media};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def sample_png(name: str) -> bytes:
    """A built-in sample sketch as black-on-white PNG bytes.

    Raises:
        DemoError: no sample of that name.
    """
    sketches = sample_sketches()
    if name not in sketches:
        raise DemoError(f"no sample {name!r} (samples: {', '.join(sketches)})")
    paper = ((1 - np.clip(sketches[name][0], 0, 1)) * 255).round().astype(np.uint8)
    buf = _io.BytesIO()
    Image.fromarray(paper).save(buf, format="PNG")
    return buf.getvalue()


def make_handler(demo: Demo) -> type[BaseHTTPRequestHandler]:
    """The request handler class serving ``demo``."""

    class Handler(BaseHTTPRequestHandler):
        server_version = "sketchpatch-web"

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
            logger.info("%s %s", self.address_string(), format % args)

        def _send(self, status: int, body: bytes, media: str) -> None:
            self.send_response(status)
            self.send_header("Content-Type", media)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def _json(self, status: int, obj: dict[str, Any]) -> None:
            self._send(status, json.dumps(obj).encode(), "application/json")

        def do_GET(self) -> None:  # noqa: N802
            url = urlparse(self.path)
            if url.path in ("/", "/index.html"):
                self._send(HTTPStatus.OK, PAGE.read_bytes(), "text/html; charset=utf-8")
            elif url.path == "/api/options":
                self._json(HTTPStatus.OK, demo.options())
            elif url.path == "/api/sample":
                name = parse_qs(url.query).get("name", [""])[0]
                try:
                    self._send(HTTPStatus.OK, sample_png(name), "image/png")
                except DemoError as err:
                    self._json(HTTPStatus.NOT_FOUND, {"error": str(err)})
            else:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"no such page: {url.path}"})

        def do_POST(self) -> None:  # noqa: N802
            if urlparse(self.path).path != "/api/stylize":
                self._json(HTTPStatus.NOT_FOUND, {"error": "no such endpoint"})
                return
            length = int(self.headers.get("Content-Length") or 0)
            if length > MAX_UPLOAD_BYTES:
                self._json(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, {"error": "image too large"})
                return
            try:
                request = json.loads(self.rfile.read(length) or b"{}")
                if not isinstance(request, dict):
                    raise DemoError("the request must be a JSON object")
                self._json(HTTPStatus.OK, demo.stylize(request))
            except (DemoError, json.JSONDecodeError) as err:
                self._json(HTTPStatus.BAD_REQUEST, {"error": str(err)})
            except Exception as err:  # report, keep serving
                logger.exception("stylization failed")
                self._json(HTTPStatus.INTERNAL_SERVER_ERROR, {"error": f"failed: {err}"})

    return Handler


def make_server(
    demo: Demo, host: str = "127.0.0.1", port: int = DEFAULT_PORT
) -> ThreadingHTTPServer:
    """An HTTP server for ``demo`` (port 0: a free port; ``server.server_port`` tells)."""
    server = ThreadingHTTPServer((host, port), make_handler(demo))
    server.daemon_threads = True
    return server
