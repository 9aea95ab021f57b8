"""Headless Chromium (Debian's package) driven over the DevTools protocol, for
tests that look at a page the way a person would."""

from __future__ import annotations

import base64
import contextlib
import itertools
import json
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

import httpx
from websockets.sync.client import ClientConnection, connect

from heedful.shared.bus import free_port


def chromium_path() -> str | None:
    """Debian's chromium, if installed (``./run setup`` installs it as root)."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


class Browser:
    """One headless Chromium with one page, closed on exit."""

    def __init__(self, profile: Path, *, width: int = 1280, height: int = 900) -> None:
        chromium = chromium_path()
        if chromium is None:
            raise FileNotFoundError("chromium")
        port = free_port()
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-extensions",
             f"--user-data-dir={profile}", f"--remote-debugging-port={port}", "--remote-allow-origins=*",
             f"--window-size={width},{height}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        self._ids = itertools.count(1)
        deadline = time.monotonic() + 60
        page: dict[str, Any] | None = None
        while page is None:
            if time.monotonic() > deadline or self.proc.poll() is not None:
                self.close()
                raise TimeoutError("chromium did not open its DevTools port in 60 s")
            try:
                page = next((t for t in httpx.get(f"http://127.0.0.1:{port}/json/list", timeout=2).json() if t["type"] == "page"), None)
            except httpx.HTTPError:
                pass
            if page is None:
                time.sleep(0.2)
        self._closing = contextlib.ExitStack()
        self.ws: ClientConnection = self._closing.enter_context(connect(page["webSocketDebuggerUrl"], max_size=50_000_000, open_timeout=30))
        self.call("Page.enable")
        self.call("Runtime.enable")

    def call(self, method: str, timeout: float = 30.0, **params: Any) -> dict[str, Any]:
        """Send one DevTools command and return its result (events in between are skipped)."""
        call_id = next(self._ids)
        self.ws.send(json.dumps({"id": call_id, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            reply = json.loads(self.ws.recv(timeout=max(0.1, deadline - time.monotonic())))
            if reply.get("id") == call_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def open(self, url: str) -> None:
        """Load a page and wait until its document is complete."""
        self.call("Page.navigate", url=url)
        deadline = time.monotonic() + 30
        while self.js("document.readyState") != "complete":
            if time.monotonic() > deadline:
                raise TimeoutError(f"{url} did not finish loading in 30 s")
            time.sleep(0.05)

    def js(self, expression: str) -> Any:
        """Evaluate a JavaScript expression in the page; its value (promises awaited)."""
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            raise RuntimeError(f"{expression}: {details.get('text')} {details.get('exception', {}).get('description', '')}")
        return result["result"].get("value")

    def screenshot(self, path: Path) -> Path:
        """A PNG of the whole page."""
        size = self.js("[document.documentElement.scrollWidth, document.documentElement.scrollHeight]")
        data = self.call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                         clip={"x": 0, "y": 0, "width": size[0], "height": size[1], "scale": 1})["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        """Close the page's socket and end the browser."""
        closing = getattr(self, "_closing", None)
        if closing is not None:
            closing.close()
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
