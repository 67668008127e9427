"""The live view of a network (`net.show()`): the image of a port, re-rendered whenever the
network changes, in a page a notebook shows in a frame; dragging in it orbits the collector's
camera (Shift+drag pans, the wheel zooms), as the editor's preview does.

Hand-rolled on the standard library's threading HTTP server rather than on ipywidgets: the
page needs only an image, pointer events and a long poll, and a server of its own works in
every notebook front end (and a plain browser) without a widget extension installed in the
front end. It listens on 127.0.0.1 only, and every request must carry the view's random token
and a Host header naming the loopback address (a page on another site cannot drive it).

While a view is open, every call the network makes into the engine takes the view's lock, so
the render thread and the notebook's own edits take turns; a change made from Python (a
property, new data) renders a new frame.
"""

from __future__ import annotations

import hmac
import http.server
import json
import secrets
import threading
import urllib.parse
from typing import Any, Callable, Dict, List, Optional, Tuple

# Calls that change what the view shows: a new frame follows each.
_CHANGING = {"add", "add_data", "set_data", "remove", "connect", "disconnect", "link", "unlink",
             "set_property", "reset_property"}

_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>Strata live view</title>
<style>
  html, body { margin: 0; background: #111; color: #bbb; font: 12px sans-serif; }
  #view { display: block; max-width: 100%; cursor: grab; user-select: none; }
  #status { position: absolute; left: 6px; bottom: 4px; }
</style></head>
<body>
<img id="view" alt="" draggable="false">
<div id="status">connecting…</div>
<script>
"use strict";
const token = new URLSearchParams(location.search).get("token");
const view = document.getElementById("view"), status = document.getElementById("status");
let shown = 0, last = null, inFlight = false, pending = null;
async function frames() {
  for (;;) {
    try {
      const r = await fetch(`/frame?after=${shown}&token=${encodeURIComponent(token)}`);
      if (r.status === 200) {
        shown = Number(r.headers.get("X-Frame-Number"));
        const url = URL.createObjectURL(await r.blob());
        const old = view.src;
        view.src = url;
        if (old) URL.revokeObjectURL(old);
        view.dataset.frame = String(shown);
        status.textContent = r.headers.get("X-Frame-Error") || "";
      } else if (r.status !== 204) {
        status.textContent = await r.text();
        await new Promise((f) => setTimeout(f, 1000));
      }
    } catch (e) {
      status.textContent = "the view's kernel cannot be reached";
      await new Promise((f) => setTimeout(f, 1000));
    }
  }
}
async function send(move) {
  if (inFlight) { pending = move; return; }
  inFlight = true;
  try {
    await fetch(`/move?token=${encodeURIComponent(token)}`,
                {method: "POST", headers: {"Content-Type": "application/json"},
                 body: JSON.stringify(move)});
  } catch (e) {}
  inFlight = false;
  if (pending) { const p = pending; pending = null; send(p); }
}
view.addEventListener("pointerdown", (ev) => {
  ev.preventDefault();
  view.setPointerCapture(ev.pointerId);
  last = {x: ev.clientX, y: ev.clientY, pan: ev.shiftKey};
});
view.addEventListener("pointermove", (ev) => {
  if (!last) return;
  const dx = ev.clientX - last.x, dy = ev.clientY - last.y;
  last.x = ev.clientX; last.y = ev.clientY;
  const h = view.getBoundingClientRect().height || 1;
  send(last.pan ? {action: "pan", dx: -dx / h, dy: dy / h}
                : {action: "orbit", dx: -dx * 0.4, dy: dy * 0.4});
});
view.addEventListener("pointerup", () => { last = null; });
view.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  send({action: "zoom", factor: ev.deltaY < 0 ? 1.1 : 1 / 1.1});
}, {passive: false});
frames();
</script></body></html>
"""


class _Locked:
    """The engine network with every call taken under the view's lock; a changing call asks
    the view for a new frame afterwards."""

    def __init__(self, native: Any, lock: threading.RLock, changed: Callable[[], None]):
        self._native = native
        self._lock = lock
        self._changed = changed

    def __getattr__(self, name: str) -> Any:
        attribute = getattr(self._native, name)
        if not callable(attribute):
            return attribute

        def call(*args: Any, **kwargs: Any) -> Any:
            with self._lock:
                result = attribute(*args, **kwargs)
            if name in _CHANGING:
                self._changed()
            return result

        return call


class LiveView:
    """A running view: `url` is its page; in a notebook it shows itself as a frame holding the
    page (`_repr_html_`). `close()` stops it (and gives the network its plain engine back)."""

    def __init__(self, network: Any, port: str,
                 view: Optional[Tuple[str, Dict[str, str]]], width: int, height: int):
        self._network = network
        self._port = port
        # The view dragging moves (a processor with the view role) and the names of its
        # camera and fit properties.
        self._collector = view[0] if view else None
        self._view_properties = view[1] if view else {}
        self.width, self.height = width, height
        self._lock = threading.RLock()
        self._state = threading.Condition()
        self._frame = b""
        self._number = 0
        self._error = ""
        self._wanted = True  # a frame to render
        self._moves: List[Dict[str, Any]] = []
        self._closed = False
        self._token = secrets.token_urlsafe(24)
        self._native = network._net
        network._net = _Locked(self._native, self._lock, self._request)
        self._server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
        self._server.daemon_threads = True
        setattr(self._server, "view", self)  # what _Handler serves
        self.url = (f"http://127.0.0.1:{self._server.server_address[1]}/"
                    f"?token={self._token}")
        self._threads = [threading.Thread(target=self._server.serve_forever, daemon=True),
                         threading.Thread(target=self._render_loop, daemon=True)]
        for thread in self._threads:
            thread.start()

    # --- What the notebook sees ---------------------------------------------------------

    def _repr_html_(self) -> str:
        return (f'<iframe src="{self.url}" width="{self.width + 4}" '
                f'height="{self.height + 24}" style="border:0"></iframe>')

    def __repr__(self) -> str:
        return f"<strata live view of {self._port!r} at {self.url}>"

    @property
    def frame_number(self) -> int:
        """How many frames the view has rendered."""
        with self._state:
            return self._number

    def wait_for_frame(self, after: int, timeout: float = 60.0) -> int:
        """Waits until a frame later than `after` is rendered; returns its number."""
        with self._state:
            self._state.wait_for(lambda: self._number > after or self._closed, timeout)
            return self._number

    def close(self) -> None:
        with self._state:
            if self._closed:
                return
            self._closed = True
            self._state.notify_all()
        self._server.shutdown()
        self._server.server_close()
        self._threads[1].join(timeout=60)
        with self._lock:
            self._network._net = self._native

    # --- The render thread --------------------------------------------------------------

    def _request(self) -> None:
        with self._state:
            self._wanted = True
            self._state.notify_all()

    def _move(self, move: Dict[str, Any]) -> None:
        with self._state:
            self._moves.append(move)
            self._wanted = True
            self._state.notify_all()

    def _render_loop(self) -> None:
        from . import _strata  # type: ignore[attr-defined]  # the stubs describe strata only

        while True:
            with self._state:
                self._state.wait_for(lambda: self._wanted or self._closed)
                if self._closed:
                    return
                self._wanted = False
                moves, self._moves = self._moves, []
            error = ""
            frame = b""
            try:
                with self._lock:
                    net = self._native
                    if moves and self._collector:
                        camera_path = f"{self._collector}.{self._view_properties['camera']}"
                        fit_path = f"{self._collector}.{self._view_properties['fit']}"
                        camera = net.get_property(camera_path)
                        if net.get_property(fit_path):
                            # A framed view: the view shown becomes the camera, fit goes off
                            # (as in the editor and the viewer), so that a zoom zooms.
                            fitted = net.rendered_camera(self._collector)
                            if fitted:
                                camera = fitted
                            net.set_property(fit_path, "false")
                        text = json.dumps(camera)
                        for m in moves:
                            text = _strata.move_camera(text, str(m.get("action", "")),
                                                       float(m.get("dx", 0.0)),
                                                       float(m.get("dy", 0.0)),
                                                       float(m.get("factor", 1.0)))
                        net.set_property(camera_path, text)
                    net.run([self._port.split(".")[0]], None)
                    image = net.output(self._port)
                    if image is not None:
                        frame = image.encode("png")
            except Exception as e:  # shown in the page; the view goes on
                error = str(e).splitlines()[0] if str(e) else type(e).__name__
            with self._state:
                if frame:
                    self._frame = frame
                self._error = error
                self._number += 1
                self._state.notify_all()


class _Handler(http.server.BaseHTTPRequestHandler):
    """The view's HTTP side: the page, its frames (long poll) and its camera moves."""

    timeout = 30  # a client that never finishes its request is dropped

    def log_message(self, format: str, *args: Any) -> None:  # quiet in a notebook
        pass

    def _refuse(self, status: int, why: str) -> None:
        body = why.encode()
        self.send_response(status)
        self.send_header("Content-Type", "text/plain; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    @property
    def _view(self) -> LiveView:
        return getattr(self.server, "view")  # type: ignore[no-any-return]  # LiveView sets it

    def _allowed(self) -> Optional[Dict[str, List[str]]]:
        query = urllib.parse.parse_qs(urllib.parse.urlsplit(self.path).query)
        token = (query.get("token") or [""])[0]
        if not hmac.compare_digest(token.encode(), self._view._token.encode()):
            self._refuse(403, "strata live view: wrong or missing token")
            return None
        host = self.headers.get("Host", "")
        port = self._view._server.server_address[1]
        if host not in (f"127.0.0.1:{port}", f"localhost:{port}"):
            self._refuse(403, f"strata live view: Host {host!r} is not this view's")
            return None
        return query

    def do_GET(self) -> None:
        view = self._view
        query = self._allowed()
        if query is None:
            return
        path = urllib.parse.urlsplit(self.path).path
        if path == "/":
            body = _PAGE.encode()
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)
        elif path == "/frame":
            try:
                after = int((query.get("after") or ["0"])[0])
            except ValueError:
                return self._refuse(400, "strata live view: after must be a number")
            with view._state:
                view._state.wait_for(lambda: view._number > after or view._closed, 20)
                number, frame, error = view._number, view._frame, view._error
            if number <= after or not frame:
                self.send_response(204)
                self.end_headers()
                return
            self.send_response(200)
            self.send_header("Content-Type", "image/png")
            self.send_header("Content-Length", str(len(frame)))
            self.send_header("X-Frame-Number", str(number))
            if error:
                self.send_header("X-Frame-Error", error.encode("ascii", "replace")
                                 .decode())
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(frame)
        else:
            self._refuse(404, f"strata live view: no {path!r}")

    def do_POST(self) -> None:
        view = self._view
        if self._allowed() is None:
            return
        if urllib.parse.urlsplit(self.path).path != "/move":
            return self._refuse(404, "strata live view: POST /move only")
        try:
            length = int(self.headers.get("Content-Length", "0"))
        except ValueError:
            length = -1
        if not 0 < length <= 4096:
            return self._refuse(413, "strata live view: a move is 1 to 4096 bytes")
        try:
            move = json.loads(self.rfile.read(length).decode("utf-8"))
            if not isinstance(move, dict) or move.get("action") not in (
                    "orbit", "pan", "zoom"):
                raise ValueError("action must be orbit, pan or zoom")
            for key in ("dx", "dy", "factor"):
                value = float(move.get(key, 1.0 if key == "factor" else 0.0))
                if value != value or abs(value) > 1e6:
                    raise ValueError(f"{key} must be a finite number")
        except (ValueError, UnicodeDecodeError) as e:
            return self._refuse(400, f"strata live view: {e}")
        view._move(move)
        self.send_response(204)
        self.end_headers()
