"""Foxglove Studio in a real browser, for the tests that open utilitor's MCAP logs in it.

Foxglove Studio 1.48.0 is published on npm as ``@foxglove/studio-base`` (MPL-2.0) with its
production web bundle inside; only the small page that mounts it is missing, and
``tests/foxglove/`` holds that page. :func:`app` fetches the bundle and React 17 from the npm
registry once (about 37 MB, checked against the registry's sha512) into a cache,
``$UTILITOR_CACHE`` or ``~/.cache/utilitor``; :func:`serving` serves the app and a run folder
from one local address, with the HTTP range requests Foxglove's remote-file source reads an MCAP
by; :func:`opened` opens a run's ``run.mcap`` in it, in Chromium, with the run's own layout.
"""

from __future__ import annotations

import base64
import contextlib
import functools
import hashlib
import http.server
import io
import json
import os
import re
import shutil
import tarfile
import tempfile
import threading
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import ClassVar

HERE = Path(__file__).parent / "foxglove"
VERSION = "1.48.0"
#: npm package → (tarball, sha512 integrity from the registry, files to take from it).
PACKAGES = {
    "@foxglove/studio-base": (
        f"https://registry.npmjs.org/@foxglove/studio-base/-/studio-base-{VERSION}.tgz",
        "sha512-EY8cYoHUm6VyTSVZBdfn5EJK2bRwTfAjH92H5wgAEcnKyeCUyKkxjgwbqO2jKwRJGa+7VPaEHHF167BzFh+N4A==",
        "package/assets/",
    ),
    "react": (
        "https://registry.npmjs.org/react/-/react-17.0.2.tgz",
        "sha512-gnhPt75i/dq/z3/6q/0asP78D0u592D5L1pd7M8P+dck6Fu/jJeL6iVVK23fptSUZj8Vjf++7wXA8UNclGQcbA==",
        "package/umd/react.production.min.js",
    ),
    "react-dom": (
        "https://registry.npmjs.org/react-dom/-/react-dom-17.0.2.tgz",
        "sha512-s4h96KtLDUQlsENhMn1ar8t2bEa+q/YAtj8pPPdIjPDGBDIVNsrD9aXNWqspUe6AzKCIG0C1HZZLqLV7qpOBGA==",
        "package/umd/react-dom.production.min.js",
    ),
}
#: The layout id the page stores the run's layout under.
LAYOUT_ID = "utilitor-run"
#: Chromium's software WebGL, for Foxglove's 3D panel in a headless browser.
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"]


def app() -> Path:
    """The folder to serve: Foxglove Studio's bundle, React and the page that mounts them."""
    cache = Path(os.environ.get("UTILITOR_CACHE", Path.home() / ".cache" / "utilitor"))
    root = cache / f"foxglove-studio-{VERSION}"
    if not (root / "assets" / "index.js").exists():
        cache.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=cache))
        for url, integrity, take in PACKAGES.values():
            data = urllib.request.urlopen(url, timeout=300).read()
            digest = "sha512-" + base64.b64encode(hashlib.sha512(data).digest()).decode()
            assert digest == integrity, f"{url}: sha512 {digest}, the registry says {integrity}"
            with tarfile.open(fileobj=io.BytesIO(data)) as tar:
                for member in tar.getmembers():
                    if member.isfile() and member.name.startswith(take):
                        relative = member.name.removeprefix("package/").removeprefix("umd/")
                        (staging / relative).parent.mkdir(parents=True, exist_ok=True)
                        (staging / relative).write_bytes(tar.extractfile(member).read())
        shutil.rmtree(root, ignore_errors=True)
        staging.rename(root)
    for page in ("index.html", "main.js"):
        shutil.copy(HERE / page, root / page)
    return root


