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
  "stroke_adjust", "seed", ...}`` (any option of :data:`WEB_OPTIONS`, checked against the
  limits the command line and the API check, :mod:`sketchpatch.inference.limits`) -> JSON
  ``{"png", "gif", "order_png": data URLs, "svg": text or null, "info": {...}}`` or
  ``{"error": message}`` (status 400 for a malformed request, 403, 411, 413, 408, or 503
  when ``Demo.max_jobs`` jobs are already in hand).

Stylization is the library's: an ST checkpoint (loaded once, kept) as the
:class:`sketchpatch.api.Stylizer` that the command line and the Python API run (the same
backend choice, ``backend=auto``), its :meth:`~sketchpatch.api.Stylizer.stylize_ink`; one at
a time.

Hardening: a request must name the bound address in its ``Host`` header (a page elsewhere
cannot reach the server by DNS rebinding), and a POST must come from the server's own page
(``Origin``, else ``Referer``); bodies are bounded in size and time, connections and jobs in
number; models are picked by name from a fixed list; uploaded SVGs may reference no files
(:func:`sketchpatch.data.svg_refs.confine_svg`). The standard library's ``http.server``
rather than a maintained server such as Starlette on uvicorn: the project installs from its
own package list, which has neither, and one page with two JSON routes on loopback needs no
framework once the server is hardened as above; a public deployment would want one.
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import io as _io
import ipaddress
import json
import logging
import re
import socket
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
from PIL import Image

from sketchpatch.api import Stylizer
from sketchpatch.assets import CHECKPOINT_DIR, shipped_styles
from sketchpatch.data import io
from sketchpatch.data.procedural import sample_sketches
from sketchpatch.inference.limits import LIMITS, check_option
from sketchpatch.inference.sketch import QuiltSettings
from sketchpatch.inference.svg import SVGUnavailable, ink_to_svg, require_vtracer
from sketchpatch.quilting.orders import ORDERS
from sketchpatch.quilting.render import order_image, save_gif
from sketchpatch.runtime.config_utils import ConfigError, Rule

logger = logging.getLogger(__name__)

PAGE = Path(__file__).resolve().parent / "page.html"
DEFAULT_PORT = 7860
MAX_UPLOAD_BYTES = 32 * 1024 * 1024  # a request body larger than this is refused
MAX_PIXELS = 4_000_000  # largest sketch the demo stylizes by default (width x height)
REQUEST_TIMEOUT = 10.0  # seconds a socket read or write may wait
BODY_SECONDS = 60.0  # the whole request body must arrive within this
MAX_CONNECTIONS = 32  # connections served at once; more are answered 503
MAX_JOBS = 2  # stylize requests in hand at once (one running, one waiting); more: 503
# a form's text of an integer / a decimal number (bounded: no huge conversions)
FORM_INTEGER = r"[+-]?[0-9]{1,20}"
FORM_NUMBER = r"[+-]?(?:[0-9]{1,20}(?:\.[0-9]{0,20})?|\.[0-9]{1,20})"
# the quilting options a request may set: all but the server's (memory, the GIF it records)
WEB_OPTIONS = tuple(n for n in LIMITS if n not in ("max_batch", "record_frames", "max_pixels"))
REFUSED_CHECKPOINT = "cannot load that checkpoint"  # one message, whatever the reason
WILDCARD_HOSTS = ("", "0.0.0.0", "::")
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
    """A request the demo cannot serve (bad image, unknown model): message and HTTP status."""

    def __init__(self, message: str, status: int = HTTPStatus.BAD_REQUEST) -> None:
        super().__init__(message)
        self.status = status


@dataclass
class LoadedModel:
    """An ST checkpoint ready to quilt with: the :class:`~sketchpatch.api.Stylizer` that the
    library and the command line run, and the file's modification time."""

    stylizer: Stylizer
    mtime: float


