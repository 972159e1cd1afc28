"""The built site seen in a real browser: headless Chromium (the system package) loads the index page and one
environment page over HTTP, and takes a screenshot of each. Each page must have rendered: its title is in the
document, every image on it has loaded (``complete`` with a natural width), and the screenshot is not blank.

Run after the build, as .ci/run does::

    python -m sphinx -W -b html docs docs/_build/html && python -m pytest docs/tests

It drives Chromium through the DevTools protocol (a websocket; tornado's client, which the ``docs`` extra brings
with ipykernel). A missing browser or a missing build fails, naming what to install or run.
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time
import urllib.request
from base64 import b64decode
from pathlib import Path

import numpy as np
import pytest

SITE = Path(__file__).resolve().parent.parent / "_build" / "html"
SHOTS = SITE.parent / "screenshots"
#: the pages checked: path in the site -> the title that page must show
PAGES = {"index.html": "wind_grid_envs", "environments/TwoArea-v1.html": "TwoArea-v1"}


def _browser() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if path := shutil.which(name):
            return path
    raise RuntimeError("no Chromium on PATH: install the system package (Debian: apt-get install chromium)")


@pytest.fixture(scope="module")
def server():
    if not (SITE / "index.html").is_file():
        raise RuntimeError(f"no built site in {SITE}: run python -m sphinx -W -b html docs docs/_build/html first")
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(SITE))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()


@pytest.fixture(scope="module")
def chromium():
    profile = tempfile.mkdtemp(prefix="wind_grid_chromium_")
    proc = subprocess.Popen([_browser(), "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                             "--remote-debugging-port=0", f"--user-data-dir={profile}", "--window-size=1280,1600",
                             "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    port_file = Path(profile) / "DevToolsActivePort"
    for _ in range(300):
        if port_file.is_file() and port_file.read_text().strip():
            break
        time.sleep(0.1)
    else:
        proc.kill()
        raise RuntimeError("Chromium did not open its DevTools port")
    yield int(port_file.read_text().split()[0])
    proc.kill()
    proc.wait()
    shutil.rmtree(profile, ignore_errors=True)


class Page:
    """One browser tab, driven by DevTools protocol commands over its websocket."""

    def __init__(self, port: int):
        from tornado.ioloop import IOLoop

        req = urllib.request.Request(f"http://127.0.0.1:{port}/json/new?about:blank", method="PUT")
        self.target = json.loads(urllib.request.urlopen(req, timeout=30).read())
        self.loop = IOLoop()
        self.ws = self.loop.run_sync(self._connect)
        self.n = 0

    async def _connect(self):
        from tornado.websocket import websocket_connect

        return await websocket_connect(self.target["webSocketDebuggerUrl"], max_message_size=256 * 2**20)

    def call(self, method: str, **params) -> dict:
        self.n += 1
        msg_id = self.n

        async def go():
            await self.ws.write_message(json.dumps({"id": msg_id, "method": method, "params": params}))
            while True:
                msg = json.loads(await self.ws.read_message())
                if msg.get("id") == msg_id:
                    if "error" in msg:
                        raise RuntimeError(f"{method}: {msg['error']}")
                    return msg["result"]

        return self.loop.run_sync(go, timeout=120)

    def evaluate(self, expression: str):
        return self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)[
            "result"
        ].get("value")

    def close(self):
        self.ws.close()
        self.loop.close()


@pytest.mark.parametrize("path, title", PAGES.items())
def test_the_page_renders_in_headless_chromium_with_its_title_and_images(server, chromium, path, title):
    page = Page(chromium)
    try:
        page.call("Page.enable")
        page.call("Page.navigate", url=f"{server}/{path}")
        deadline = time.time() + 60
        while page.evaluate("document.readyState") != "complete" and time.time() < deadline:
            time.sleep(0.2)
        images = page.evaluate(
            "Promise.all(Array.from(document.images).map(i => i.complete ? i : new Promise(r => "
            "{i.onload = i.onerror = r;}))).then(() => Array.from(document.images).map(i => "
            "[i.getAttribute('src'), i.complete && i.naturalWidth > 0]))"
        )
        heading = page.evaluate("(document.querySelector('h1') || {}).textContent || ''")
        doc_title = page.evaluate("document.title")
        shot = page.call("Page.captureScreenshot", format="png")["data"]
    finally:
        page.close()
    assert title in doc_title and title in heading, (doc_title, heading)
    assert images, f"{path} shows no image"
    broken = [src for src, ok in images if not ok]
    assert not broken, f"images that did not load on {path}: {broken}"
    SHOTS.mkdir(parents=True, exist_ok=True)
    png = SHOTS / (path.replace("/", "_").replace(".html", ".png"))
    png.write_bytes(b64decode(shot))
    import matplotlib.image

    pixels = matplotlib.image.imread(png)[..., :3]
    assert pixels.shape[0] > 500 and pixels.shape[1] > 500, pixels.shape
    assert float(np.std(pixels)) > 0.05, "the screenshot is blank"  # a rendered page has text, images, a sidebar
    assert os.path.getsize(png) > 20_000