class _RangeHandler(http.server.SimpleHTTPRequestHandler):
    """Static files, answering ``Range: bytes=a-b`` with 206 and the part asked for."""

    extensions_map: ClassVar[dict[str, str]] = {
        **http.server.SimpleHTTPRequestHandler.extensions_map,
        ".js": "text/javascript",
        ".wasm": "application/wasm",
    }

    def end_headers(self) -> None:
        self.send_header("Accept-Ranges", "bytes")
        super().end_headers()

    def send_head(self):
        path = self.translate_path(self.path)
        match = re.fullmatch(r"bytes=(\d*)-(\d*)", self.headers.get("Range", ""))
        if not match or not os.path.isfile(path):
            return super().send_head()
        size = os.path.getsize(path)
        first, last = match.groups()
        start = int(first) if first else size - int(last)
        end = min(int(last), size - 1) if first and last else size - 1
        f = open(path, "rb")  # noqa: SIM115 (closed by the base class after copyfile)
        f.seek(start)
        self._left = end - start + 1
        self.send_response(206)
        self.send_header("Content-Type", self.guess_type(path))
        self.send_header("Content-Range", f"bytes {start}-{end}/{size}")
        self.send_header("Content-Length", str(self._left))
        self.end_headers()
        return f

    def copyfile(self, source, outputfile) -> None:
        left = getattr(self, "_left", None)
        if left is None:
            return super().copyfile(source, outputfile)
        while left > 0 and (chunk := source.read(min(left, 1 << 16))):
            outputfile.write(chunk)
            left -= len(chunk)
        self._left = None

    def log_message(self, *args) -> None:
        pass


@contextlib.contextmanager
def serving(run: Path) -> Iterator[str]:
    """Serves the app at ``URL/`` and the run folder at ``URL/run/``; yields URL."""
    with tempfile.TemporaryDirectory() as site:
        for entry in app().iterdir():
            (Path(site) / entry.name).symlink_to(entry)
        (Path(site) / "run").symlink_to(run.resolve())
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_RangeHandler, directory=site))
        threading.Thread(target=server.serve_forever, daemon=True).start()
        try:
            yield f"http://127.0.0.1:{server.server_address[1]}"
        finally:
            server.shutdown()
            server.server_close()


@contextlib.contextmanager
def opened(run: Path, chromium: str) -> Iterator[tuple[object, list[str]]]:
    """Opens ``run/run.mcap`` in the app, in ``chromium``, with the run's ``run.layout.json``, and
    waits until the data source lists its topics; yields the Playwright page and every console
    message as ``"TYPE: TEXT"`` (uncaught exceptions as ``"pageerror: …"``)."""
    from playwright.sync_api import sync_playwright

    layout = json.loads((run / "run.layout.json").read_text())
    seed = {"id": LAYOUT_ID, "name": "utilitor run", "data": layout}
    with serving(run) as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        console: list[str] = []
        page.on("console", lambda m: console.append(f"{m.type}: {m.text}"))
        page.on("pageerror", lambda e: console.append(f"pageerror: {e}"))
        page.add_init_script(f"window.seedLayout = {json.dumps(seed)};")
        page.goto(f"{url}/?ds=remote-file&ds.url={url}/run/run.mcap&layoutId={LAYOUT_ID}")
        page.wait_for_function("document.body.innerText.includes('/tf_static')", timeout=120_000)
        try:
            yield page, console
        finally:
            browser.close()


def seek(page, at: float, duration: float) -> None:
    """Moves the playhead to ``at`` s of a file of ``duration`` s: a click on the playback bar."""
    x, y, width, height = page.evaluate("""() => {
        const marker = [...document.querySelectorAll('div[style*="left:"]')].find(e => /marker/.test(e.className));
        const r = marker.parentElement.getBoundingClientRect();
        return [r.x, r.y, r.width, r.height]; }""")
    page.mouse.click(x + at / duration * width, y + height / 2)
    page.mouse.move(x, y - 300)  # off the bar, so that its tooltip goes


def topics(page) -> dict[str, tuple[str, int]]:
    """The data source's topic list as the app shows it: topic → (schema, message count)."""
    lines = [line.strip() for line in page.inner_text("body").splitlines() if line.strip()]
    found = {}
    for k, line in enumerate(lines):
        if line.startswith("/") and k + 2 < len(lines) and re.fullmatch(r"[\d,]+", lines[k + 2]):
            found[line] = (lines[k + 1], int(lines[k + 2].replace(",", "")))
    return found