@dataclass
class Demo:
    """The demo's state: the models to offer and those loaded so far.

    Args:
        checkpoints: extra ST checkpoints offered by name (``ckpt:<stem>``) beside the
            shipped styles (``style:<name>``); these names are the only ones resolved.
        allow_paths: let the page name any checkpoint file on this machine (the path box).
        device: torch device to stylize on.
        max_jobs: stylize requests in hand at once; one more is refused (503).
        max_pixels: largest sketch stylized (``width * height``, the command line's
            ``max_pixels``).

    Raises:
        ConfigError: ``max_pixels`` outside its limit (:mod:`sketchpatch.inference.limits`).
    """

    checkpoints: dict[str, Path] = field(default_factory=dict)
    allow_paths: bool = True
    device: str = "cpu"
    max_jobs: int = MAX_JOBS
    max_pixels: int = MAX_PIXELS
    _named: dict[str, tuple[str, Path]] = field(init=False)
    _models: dict[str, LoadedModel] = field(default_factory=dict)
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _jobs: threading.BoundedSemaphore = field(init=False)

    def __post_init__(self) -> None:
        check_option("max_pixels", self.max_pixels)
        self._named = {
            f"style:{s}": (f"{s} (shipped)", CHECKPOINT_DIR / f"{s}.ckpt")
            for s in shipped_styles()
        }
        self._named |= {f"ckpt:{n}": (f"{n} ({p})", Path(p)) for n, p in self.checkpoints.items()}
        self._jobs = threading.BoundedSemaphore(self.max_jobs)

    def options(self) -> dict[str, Any]:
        """What the page offers: ``models`` [{id, label}], ``orders``, ``samples``, ``svg``."""
        models = [{"id": k, "label": label} for k, (label, _) in self._named.items()]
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

    def checkpoint_path(self, model: str, ckpt: str) -> Path:
        """The checkpoint file of a request: the path box when filled, else the picked model
        (looked up among the offered names, never joined into a path).

        Raises:
            DemoError: nothing picked, an unknown model, or a path with ``--no-paths``.
        """
        if ckpt:
            if not self.allow_paths:
                raise DemoError("this demo was started without checkpoint paths (--no-paths)")
            return Path(ckpt)
        if model in self._named:
            return self._named[model][1]
        raise DemoError("pick one of the offered models or give the path of a checkpoint")

    def load(self, path: Path) -> LoadedModel:
        """The ST model of ``path``, loaded once (again when the file changes).

        Raises:
            DemoError: :data:`REFUSED_CHECKPOINT` whatever the reason (missing, unreadable,
                not an ST checkpoint), so that the page cannot tell which files exist.
        """
        try:
            path = path.expanduser().resolve()
            key, mtime = str(path), path.stat().st_mtime
            cached = self._models.get(key)
            if cached is None or cached.mtime != mtime:
                stylizer = Stylizer.from_checkpoint(path, device=self.device)
                cached = LoadedModel(stylizer, mtime)
                self._models[key] = cached
        except Exception as err:  # the reason goes to the log only
            logger.warning("checkpoint refused: %s", err)
            raise DemoError(REFUSED_CHECKPOINT) from None
        return cached

    def stylize(self, request: dict[str, Any]) -> dict[str, Any]:
        """Serve one ``POST /api/stylize`` body (see the module docstring).

        Raises:
            DemoError: a bad request (its message is for the page), or 503 when
                ``max_jobs`` requests are already in hand.
        """
        if not self._jobs.acquire(blocking=False):
            raise DemoError("the demo is busy; try again", HTTPStatus.SERVICE_UNAVAILABLE)
        try:
            return self._stylize(request)
        finally:
            self._jobs.release()

    def _stylize(self, request: dict[str, Any]) -> dict[str, Any]:
        settings = quilt_settings(request)
        path = self.checkpoint_path(text_field(request, "model"), text_field(request, "ckpt"))
        stylizer = self.load(path).stylizer
        settings.check_patch(stylizer.patch_size)
        with tempfile.TemporaryDirectory(prefix="sketchpatch-web-") as tmp:
            sketch = read_data_url(
                request.get("image"), Path(tmp), stylizer.channels, self.max_pixels
            )
            start = time.perf_counter()
            with self._lock:
                result = stylizer.stylize_ink(sketch, settings)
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
            "style": stylizer.meta.get("style", ""),
            "empty": result.empty,
        }
        return reply


def text_field(request: dict[str, Any], key: str) -> str:
    """A string field of a request, stripped ("" when absent or null).

    Raises:
        DemoError: the field is not a string.
    """
    value = request.get(key)
    if value is None:
        return ""
    if not isinstance(value, str):
        raise DemoError(f"{key} must be a string")
    return value.strip()


def quilt_settings(request: dict[str, Any]) -> QuiltSettings:
    """The settings of a request's :data:`WEB_OPTIONS` fields (absent, null or "": the
    default; see :func:`form_value`), recording the GIF's frames.

    Raises:
        DemoError: a value outside its limit, with the message of the command line's and
            the API's check (``seed=-1: must be an integer in [0, 4294967295]``).
    """
    given = {k: request[k] for k in WEB_OPTIONS if request.get(k) not in (None, "")}
    values = {k: form_value(v, LIMITS[k].rule) for k, v in given.items()}
    try:
        return QuiltSettings(**values, record_frames=True)
    except ConfigError as err:
        raise DemoError(str(err)) from None


