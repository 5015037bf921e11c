"""Drive the demo page in a real headless Chromium: load it, upload a sketch, stylize, and
save a screenshot (the browser test and the picture in docs/web.md).

Talks the DevTools protocol over Chromium's ``--remote-debugging-pipe`` (JSON messages ending
in a NUL byte on file descriptors 3 and 4), so it needs no driver, no websocket library and
no port: only the system's Chromium (Debian's ``chromium`` package, ``/usr/bin/chromium``).
The browser runs with a throwaway profile and every background network feature off.
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--no-first-run",
    "--no-default-browser-check",
    "--hide-scrollbars",
    "--mute-audio",
    "--remote-debugging-pipe",
    # no network: every request except those to this machine goes to a closed port
    "--proxy-server=http://127.0.0.1:9",
)


class BrowserError(RuntimeError):
    """The browser failed, or the page did not reach the expected state in time."""


def find_chromium() -> str | None:
    """Path of the system Chromium (``$CHROMIUM`` first), or None when there is none."""
    for candidate in (os.environ.get("CHROMIUM"), *CHROMIUM_CANDIDATES):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    return shutil.which("chromium")


class Chromium:
    """A headless Chromium with one page, driven over the DevTools pipe.

    Args:
        executable: the browser binary (default: :func:`find_chromium`).
        width, height: the page's viewport in CSS px (the screenshot's size).
    """

    def __init__(self, executable: str | None = None, width: int = 1280, height: int = 900):
        exe = executable or find_chromium()
        if exe is None:
            raise BrowserError("no Chromium found (apt-get install chromium)")
        self._profile = tempfile.mkdtemp(prefix="sketchpatch-chromium-")
        # the browser reads commands from fd 3 and writes replies to fd 4
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire_fds() -> None:
            # copy both above 4 first, so that neither is overwritten before it is moved
            r, w = (fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_browser_r, from_browser_w))
            os.dup2(r, 3)
            os.dup2(w, 4)

        args = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile}"]
        args += [f"--window-size={width},{height}", "about:blank"]
        self._proc = subprocess.Popen(
            args,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=wire_fds,  # runs before the child closes the fds not in pass_fds
            pass_fds=(3, 4),
        )
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._next_id = 0
        self._events: list[dict[str, Any]] = []
        try:
            target = self.call("Target.createTarget", url="about:blank")["targetId"]
            self._session = self.call("Target.attachToTarget", targetId=target, flatten=True)[
                "sessionId"
            ]
            self.page("Page.enable")
            self.page("Runtime.enable")
            self.page("Network.enable")
            self.page(
                "Emulation.setDeviceMetricsOverride",
                width=width,
                height=height,
                deviceScaleFactor=1,
                mobile=False,
            )
        except BaseException:
            self.close()
            raise

    # -- protocol ---------------------------------------------------------------------------
    def _read_message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise BrowserError("the browser did not answer in time")
            chunk = os.read(self._from_browser, 1 << 16)
            if not chunk:
                raise BrowserError(f"the browser exited (code {self._proc.poll()})")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def call(
        self, method: str, session: str | None = None, timeout: float = 30, **params: Any
    ) -> dict[str, Any]:
        """Send one DevTools command and wait for its result.

        Raises:
            BrowserError: the command failed, the browser died, or no answer in ``timeout`` s.
        """
        self._next_id += 1
        msg: dict[str, Any] = {"id": self._next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self._to_browser, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self._events.append(reply)

    def page(self, method: str, timeout: float = 30, **params: Any) -> dict[str, Any]:
        """A DevTools command to the page's session."""
        return self.call(method, session=self._session, timeout=timeout, **params)

    def requested_urls(self) -> list[str]:
        """Every URL the page requested so far (``Network.requestWillBeSent`` events)."""
        return [
            e["params"]["request"]["url"]
            for e in self._events
            if e.get("method") == "Network.requestWillBeSent"
        ]

    # -- page helpers -----------------------------------------------------------------------
    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (awaited if it is a promise)."""
        result = self.page(
            "Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True
        )
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression!r}: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 30, poll: float = 0.1) -> Any:
        """Poll a JavaScript expression until it is truthy; its value.

        Raises:
            BrowserError: still falsy after ``timeout`` seconds.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            time.sleep(poll)
        raise BrowserError(f"timed out after {timeout:.0f} s waiting for {expression!r}")

    def goto(self, url: str, timeout: float = 30) -> None:
        """Load ``url`` and wait until the document is complete."""
        self.page("Page.navigate", url=url)
        self.wait_for(
            f"location.href.startsWith({json.dumps(url)}) && document.readyState === 'complete'",
            timeout,
        )

    def set_files(self, selector: str, paths: list[str | Path]) -> None:
        """Choose ``paths`` in the file input ``selector`` (as a user picking files)."""
        root = self.page("DOM.getDocument")["root"]["nodeId"]
        node = self.page("DOM.querySelector", nodeId=root, selector=selector)["nodeId"]
        if not node:
            raise BrowserError(f"no element {selector!r}")
        files = [str(Path(p).resolve()) for p in paths]
        self.page("DOM.setFileInputFiles", nodeId=node, files=files)

    def draw(self, selector: str, points: list[tuple[float, float]]) -> None:
        """Drag the mouse through ``points`` (fractions of the element's box) on an element."""
        box = self.evaluate(
            f"(r => [r.left, r.top, r.width, r.height])("
            f"document.querySelector({json.dumps(selector)}).getBoundingClientRect())"
        )
        xy = [(box[0] + fx * box[2], box[1] + fy * box[3]) for fx, fy in points]
        mouse = {"button": "left", "clickCount": 1}
        self.page("Input.dispatchMouseEvent", type="mousePressed", x=xy[0][0], y=xy[0][1], **mouse)
        for x, y in xy[1:]:
            self.page("Input.dispatchMouseEvent", type="mouseMoved", x=x, y=y, buttons=1, **mouse)
        self.page(
            "Input.dispatchMouseEvent", type="mouseReleased", x=xy[-1][0], y=xy[-1][1], **mouse
        )

    def screenshot(self, path: str | Path) -> Path:
        """Save the whole page as a PNG (the viewport's width, the content's height)."""
        height = int(self.evaluate("document.documentElement.scrollHeight"))
        width = int(self.evaluate("document.documentElement.clientWidth"))
        shot = self.page(
            "Page.captureScreenshot",
            format="png",
            captureBeyondViewport=True,
            clip={"x": 0, "y": 0, "width": width, "height": height, "scale": 1},
        )
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(shot["data"]))
        return path

    def close(self) -> None:
        """Stop the browser and remove its profile."""
        with contextlib.suppress(BrowserError, OSError):
            self.call("Browser.close", timeout=5)
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        for fd in (self._to_browser, self._from_browser):
            with contextlib.suppress(OSError):
                os.close(fd)
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def stylize_in_browser(
    url: str,
    sketch: str | Path | None,
    screenshot: str | Path,
    strokes: list[list[tuple[float, float]]] | None = None,
    model: str | None = None,
    ckpt: str | Path | None = None,
    order: str = "bfs",
    stroke_adjust: str = "0",
    timeout: float = 45,
    settle: float = 0.0,
) -> dict[str, Any]:
    """Load the demo at ``url``, upload ``sketch`` and / or draw ``strokes``, stylize, wait
    for the result, screenshot.

    Args:
        url: the demo's address (``http://127.0.0.1:PORT/``).
        sketch: the sketch file to upload (None: draw on the blank canvas).
        screenshot: where to save the PNG screenshot.
        strokes: pen strokes drawn with the mouse on the canvas, each a list of points in
            fractions (0-1) of the canvas' width and height.
        model: the ``<select id=model>`` value to pick (None: the page's default).
        ckpt: a checkpoint path for the page's path box (None: leave it empty).
        order, stroke_adjust: the page's settings.
        timeout: seconds to wait for the result.
        settle: seconds to wait after the result before the screenshot (the GIF plays on).

    Returns:
        What the page shows: ``result`` (natural size of the stylized image), ``gif`` and
        ``order_png`` (whether they loaded), ``svg`` (the SVG download exists), ``status``,
        ``hosts`` (the hosts the page sent requests to; data and blob URLs have none).

    Raises:
        BrowserError: the page reported an error or no result came in time.
    """
    with Chromium() as browser:
        browser.goto(url)
        browser.wait_for("document.getElementById('order').options.length > 0")
        if sketch is not None:
            browser.set_files("#file", [sketch])
            # the upload is read by a FileReader and drawn on the canvas
            browser.wait_for("document.getElementById('status').textContent.startsWith('loaded')")
        for stroke in strokes or []:
            browser.draw("#pad", stroke)
        settings = {"order": order, "adjust": stroke_adjust, "ckpt": str(ckpt or "")}
        if model is not None:
            settings["model"] = model
        for element, value in settings.items():
            browser.evaluate(
                f"document.getElementById({json.dumps(element)}).value = {json.dumps(value)}"
            )
        browser.evaluate("document.getElementById('run').click()")
        state = browser.wait_for(
            "(s => ['done', 'error'].includes(s) && s)(document.body.dataset.state)", timeout
        )
        status = browser.evaluate("document.getElementById('status').textContent")
        if state == "error":
            raise BrowserError(f"the page reported: {status}")
        loaded = (
            "(i => i.complete && i.naturalWidth > 0 ? [i.naturalWidth, i.naturalHeight] : null)"
        )
        result = browser.wait_for(f"{loaded}(document.getElementById('result'))", 10)
        seen = {
            "result": result,
            "gif": bool(browser.evaluate(f"{loaded}(document.getElementById('gif'))")),
            "order_png": bool(browser.evaluate(f"{loaded}(document.getElementById('orderpic'))")),
            "svg": browser.evaluate("document.getElementById('dl-svg').href.startsWith('blob:')"),
            "status": status,
            "hosts": sorted({urlparse(u).hostname or "" for u in browser.requested_urls()} - {""}),
        }
        time.sleep(settle)
        browser.screenshot(screenshot)
    return seen
