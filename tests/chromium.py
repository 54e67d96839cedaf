"""Load a page in headless Chromium and report what happened (for the browser tests).

Speaks the DevTools protocol over ``--remote-debugging-pipe`` (file
descriptors 3 and 4 of the browser, JSON messages ended by NUL bytes), with
the standard library only.  :func:`load` opens a page, waits for its load
event, and returns every request the page made, every console message,
log entry and uncaught exception, the value of a JavaScript expression
evaluated in the page, and a PNG screenshot of the whole page.

The browser is ``$SYNTH_CHROMIUM`` or the first of chromium,
chromium-browser, google-chrome on the PATH (:func:`browser`); the tests
that need it are marked ``needs("chromium")`` and skipped without it, or
failed under ``SYNTH_REQUIRE_TOOLS=1``, as ``.ci/run`` sets (tests/conftest.py).
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--hide-scrollbars", "--mute-audio",
         "--remote-debugging-pipe")
NAMES = ("chromium", "chromium-browser", "google-chrome")


def browser() -> str | None:
    """The Chromium executable, or None."""
    given = os.environ.get("SYNTH_CHROMIUM")
    if given:
        return given if os.access(given, os.X_OK) else None
    for name in NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class Loaded:
    """What happened while a page loaded (see :func:`load`)."""

    requests: list = field(default_factory=list)      # URLs the page asked for
    failed: list = field(default_factory=list)        # (URL, error text)
    console: list = field(default_factory=list)       # (type, text)
    log: list = field(default_factory=list)           # (level, source, text)
    exceptions: list = field(default_factory=list)    # text of uncaught exceptions
    value: object = None                              # the evaluated expression
    screenshot: bytes = b""                           # PNG of the whole page


class _Pipe:
    def __init__(self, proc, write_fd: int, read_fd: int, deadline: float):
        self.proc, self.w, self.r, self.deadline = proc, write_fd, read_fd, deadline
        self.buffer = b""
        self.next_id = 0
        self.events: list = []

    def send(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send a command and return its result (events seen meanwhile are kept)."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode("utf-8") + b"\0")
        while True:
            reply = self._receive()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, session: str) -> dict:
        for i, e in enumerate(self.events):
            if e.get("method") == method and e.get("sessionId") == session:
                return e
        while True:
            e = self._receive()
            self.events.append(e)
            if e.get("method") == method and e.get("sessionId") == session:
                return e

    def _receive(self) -> dict:
        while b"\0" not in self.buffer:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("Chromium did not answer in time")
            ready, _, _ = select.select([self.r], [], [], left)
            if ready:
                chunk = os.read(self.r, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium closed the pipe (exit {self.proc.poll()})")
                self.buffer += chunk
        raw, _, self.buffer = self.buffer.partition(b"\0")
        return json.loads(raw)


def load(url: str, expression: str = "null", *, width: int = 1200, height: int = 900,
         timeout: float = 90.0) -> Loaded:
    """Load ``url`` in a fresh headless Chromium and record what happened.

    Raises RuntimeError when there is no browser, TimeoutError when it does
    not answer within ``timeout`` seconds.
    """
    exe = browser()
    if exe is None:
        raise RuntimeError("no Chromium found")
    to_browser_r, to_browser_w = os.pipe()
    from_browser_r, from_browser_w = os.pipe()

    def wire():     # in the child: the browser reads fd 3 and writes fd 4
        a, b = os.dup(to_browser_r), os.dup(from_browser_w)
        os.dup2(a, 3)
        os.dup2(b, 4)

    with tempfile.TemporaryDirectory(prefix="synth-chromium-") as profile:
        proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}",
             "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            preexec_fn=wire, close_fds=False)   # fds 3 and 4 are the only inheritable ones
        os.close(to_browser_r)
        os.close(from_browser_w)
        pipe = _Pipe(proc, to_browser_w, from_browser_r, time.monotonic() + timeout)
        try:
            return _drive(pipe, url, expression, width, height)
        finally:
            try:
                pipe.send("Browser.close")
            except (OSError, RuntimeError, TimeoutError):
                pass
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            proc.stderr.close()
            os.close(to_browser_w)
            os.close(from_browser_r)


def _drive(pipe: _Pipe, url: str, expression: str, width: int, height: int) -> Loaded:
    target = pipe.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
        "sessionId"]
    for domain in ("Page", "Runtime", "Log", "Network"):
        pipe.send(f"{domain}.enable", session=session)
    pipe.send("Emulation.setDeviceMetricsOverride",
              {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
              session=session)
    pipe.events.clear()
    pipe.send("Page.navigate", {"url": url}, session=session)
    pipe.wait_for("Page.loadEventFired", session)
    value = pipe.send("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                      session=session).get("result", {}).get("value")
    size = pipe.send("Page.getLayoutMetrics", session=session)["cssContentSize"]
    shot = pipe.send("Page.captureScreenshot",
                     {"format": "png", "captureBeyondViewport": True,
                      "clip": {"x": 0, "y": 0, "width": size["width"],
                               "height": size["height"], "scale": 1}},
                     session=session)["data"]
    out = Loaded(value=value, screenshot=base64.b64decode(shot))
    urls = {}
    for e in pipe.events:
        if e.get("sessionId") != session:
            continue
        p = e.get("params", {})
        m = e.get("method")
        if m == "Network.requestWillBeSent":
            urls[p["requestId"]] = p["request"]["url"]
            out.requests.append(p["request"]["url"])
        elif m == "Network.loadingFailed":
            out.failed.append((urls.get(p["requestId"]), p.get("errorText")))
        elif m == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
            out.console.append((p["type"], text))
        elif m == "Log.entryAdded":
            entry = p["entry"]
            out.log.append((entry["level"], entry.get("source"), entry.get("text")))
        elif m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            out.exceptions.append(d.get("exception", {}).get("description") or d.get("text"))
    return out
