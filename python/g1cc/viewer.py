"""Viewing layer: the interactive viewer. `write_html` makes one self-contained page (three.js,
vendored from npm in `viewer_assets/`, and the surface data inlined: works offline); `serve`
serves the page on 127.0.0.1 at a free port and opens a browser when there is one. The page
reads the flat binary layout the core writes (`export/viewer_data.rs`)."""

from __future__ import annotations

import base64
import functools
import http.server
import json
import os
import shutil
import tempfile
import threading
import webbrowser
from importlib import resources
from pathlib import Path

from g1cc.errors import MeshError
from g1cc.files import write_text_atomically

ASSETS = ("three.module.min.js", "OrbitControls.js", "viewer.js")


def _asset(name: str) -> str:
    return (resources.files("g1cc") / "viewer_assets" / name).read_text(encoding="utf-8")


def _data_url(text: str) -> str:
    return "data:text/javascript;base64," + base64.b64encode(text.encode("utf-8")).decode("ascii")


def _page(import_map: dict, data_script: str, viewer_script: str) -> str:
    page = _asset("index.html")
    page = page.replace("<!--IMPORTMAP-->", f'<script type="importmap">{json.dumps({"imports": import_map})}</script>')
    return page.replace("<!--DATA-->", data_script).replace("<!--VIEWER-->", viewer_script)


def _viewer_bytes(surface, samples: int, target) -> bytes:
    """The viewer's data (float32: see export/viewer_data.rs); an error names `target`."""
    try:
        return surface._core.viewer_bytes(samples)
    except MeshError as error:
        raise type(error)(f"{os.fspath(target)}: {error}") from None


def page_html(surface, samples: int = 8, target="the viewer page") -> str:
    """One self-contained HTML page showing `surface`: three.js and the data inlined, so it works
    offline and from a file; an error (numbers single precision cannot hold) names `target`."""
    data = base64.b64encode(_viewer_bytes(surface, samples, target)).decode("ascii")
    return _page({"three": _data_url(_asset("three.module.min.js")),
                  "three/addons/controls/OrbitControls.js": _data_url(_asset("OrbitControls.js"))},
                 f"<script>window.G1CC_DATA = \"{data}\";</script>",
                 f'<script type="module">{_asset("viewer.js")}</script>')


def iframe_html(surface, samples: int = 4, height: int = 480) -> str:
    """The page of `page_html` as an `<iframe srcdoc>` to put inside another page (a notebook
    cell, the report): sandboxed to scripts, and carrying everything it needs."""
    import html

    page = page_html(surface, samples, "the embedded view")
    return (f'<iframe srcdoc="{html.escape(page, quote=True)}" sandbox="allow-scripts" '
            f'style="width:100%;height:{height}px;border:0" title="g1cc viewer"></iframe>')


def write_html(surface, path: str | os.PathLike, samples: int = 8) -> None:
    """Writes one self-contained HTML page showing `surface` (atomically); nothing is written
    when the surface has numbers the page's single-precision data cannot hold."""
    write_text_atomically(path, page_html(surface, samples, path))


def prepare_site(surface, folder: Path, samples: int = 8) -> Path:
    """Writes the served page, its scripts and `surface.bin` into `folder`; returns index.html."""
    for name in ASSETS:
        (folder / name).write_text(_asset(name), encoding="utf-8")
    (folder / "surface.bin").write_bytes(_viewer_bytes(surface, samples, folder / "surface.bin"))
    page = _page({"three": "./three.module.min.js", "three/addons/controls/OrbitControls.js": "./OrbitControls.js"},
                 "", '<script type="module" src="viewer.js"></script>')
    index = folder / "index.html"
    index.write_text(page, encoding="utf-8")
    return index


def serve(surface, samples: int = 8, open_browser: bool = True, announce=print) -> None:
    """Serves the viewer on 127.0.0.1 (a free port) until interrupted."""
    folder = Path(tempfile.mkdtemp(prefix="g1cc-view-"))
    try:
        prepare_site(surface, folder, samples)
        handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
        handler.log_message = lambda *args: None
        with http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler) as server:
            url = f"http://127.0.0.1:{server.server_address[1]}/"
            announce(f"g1cc viewer at {url} (Ctrl-C to stop)")
            if open_browser:
                threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
            server.serve_forever()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
