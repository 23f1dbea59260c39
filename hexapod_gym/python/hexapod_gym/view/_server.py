"""A Bokeh server on the loopback interface, run in a background thread.

Both pages (``render_mode="human"`` and the episode viewer) are Bokeh
applications: Bokeh serves its own BokehJS from the installed package, over
tornado, so nothing is fetched from the network and nothing is vendored here.
The server binds 127.0.0.1 only and accepts websocket connections from pages
served by itself (``127.0.0.1:<port>`` or ``localhost:<port>``).
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
import threading
from collections.abc import Callable
from typing import Any

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.document import Document
from bokeh.server.server import Server

__all__ = ["LOOPBACK", "LoopbackServer"]

#: The only address the pages are served on.
LOOPBACK = "127.0.0.1"
#: A closed page's session is dropped after this long (ms): until then it counts as a
#: viewer (the human mode draws frames for it).
SESSION_LIFETIME_MS = 1500


class LoopbackServer:
    """Serves the Bokeh app ``make_document`` on 127.0.0.1 from a daemon thread.

    Args:
        make_document: fills each new page's document (one per browser tab).
        port: the TCP port; None or 0 picks a free one.

    Raises:
        OSError: the port is taken (or no free port was found).
    """

    def __init__(self, make_document: Callable[[Document], None], port: int | None = None):
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._server: Server | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._make_document = make_document
        self._port = _free_port() if not port else int(port)
        self._thread = threading.Thread(target=self._run, name="hexapod-view", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._error is not None:
            raise self._error

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        self._loop = loop
        try:
            origins = [f"{LOOPBACK}:{self._port}", f"localhost:{self._port}"]
            self._server = Server(
                {"/": Application(FunctionHandler(self._make_document))},
                address=LOOPBACK,
                port=self._port,
                allow_websocket_origin=origins,
                num_procs=1,
                check_unused_sessions_milliseconds=500,
                unused_session_lifetime_milliseconds=SESSION_LIFETIME_MS,
                # A 640 x 480 RGBA frame is 1.2 MB; the default limit is 20 MB.
                websocket_max_message_size=64 * 1024 * 1024,
            )
            self._server.start()
        except BaseException as e:  # reported to the constructor's thread
            self._error = e
            self._ready.set()
            loop.close()
            return
        self._ready.set()
        try:
            loop.run_forever()
        finally:
            with contextlib.suppress(Exception):
                self._server.stop()
            loop.close()

    @property
    def address(self) -> tuple[str, int]:
        """The bound (host, port): host is always 127.0.0.1."""
        return LOOPBACK, self._port

    @property
    def bound_addresses(self) -> list[tuple[str, int]]:
        """The addresses of the listening sockets, as the operating system reports them."""
        server = self._server
        if server is None:
            return []
        sockets: dict[Any, Any] = getattr(server._http, "_sockets", {})
        return [tuple(s.getsockname()[:2]) for s in sockets.values()]

    @property
    def url(self) -> str:
        """The page's address, ``http://127.0.0.1:<port>/``."""
        return f"http://{LOOPBACK}:{self._port}/"

    @property
    def is_running(self) -> bool:
        """Whether the server thread is serving."""
        return self._thread.is_alive()

    def call_soon(self, callback: Callable[[], None]) -> None:
        """Runs ``callback`` on the server's thread (thread-safe)."""
        loop = self._loop
        if loop is not None and loop.is_running():
            loop.call_soon_threadsafe(callback)

    def stop(self) -> None:
        """Stops serving and joins the thread; stopping twice is fine."""
        loop = self._loop
        if loop is not None and self._thread.is_alive():
            loop.call_soon_threadsafe(loop.stop)
            self._thread.join(timeout=10)


def _free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the operating system's pick)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((LOOPBACK, 0))
        return int(s.getsockname()[1])
