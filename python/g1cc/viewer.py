"""Viewing layer: the interactive viewer, which evaluates the patches on the GPU (WebGL2).

The page carries the patches, not a tessellation (`export/viewer_data.rs`): the mesh vertices
and 4×4 grids of the B-spline patches, the Bézier nets of the others, the EV markers. Its
vertex shader evaluates positions, normals and curvatures over an instanced (u, v) grid per
patch, whose density is a slider. `write_html` makes one self-contained page (three.js,
vendored from npm in `viewer_assets/`, and the data inlined, deflated and in base 85: works
offline); `serve` serves the page on 127.0.0.1 at a free port, where dragging a cage vertex
sends it to the server, which applies `Surface.update` and sends back the new vertices and
nets only (S stays on the server: its rows are several times the size of the nets they make);
"reload" fetches them after an update made from Python.
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import shutil
import tempfile
import threading
import warnings
import webbrowser
import zlib
from importlib import resources
from pathlib import Path

import numpy as np

from g1cc.errors import Error, UsageError
from g1cc.files import write_text_atomically

ASSETS = ("three.module.min.js", "OrbitControls.js", "viewer.js")

# Base 85 over printable ASCII without " ' \ < > & and `: safe inside a JavaScript string, a
# <script> element and an HTML attribute alike (the notebook's srcdoc), with no escaping.
BASE85 = np.frombuffer(bytes(c for c in range(33, 127) if chr(c) not in "\"'\\<>&`")[:85], dtype=np.uint8)

# Patches sampled for the curvature colour ranges (3×3 interior points each).
RANGE_PATCHES = 20000


def _asset(name: str) -> str:
    return (resources.files("g1cc") / "viewer_assets" / name).read_text(encoding="utf-8")


def _data_url(text: str) -> str:
    import base64

    return "data:text/javascript;base64," + base64.b64encode(text.encode("utf-8")).decode("ascii")


def base85(data: bytes) -> str:
    """`data` in the page's base 85 (`BASE85`): each 4 bytes, big endian, as 5 digits, the last
    group padded with zero bytes (the reader is told the true length)."""
    padded = np.frombuffer(data + b"\0" * (-len(data) % 4), dtype=">u4").astype(np.uint64)
    digits = np.empty((len(padded), 5), dtype=np.uint8)
    for k in range(5):
        digits[:, 4 - k] = padded % 85
        padded //= 85
    return BASE85[digits].tobytes().decode("ascii")


def curvature_ranges(surface) -> tuple[float, float]:
    """The colour ranges of the Gauss and mean curvature maps: the 90th percentile of the
    absolute Gauss and mean curvature over 3×3 interior points of up to `RANGE_PATCHES` patches
    spread over the surface (so that a model's few sharp spots saturate rather than wash out
    the rest)."""
    patches = np.unique(np.linspace(0, surface.patch_count - 1, min(surface.patch_count, RANGE_PATCHES)).astype(np.int64))
    t = np.array([0.2, 0.5, 0.8])
    u, v = (np.tile(a.ravel(), len(patches)) for a in np.meshgrid(t, t, indexing="ij"))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate corners: their curvature is left out below
        values = surface.curvatures(np.repeat(patches, 9), u, v)

    def spread(x):
        x = np.abs(x[np.isfinite(x)])
        return float(max(np.percentile(x, 90) if len(x) else 1.0, 1e-12))

    return spread(values["gauss"]), spread(values["mean"])


def _viewer_bytes(surface, target) -> bytes:
    """The viewer's data (export/viewer_data.rs), deflated; an error names `target`."""
    try:
        return zlib.compress(surface._core.viewer_bytes(*curvature_ranges(surface)), 1)
    except Error as error:
        raise type(error)(f"{os.fspath(target)}: {error}") from None


def _page(import_map: dict, data_script: str, viewer_script: str, samples: int, editable: bool) -> str:
    page = _asset("index.html")
    page = page.replace("<!--IMPORTMAP-->", f'<script type="importmap">{json.dumps({"imports": import_map})}</script>')
    settings = f"<script>window.G1CC_SAMPLES = {int(samples)}; window.G1CC_EDITABLE = {json.dumps(editable)};</script>"
    return page.replace("<!--DATA-->", settings + data_script).replace("<!--VIEWER-->", viewer_script)


def _check_samples(samples) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 2 <= samples <= 64:
        raise UsageError(f"samples must be an integer from 2 to 64 (the page's slider), not {samples!r}")
    return int(samples)


