"""Debian's headless Chromium driven through the DevTools protocol on a pipe (no socket, no new dependency).

``Chromium`` starts one browser with a fresh profile folder and talks the Chrome DevTools Protocol
(CDP) over ``--remote-debugging-pipe``: JSON messages separated by NUL bytes on file descriptors 3
(commands) and 4 (replies and events).  No port is opened and nothing leaves the machine (the flags
below switch off every background request).  ``Page`` is one tab at one viewport size.

Run as a script it writes the first screen of a page as a PNG, the command that regenerates the
README's picture (``docs/demo-report.png``)::

    minirotor demo --quiet --report /tmp/demo-report
    python tests/browser/chromium.py /tmp/demo-report/index.html docs/demo-report.png
"""

from __future__ import annotations

import base64
import contextlib
import fcntl
import json
import os
import select
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

INSTALL = "apt-get update && apt-get install -y chromium"
"""How to get the browser these tests use (Debian's package; as root)."""

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--disable-default-apps", "--mute-audio", "--hide-scrollbars")
"""Headless, no GPU, no network of its own (no QUIC, no background, component or sync requests)."""

TIMEOUT_S = 60.0
"""Longest wait for one reply or event: a page of ~30 embedded PNGs loads in well under a second."""


def executable() -> str | None:
    """The Chromium on PATH (Debian: ``chromium``), or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _high(fds: tuple[int, int]) -> tuple[int, int]:
    """The two descriptors moved to numbers ≥ 10, so that putting them on 3 and 4 clobbers neither."""
    out = tuple(fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10) for fd in fds)
    for fd in fds:
        os.close(fd)
    return out[0], out[1]


class BrowserError(RuntimeError):
    """The browser died, timed out or answered a command with an error."""


class Chromium:
    """One headless browser process and its DevTools pipe; use as a context manager."""

    def __init__(self, path: str | None = None) -> None:
        exe = path or executable()
        if exe is None:
            raise BrowserError(f"no chromium on PATH; install it with: {INSTALL}")
        self._profile = tempfile.mkdtemp(prefix="minirotor-chromium-")
        to_child, self._out = _high(os.pipe())  # we write commands; the browser reads them on fd 3
        self._in, from_child = _high(os.pipe())  # the browser writes replies on fd 4; we read them
        command = " ".join(shlex.quote(a) for a in (exe, *FLAGS, f"--user-data-dir={self._profile}",
                                                     "--remote-debugging-pipe", "about:blank"))
        self._log = open(Path(self._profile).with_suffix(".log"), "wb")  # noqa: SIM115 (closed in close())
        # bash (whose redirections take any descriptor number, unlike dash) puts the two pipe ends on
        # fds 3 and 4, where Chromium expects them, then becomes it
        self._proc = subprocess.Popen(
            ["/bin/bash", "-c", f"exec {command} 3<&{to_child} 4>&{from_child} {to_child}<&- {from_child}>&-"],
            pass_fds=(to_child, from_child), stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log)
        os.close(to_child)
        os.close(from_child)
        self._buffer = b""
        self._next_id = 0
        self._events: list[dict[str, Any]] = []

    # ---- protocol ---------------------------------------------------------------------------------
    def send(self, method: str, params: dict[str, Any] | None = None, *, session: str | None = None) -> Any:
        """Send one command and return its ``result`` (events that arrive meanwhile are kept)."""
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        while data:
            data = data[os.write(self._out, data):]
        while True:
            reply = self._read()
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._events.append(reply)

    def wait_for(self, method: str, *, session: str | None = None) -> dict[str, Any]:
        """The first event ``method`` (of ``session``), waiting for it when it has not come yet."""
        while True:
            for k, event in enumerate(self._events):
                if event.get("method") == method and event.get("sessionId") == session:
                    return self._events.pop(k)
            self._events.append(self._read())

    def _read(self) -> dict[str, Any]:
        deadline = time.monotonic() + TIMEOUT_S
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            ready, _, _ = select.select([self._in], [], [], max(left, 0.0))
            if not ready:
                raise BrowserError(f"no reply from chromium in {TIMEOUT_S:g} s")
            chunk = os.read(self._in, 1 << 20)
            if not chunk:
                raise BrowserError(f"chromium exited (code {self._proc.poll()}); its log: {self._log.name}")
            self._buffer += chunk
        message, _, self._buffer = self._buffer.partition(b"\0")
        return json.loads(message)

    # ---- pages ------------------------------------------------------------------------------------
    @contextmanager
    def page(self, width: int, height: int, *, mobile: bool = False) -> Iterator[Page]:
        """A new tab with a ``width`` × ``height`` CSS-pixel viewport (``mobile``: a phone's, which
        honours the page's ``<meta name="viewport">``), closed afterwards."""
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        try:
            self.send("Page.enable", session=session)
            self.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height,
                                                             "deviceScaleFactor": 1, "mobile": mobile},
                      session=session)
            yield Page(self, session, width, height)
        finally:
            self.send("Target.closeTarget", {"targetId": target})

    def close(self) -> None:
        """End the browser (the process this object started) and remove its profile folder."""
        if self._proc.poll() is None:
            with contextlib.suppress(BrowserError):
                self.send("Browser.close")
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        for fd in (self._in, self._out):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._log.close()
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Page:
    """One tab: open a file, evaluate JavaScript, take a screenshot of the first screen."""

    def __init__(self, browser: Chromium, session: str, width: int, height: int) -> None:
        self.browser, self.session, self.width, self.height = browser, session, width, height

    def open(self, path: str | Path) -> None:
        """Load a local file and wait for its load event and for every image to be decoded."""
        url = Path(path).resolve().as_uri()
        result = self.browser.send("Page.navigate", {"url": url}, session=self.session)
        if result.get("errorText"):
            raise BrowserError(f"{url}: {result['errorText']}")
        self.browser.wait_for("Page.loadEventFired", session=self.session)
        self.evaluate("Promise.all([...document.images].map(i => i.decode().catch(() => null))).then(() => 0)")

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression (awaited when it is a promise), as JSON."""
        reply = self.browser.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                       "awaitPromise": True}, session=self.session)
        if "exceptionDetails" in reply:
            raise BrowserError(f"JavaScript failed: {reply['exceptionDetails']}")
        return reply["result"].get("value")

    def screenshot(self) -> bytes:
        """PNG of the first screen (the viewport scrolled to the top)."""
        self.evaluate("window.scrollTo(0, 0), 0")
        data = self.browser.send("Page.captureScreenshot", {"format": "png"}, session=self.session)["data"]
        return base64.b64decode(data)


def main(argv: list[str]) -> int:
    """``chromium.py PAGE.html OUT.png [WIDTH HEIGHT]``: the first screen of a page (default 1280 × 800)."""
    if len(argv) not in (2, 4):
        print(__doc__, file=sys.stderr)
        return 2
    width, height = (int(argv[2]), int(argv[3])) if len(argv) == 4 else (1280, 800)
    with Chromium() as browser, browser.page(width, height) as page:
        page.open(argv[0])
        Path(argv[1]).write_bytes(page.screenshot())
    print(f"wrote {argv[1]} ({width} x {height})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