def form_value(value: Any, rule: Rule) -> Any:
    """A field as the page sends it, as the value it stands for: a form's string of a number
    (``"3"``, ``"-0.5"``) as that number where ``rule`` wants one; anything else as it is."""
    if not isinstance(value, str) or rule.kind not in ("int", "float"):
        return value
    text = value.strip()
    if re.fullmatch(FORM_INTEGER, text):
        return int(text)
    if rule.kind == "float" and re.fullmatch(FORM_NUMBER, text):
        return float(text)
    return text


def read_data_url(
    url: Any, folder: Path, channels: int = 1, max_pixels: int = MAX_PIXELS
) -> np.ndarray:
    """Decode an uploaded image (``data:<type>;base64,...``) with the sketch reader (at most
    ``max_pixels`` pixels).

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
        return io.read_sketch(path, channels, max_pixels, svg_files=False)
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


def host_allowed(header: str, host: str, port: int) -> bool:
    """Whether a ``Host`` header names a server bound to ``host:port``: that address and port
    (a loopback address also as ``localhost``; port 80 also without the port), or, bound to
    every address, ``localhost`` or any IP address with the port (a rebinding page sends its
    own DNS name)."""
    value = header.strip().lower()
    loopback = {"127.0.0.1": ("127.0.0.1", "localhost"), "::1": ("[::1]", "localhost")}
    names = loopback.get(host, (f"[{host}]" if ":" in host else host.lower(),))
    if any(value in (f"{name}:{port}", name if port == 80 else None) for name in names):
        return True
    name, _, given = value.rpartition(":")
    if host not in WILDCARD_HOSTS or given != str(port):
        return False
    try:
        return name == "localhost" or bool(ipaddress.ip_address(name.strip("[]")))
    except ValueError:
        return False


def same_origin(headers: Any, host: str) -> bool:
    """Whether a request comes from a page of ``host``: its ``Origin``, else its ``Referer``."""
    site = f"http://{host.strip().lower()}"
    origin = headers.get("Origin")
    if origin is not None:
        return origin.strip().lower() == site
    return headers.get("Referer", "").strip().lower().startswith(site + "/")


class DemoServer(ThreadingHTTPServer):
    """The demo's HTTP server: knows the ``Host`` headers that name it, and serves at most
    ``max_connections`` connections at once (more are answered 503 and closed)."""

    daemon_threads = True

    def __init__(
        self,
        address: tuple[str, int],
        handler: type[BaseHTTPRequestHandler],
        max_connections: int = MAX_CONNECTIONS,
    ) -> None:
        self.address_family = socket.AF_INET6 if ":" in address[0] else socket.AF_INET
        self._slots = threading.BoundedSemaphore(max_connections)
        super().__init__(address, handler)

    def names_me(self, header: str) -> bool:
        """Whether a ``Host`` header names this server (:func:`host_allowed`)."""
        return host_allowed(header, self.server_address[0], self.server_port)

    def process_request(self, request: Any, client_address: Any) -> None:
        """Serve in a thread when a connection slot is free, else answer 503 and close."""
        if not self._slots.acquire(blocking=False):
            with contextlib.suppress(OSError):
                request.sendall(b"HTTP/1.0 503 Service Unavailable\r\nContent-Length: 0\r\n\r\n")
            self.shutdown_request(request)
            return
        try:
            super().process_request(request, client_address)
        except BaseException:
            self._slots.release()
            raise

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        """Serve one connection, then free its slot."""
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()


def make_handler(
    demo: Demo, socket_timeout: float = REQUEST_TIMEOUT
) -> type[BaseHTTPRequestHandler]:
    """The request handler class serving ``demo`` (``socket_timeout``: seconds per read)."""

    class Handler(BaseHTTPRequestHandler):
        server_version = "sketchpatch-web"
        timeout = socket_timeout
        server: DemoServer

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
            logger.info("%s %s", self.address_string(), format % args)

        def _send(self, status: int, body: bytes, media: str) -> None:
            self.send_response(status)
            self.send_header("Content-Type", media)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("X-Content-Type-Options", "nosniff")
            self.send_header("X-Frame-Options", "DENY")
            if status == HTTPStatus.SERVICE_UNAVAILABLE:
                self.send_header("Retry-After", "1")
            self.end_headers()
            self.wfile.write(body)

        def _json(self, status: int, obj: dict[str, Any]) -> None:
            self._send(status, json.dumps(obj).encode(), "application/json")

        def _check_origin(self) -> None:
            """Refuse (403) a request not naming this server, or a POST from another site."""
            hosts = self.headers.get_all("Host") or []
            if len(hosts) != 1 or not self.server.names_me(hosts[0]):
                raise DemoError("unexpected Host header", HTTPStatus.FORBIDDEN)
            if self.command == "POST" and not same_origin(self.headers, hosts[0]):
                raise DemoError("cross-origin request refused", HTTPStatus.FORBIDDEN)

        def _body(self) -> bytes:
            """The request body, bounded in size (413) and time (408).

            Raises:
                DemoError: no, several or a malformed ``Content-Length`` (411, 400), too
                    large (413), shorter than declared (400), or too slow (408).
            """
            if "Transfer-Encoding" in self.headers:
                raise DemoError("Transfer-Encoding is not supported; send Content-Length")
            lengths = self.headers.get_all("Content-Length") or []
            if not lengths:
                raise DemoError("Content-Length required", HTTPStatus.LENGTH_REQUIRED)
            if len(set(lengths)) != 1 or not re.fullmatch(r"[0-9]{1,15}", lengths[0].strip()):
                raise DemoError("malformed Content-Length")
            left = int(lengths[0])
            if left > MAX_UPLOAD_BYTES:
                raise DemoError("request too large", HTTPStatus.REQUEST_ENTITY_TOO_LARGE)
            chunks, deadline = [], time.monotonic() + BODY_SECONDS
            try:
                while left:
                    if time.monotonic() > deadline:
                        raise TimeoutError
                    chunk = self.rfile.read1(min(left, 1 << 16))
                    if not chunk:
                        raise DemoError("the request body is shorter than its Content-Length")
                    chunks.append(chunk)
                    left -= len(chunk)
            except TimeoutError:
                raise DemoError("request body too slow", HTTPStatus.REQUEST_TIMEOUT) from None
            return b"".join(chunks)

        def _serve(self, answer: Any) -> None:
            """Check the origin, send ``answer()``'s (status, body, media); errors as JSON."""
            try:
                self._check_origin()
                self._send(*answer())
            except DemoError as err:
                self.close_connection = True
                self._json(err.status, {"error": str(err)})
            except (BrokenPipeError, ConnectionResetError):
                self.close_connection = True  # the client went away
            except Exception:  # report, keep serving
                logger.exception("request failed")
                self._json(HTTPStatus.INTERNAL_SERVER_ERROR, {"error": "failed (see the log)"})

        def do_GET(self) -> None:  # noqa: N802
            self._serve(self._get)

        def do_POST(self) -> None:  # noqa: N802
            self._serve(self._post)

        def _get(self) -> tuple[int, bytes, str]:
            url = urlparse(self.path)
            if url.path in ("/", "/index.html"):
                return HTTPStatus.OK, PAGE.read_bytes(), "text/html; charset=utf-8"
            if url.path == "/api/options":
                return HTTPStatus.OK, json.dumps(demo.options()).encode(), "application/json"
            if url.path == "/api/sample":
                name = parse_qs(url.query).get("name", [""])[0]
                try:
                    return HTTPStatus.OK, sample_png(name), "image/png"
                except DemoError as err:
                    raise DemoError(str(err), HTTPStatus.NOT_FOUND) from None
            raise DemoError(f"no such page: {url.path}", HTTPStatus.NOT_FOUND)

        def _post(self) -> tuple[int, bytes, str]:
            if urlparse(self.path).path != "/api/stylize":
                raise DemoError("no such endpoint", HTTPStatus.NOT_FOUND)
            body = self._body()
            try:
                request = json.loads(body or b"{}")
            except (ValueError, RecursionError):  # JSONDecodeError, UnicodeDecodeError
                raise DemoError("the request is not valid JSON") from None
            if not isinstance(request, dict):
                raise DemoError("the request must be a JSON object")
            return HTTPStatus.OK, json.dumps(demo.stylize(request)).encode(), "application/json"

    return Handler


def make_server(
    demo: Demo,
    host: str = "127.0.0.1",
    port: int = DEFAULT_PORT,
    timeout: float = REQUEST_TIMEOUT,
    max_connections: int = MAX_CONNECTIONS,
) -> DemoServer:
    """An HTTP server for ``demo`` (port 0: a free port; ``server.server_port`` tells;
    ``timeout``: seconds a socket read or write may wait)."""
    return DemoServer((host, port), make_handler(demo, timeout), max_connections)
