"""Headless Chromium driven over the DevTools protocol: enough to load a page, run JavaScript and
take a screenshot, for end-to-end tests of what a browser really shows (the Rerun web viewer,
``reports/index.html``).

>>> with open_page("http://127.0.0.1:8000/") as page:          # doctest: +SKIP
...     page.wait_for("document.readyState === 'complete'")
...     page.screenshot("shot.png")

Every wait is bounded; the browser runs in a process group and a profile directory of its own, both
removed on exit, whatever happens inside the ``with`` block.
"""

from __future__ import annotations

import base64
import itertools
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import websocket

#: Debian's package (``apt-get install chromium``); CI installs it in ``.ci/run``.
CHROMIUM = "/usr/bin/chromium"

FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--no-default-browser-check", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--disable-extensions", "--disable-dev-shm-usage", "--mute-audio",
    # software WebGL (SwiftShader), so that canvas apps such as the Rerun viewer draw without a GPU
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]


#: What DevTools answers a command that was sent while the page navigated away.
NAVIGATED = "Inspected target navigated or closed"


class BrowserError(RuntimeError):
    """Chromium did not start, a DevTools command failed, or a wait ran out."""


def chromium() -> str | None:
    """Path of the Chromium executable, or None if it is not installed."""
    return CHROMIUM if os.access(CHROMIUM, os.X_OK) else shutil.which("chromium")


class Page:
    """One browser tab over a DevTools websocket. Use :func:`open_page` to make one."""

    def __init__(self, ws_url: str, timeout: float):
        self.timeout = timeout
        self._ws = websocket.create_connection(ws_url, timeout=timeout, suppress_origin=True)
        self._ids = itertools.count(1)

    def send(self, method: str, timeout: float | None = None, **params) -> dict:
        """Send a DevTools command and return its result; events that arrive meanwhile are dropped."""
        message_id = next(self._ids)
        self._ws.send(json.dumps({"id": message_id, "method": method, "params": params}))
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            self._ws.settimeout(max(0.1, deadline - time.monotonic()))
            try:
                reply = json.loads(self._ws.recv())
            except websocket.WebSocketTimeoutException:
                raise BrowserError(f"{method}: no answer within {self.timeout} s") from None
            if reply.get("id") == message_id:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def navigate(self, url: str) -> None:
        self.send("Page.navigate", url=url)

    def evaluate(self, expression: str, await_promise: bool = False):
        """The value of a JavaScript expression in the page (JSON-serialisable values only)."""
        result = self.send("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=await_promise)
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression!r} raised: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 30.0, interval: float = 0.25):
        """Poll a JavaScript expression until it is truthy; return its value, or raise after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                value = self.evaluate(expression)
            except BrowserError as error:
                # a poll that meets a navigation (a clicked link loading its page) is asked again on
                # the new page; any other failure is the test's
                if NAVIGATED not in str(error):
                    raise
                value = None
            if value:
                return value
            if time.monotonic() > deadline:
                raise BrowserError(f"{expression!r} still false after {timeout} s")
            time.sleep(interval)

    def screenshot(self, path) -> Path:
        """Write a PNG of the viewport to ``path``."""
        data = self.send("Page.captureScreenshot", format="png")["data"]
        path = Path(path)
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        try:
            self._ws.close()
        except Exception:  # noqa: BLE001  (closing a socket the browser already dropped)
            pass


def _read_port(profile: Path, process: subprocess.Popen, timeout: float) -> int:
    """Chromium writes its DevTools port to ``DevToolsActivePort`` in the profile once it listens."""
    marker = profile / "DevToolsActivePort"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise BrowserError(f"chromium exited with status {process.returncode} before listening")
        try:
            return int(marker.read_text().splitlines()[0])
        except (FileNotFoundError, IndexError, ValueError):
            time.sleep(0.1)
    raise BrowserError(f"chromium did not open its DevTools port within {timeout} s")


def _page_target(port: int, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=timeout) as reply:
            targets = json.load(reply)
        pages = [t for t in targets if t.get("type") == "page"]
        if pages:
            return pages[0]["webSocketDebuggerUrl"]
        time.sleep(0.1)
    raise BrowserError("chromium has no page target")


def stop_group(process: subprocess.Popen, grace: float = 5.0) -> None:
    """End a process started with ``start_new_session`` (Chromium, a server) and its helpers: the process
    group it leads, TERM then KILL, ``grace`` s for each."""
    if process.poll() is None:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(process.pid, sig)
            except ProcessLookupError:
                break
            try:
                process.wait(timeout=grace)
                break
            except subprocess.TimeoutExpired:
                continue
    try:  # helpers left in the group after the main process exited
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


@contextmanager
def open_page(url: str, *, width: int = 1600, height: int = 1000, timeout: float = 30.0, log=None,
              offline: bool = False):
    """Start headless Chromium on ``url`` and yield its :class:`Page`; stop it on exit.

    Parameters
    ----------
    url : str
    width, height : int
        Viewport, CSS pixels.
    timeout : float
        Bound, s, on starting the browser and on each DevTools command.
    log : path, optional
        Where Chromium's own output goes (default: discarded).
    offline : bool
        Make every host but this one (127.0.0.1, localhost) unreachable (names do not resolve), as on a machine without a network.
    """
    executable = chromium()
    if executable is None:
        raise BrowserError(f"chromium is not installed ({CHROMIUM}); apt-get install -y chromium")
    profile = Path(tempfile.mkdtemp(prefix="chromium-profile-"))
    output = open(log, "wb") if log is not None else subprocess.DEVNULL
    rules = ["--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost"] if offline else []
    command = [executable, *FLAGS, *rules, f"--user-data-dir={profile}", "--remote-debugging-port=0",
               f"--window-size={width},{height}", "about:blank"]
    process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=output, stderr=subprocess.STDOUT,
                               start_new_session=True)
    page = None
    try:
        port = _read_port(profile, process, timeout)
        page = Page(_page_target(port, timeout), timeout)
        page.send("Page.enable")
        page.send("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                  mobile=False)
        page.navigate(url)
        yield page
    finally:
        if page is not None:
            page.close()
        stop_group(process)
        if output is not subprocess.DEVNULL:
            output.close()
        shutil.rmtree(profile, ignore_errors=True)


def keep_artifact(path: Path, tmp_path: Path, name: str) -> None:
    """Copy a screenshot to ``$BIPED_TEST_ARTIFACTS`` (if set) for a person to look at."""
    kept = Path(os.environ.get("BIPED_TEST_ARTIFACTS", tmp_path))
    if kept != tmp_path:
        kept.mkdir(parents=True, exist_ok=True)
        (kept / name).write_bytes(Path(path).read_bytes())
