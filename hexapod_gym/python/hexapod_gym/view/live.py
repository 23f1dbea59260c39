"""``render_mode="human"``: the environment's frames, live, in a browser page on 127.0.0.1.

The first ``render()`` (which ``reset`` and ``step`` call in this mode, as
Gymnasium's own environments do) starts a Bokeh server on 127.0.0.1 in a
background thread and prints the page's address once. From then on each
``reset`` and ``step`` shows its state on every open page, paced to
``render_fps`` frames per second of wall time (the simulation then runs in real
time, as MuJoCo's human mode does). With no page open nothing is drawn and
nothing waits: a step costs a check of a counter (docs/BENCHMARKS.md measures it).

A vector environment shows one chosen environment, or several tiled in a grid.
Drag on the picture to orbit the camera, scroll to zoom.
"""

from __future__ import annotations

import functools
import math
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from bokeh.document import Document
from bokeh.layouts import column
from bokeh.models.widgets.markups import Div

from hexapod_gym._core import VecCore
from hexapod_gym.view._picture import Camera, Picture, jpeg_data_url, picture_figure, tile
from hexapod_gym.view._server import LoopbackServer

__all__ = ["HumanView"]


class HumanView:
    """The page of one environment face in human mode (made by the face, on its first render).

    Args:
        core: the environments.
        indices: the environments shown (one, or a grid of several).
        width: each environment's image width in pixels.
        height: each environment's image height in pixels.
        camera: ``camera_config`` settings (the renderer's defaults where missing).
        fps: frames per second of wall time while a page is open (``render_fps``).
        port: the TCP port; None picks a free one.
        title: the page's heading.
    """

    def __init__(
        self,
        core: VecCore,
        indices: Sequence[int],
        width: int,
        height: int,
        camera: dict[str, Any],
        fps: float,
        port: int | None = None,
        title: str = "hexapod_gym",
    ):
        self._indices = list(indices)
        self._columns = math.ceil(math.sqrt(len(self._indices)))
        rows = math.ceil(len(self._indices) / self._columns)
        self._page_size = (width * self._columns, height * rows)
        self._camera = Camera(camera, width, height)
        self._picture = Picture(core, self._camera)
        self._period_s = 1.0 / fps
        self._title = title
        self._lock = threading.Lock()
        self._docs: dict[Document, Any] = {}  # each open page's frame source
        self._pending: set[Document] = set()  # pages with a frame on its way
        self._next_frame_s = 0.0
        self._frame: tuple[str, int, str] | None = None  # url, frame count, status
        self.frames_drawn = 0
        self._server = LoopbackServer(self._make_document, port)
        print(f"hexapod_gym: watch it at {self._server.url}", flush=True)

    @property
    def server(self) -> LoopbackServer:
        """The server (its ``url``, ``address``)."""
        return self._server

    @property
    def viewers(self) -> int:
        """Pages open now (a closed one counts for about 1.5 s more)."""
        return len(self._docs)

    def show(self, status: Callable[[], str]) -> None:
        """Shows the environments' current state on every open page (nothing without one).

        Waits until ``1 / fps`` s after the previous frame, so that the pages see
        real time; ``status()`` makes the line under the picture.
        """
        if not self._docs:
            return
        now = time.perf_counter()
        if now < self._next_frame_s:
            time.sleep(self._next_frame_s - now)
            now = self._next_frame_s
        self._next_frame_s = max(now, self._next_frame_s) + self._period_s
        self._publish(status())

    def _publish(self, status: str) -> None:
        frames = [self._picture.draw(i) for i in self._indices]
        image = frames[0] if len(frames) == 1 else tile(frames, self._columns)
        self.frames_drawn += 1
        with self._lock:
            self._frame = (jpeg_data_url(image), self.frames_drawn, status)
            docs = [doc for doc in self._docs if doc not in self._pending]
            self._pending.update(docs)
        for doc in docs:
            try:
                doc.add_next_tick_callback(functools.partial(self._push, doc))
            except (AttributeError, RuntimeError, ValueError):  # the page closed meanwhile
                self._forget(doc)

    def _push(self, doc: Document) -> None:
        with self._lock:
            self._pending.discard(doc)
            entry = self._docs.get(doc)
            frame = self._frame
        if entry is None or frame is None:
            return
        source, status_div = entry
        url, count, status = frame
        status_div.text = status
        source.data = {"url": [url], "step": [count]}  # last: the page gets it after the status

    def _make_document(self, doc: Document) -> None:
        width, height = self._page_size
        fig, source = picture_figure(width, height, self._camera)
        status = Div(text="waiting for the next step", name="status")
        heading = Div(text=f"<b>{self._title}</b> &mdash; drag to orbit, scroll to zoom")
        doc.add_root(column(heading, fig, status))
        doc.title = self._title
        with self._lock:
            self._docs[doc] = (source, status)
            if self._frame is not None:
                url, count, text = self._frame
                status.text = text
                source.data = {"url": [url], "step": [count]}

        doc.on_session_destroyed(lambda _: self._forget(doc))

    def _forget(self, doc: Document) -> None:
        with self._lock:
            self._docs.pop(doc, None)
            self._pending.discard(doc)

    def close(self) -> None:
        """Stops the server; closing twice is fine."""
        self._server.stop()