def page_html(surface, samples: int = 8, target="the viewer page") -> str:
    """One self-contained HTML page showing `surface`, first at `samples` per patch side:
    three.js and the data inlined, so it works offline and from a file; an error (numbers
    single precision cannot hold) names `target`."""
    samples = _check_samples(samples)
    data = _viewer_bytes(surface, target)
    return _page({"three": _data_url(_asset("three.module.min.js")),
                  "three/addons/controls/OrbitControls.js": _data_url(_asset("OrbitControls.js"))},
                 f'<script>window.G1CC_DATA = "{base85(data)}"; window.G1CC_DATA_LENGTH = {len(data)};</script>',
                 f'<script type="module">{_asset("viewer.js")}</script>', samples, False)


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


def prepare_site(surface, folder: Path, samples: int = 8, editable: bool = False) -> Path:
    """Writes the served page, its scripts and `surface.bin` (the deflated data) into `folder`;
    returns index.html. `editable`: the page offers to drag cage vertices (`serve` answers)."""
    samples = _check_samples(samples)
    for name in ASSETS:
        (folder / name).write_text(_asset(name), encoding="utf-8")
    (folder / "surface.bin").write_bytes(_viewer_bytes(surface, folder / "surface.bin"))
    page = _page({"three": "./three.module.min.js", "three/addons/controls/OrbitControls.js": "./OrbitControls.js"},
                 "", '<script type="module" src="viewer.js"></script>', samples, editable)
    index = folder / "index.html"
    index.write_text(page, encoding="utf-8")
    return index


class CageEditor:
    """What the served viewer's edits change: the cage's vertices, moved one at a time, and the
    surface following them (`Surface.update`). Thread-safe: one edit at a time."""

    def __init__(self, surface):
        self.surface = surface
        self.cage = surface.cage.vertices.copy()
        self.centre = np.array(surface._core.viewer_centre())
        self._lock = threading.Lock()

    def cage_bytes(self) -> bytes:
        """The cage's vertices, float32 relative to the viewer's centre (what the page drags)."""
        return (self.cage - self.centre).astype("<f4").tobytes()

    def nets_bytes(self) -> bytes:
        """The deflated vertices, explicit nets and EV points of the surface as it is now (after
        edits, or `Surface.update` called from Python while it is served)."""
        with self._lock:
            return zlib.compress(self.surface._core.viewer_nets(self.centre.tolist()), 1)

    def move(self, vertex: int, position) -> bytes:
        """Moves cage vertex `vertex` to `position` (the mesh's coordinates) and returns the
        deflated part of the data that changed: vertices, explicit nets and EV points."""
        position = np.asarray(position, dtype=float)
        if isinstance(vertex, bool) or not isinstance(vertex, int) or not 0 <= vertex < len(self.cage):
            raise UsageError(f"vertex {vertex!r} is not a cage vertex (0..{len(self.cage) - 1})")
        if position.shape != (3,) or not np.isfinite(position).all():
            raise UsageError(f"a vertex position is three finite numbers, not {position.tolist()!r}")
        with self._lock:
            moved = self.cage.copy()
            moved[vertex] = position
            self.surface.update(moved)
            self.cage = moved
            return zlib.compress(self.surface._core.viewer_nets(self.centre.tolist()), 1)


def _handler(folder: Path, editor: CageEditor):
    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, directory=str(folder), **kwargs)

        def log_message(self, *args):
            pass

        def _send(self, status: int, body: bytes, kind: str) -> None:
            self.send_response(status)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def do_GET(self):
            if self.path == "/cage.bin":
                self._send(200, editor.cage_bytes(), "application/octet-stream")
            elif self.path == "/nets.bin":
                self._send(200, editor.nets_bytes(), "application/octet-stream")
            else:
                super().do_GET()

        def do_POST(self):
            if self.path != "/update":
                self._send(404, b"unknown endpoint", "text/plain")
                return
            try:
                request = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))))
                self._send(200, editor.move(request["vertex"], request["position"]), "application/octet-stream")
            except (ValueError, KeyError, TypeError, Error) as error:
                self._send(400, str(error).encode(), "text/plain")

    return Handler


def serve(surface, samples: int = 8, open_browser: bool = True, announce=print) -> None:
    """Serves the viewer on 127.0.0.1 (a free port) until interrupted; dragging a cage vertex
    in the page moves it (`CageEditor`), and the surface follows."""
    folder = Path(tempfile.mkdtemp(prefix="g1cc-view-"))
    try:
        prepare_site(surface, folder, samples, editable=True)
        with http.server.ThreadingHTTPServer(("127.0.0.1", 0), _handler(folder, CageEditor(surface))) as server:
            url = f"http://127.0.0.1:{server.server_address[1]}/"
            announce(f"g1cc viewer at {url} (Ctrl-C to stop)")
            if open_browser:
                threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
            server.serve_forever()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
