"""The picture both pages show: server-drawn frames as JPEGs, a camera the mouse moves.

The frames are drawn by the package's Rust renderer at the page's camera and sent
as JPEG data URLs (about 45 KB a 640 x 480 frame, against 1.2 MB as raw RGBA) into
a Bokeh ``image_url`` glyph. Dragging on the picture orbits the camera (azimuth
and elevation), the wheel zooms (distance); the camera always aims at the body
centre, so it follows the robot (the renderer's camera).
"""

from __future__ import annotations

import base64
import io
import math
import threading
from collections.abc import Callable
from typing import Any

import numpy as np
from bokeh import events
from bokeh.models import ColumnDataSource, PanTool, Range1d, WheelZoomTool
from bokeh.plotting import figure
from numpy.typing import NDArray

from hexapod_gym._core import Renderer, VecCore

__all__ = ["Camera", "Picture", "jpeg_data_url", "tile"]

#: The camera settings the mouse changes, with their valid ranges (the renderer's).
_DISTANCE_M = (0.1, 50.0)
_ELEVATION_RAD = (-1.5, 1.5)
#: Radians of orbit per pixel dragged.
ORBIT_RAD_PER_PX = 0.01
#: Zoom factor per wheel notch (a ``delta`` of 100).
ZOOM_PER_NOTCH = 1.15
#: JPEG quality of the frames sent to the page.
JPEG_QUALITY = 85


class Camera:
    """The camera settings (``camera_config`` keys), changed by drags and the wheel.

    Thread-safe: the server thread changes it, the drawing thread reads it.
    """

    def __init__(self, camera: dict[str, Any], width: int, height: int):
        self.initial = dict(camera)
        self.width = int(width)
        self.height = int(height)
        self._lock = threading.Lock()
        self._settings = dict(camera)
        self._drag_start: dict[str, Any] | None = None
        self.version = 0  # bumped on each change

    def settings(self) -> dict[str, Any]:
        """The current settings, with the image size (``width_px``, ``height_px``)."""
        with self._lock:
            return {**self._settings, "width_px": self.width, "height_px": self.height}

    def start_drag(self) -> None:
        """A drag begins: orbit from the settings now."""
        with self._lock:
            self._drag_start = dict(self._settings)

    def drag(self, dx_px: float, dy_px: float) -> None:
        """Orbits by a drag of (dx, dy) pixels from the drag's start (right: azimuth down)."""
        with self._lock:
            start = self._drag_start or self._settings
            self._settings["azimuth_rad"] = start["azimuth_rad"] - dx_px * ORBIT_RAD_PER_PX
            elevation = start["elevation_rad"] + dy_px * ORBIT_RAD_PER_PX
            low, high = _ELEVATION_RAD
            self._settings["elevation_rad"] = min(max(elevation, low), high)
            self.version += 1

    def zoom(self, delta: float) -> None:
        """Zooms by a wheel ``delta`` (positive: nearer)."""
        with self._lock:
            factor = ZOOM_PER_NOTCH ** (-delta / 100.0)
            distance = self._settings["distance_m"] * factor
            self._settings["distance_m"] = min(max(distance, _DISTANCE_M[0]), _DISTANCE_M[1])
            self.version += 1

    def set(self, **settings: float) -> None:
        """Sets some settings (``distance_m``, ``azimuth_rad``, ``elevation_rad``...)."""
        with self._lock:
            self._settings.update(settings)
            self.version += 1

    def reset(self) -> None:
        """Back to the initial settings."""
        with self._lock:
            self._settings = dict(self.initial)
            self.version += 1


class Picture:
    """Draws environments of ``core`` at the camera's settings (a renderer per setting)."""

    def __init__(self, core: VecCore, camera: Camera):
        self.core = core
        self.camera = camera
        self._renderer: Renderer | None = None
        self._version = -1

    def draw(self, index: int = 0) -> NDArray[np.uint8]:
        """The frame of environment ``index`` (uint8 [height, width, 3])."""
        if self._renderer is None or self._version != self.camera.version:
            self._version = self.camera.version
            self._renderer = Renderer(self.core, self.camera.settings())
        return self._renderer.render(index)


def tile(frames: list[NDArray[np.uint8]], columns: int) -> NDArray[np.uint8]:
    """The frames in a grid of ``columns`` (black where the last row is short)."""
    rows = math.ceil(len(frames) / columns)
    h, w, _ = frames[0].shape
    out = np.zeros((rows * h, columns * w, 3), dtype=np.uint8)
    for k, frame in enumerate(frames):
        r, c = divmod(k, columns)
        out[r * h : (r + 1) * h, c * w : (c + 1) * w] = frame
    return out


def jpeg_data_url(frame: NDArray[np.uint8] | bytes) -> str:
    """A frame (or JPEG bytes) as a ``data:image/jpeg;base64,...`` URL."""
    if not isinstance(frame, bytes):
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(frame).save(buffer, format="JPEG", quality=JPEG_QUALITY)
        frame = buffer.getvalue()
    return "data:image/jpeg;base64," + base64.b64encode(frame).decode("ascii")


def picture_figure(
    width: int, height: int, camera: Camera | None, on_change: Callable[[], None] | None = None
) -> tuple[Any, ColumnDataSource]:
    """A figure showing the ``frame`` source's ``url`` at its pixel size, and that source.

    The source's columns: ``url`` (the JPEG data URL) and ``step`` (the index shown,
    which tests read back). With a ``camera``, a drag orbits it and the wheel zooms;
    ``on_change`` is then called after each change.
    """
    source = ColumnDataSource({"url": [""], "step": [0]}, name="frame")
    wheel = WheelZoomTool(maintain_focus=False)
    fig = figure(
        width=width,
        height=height,
        x_range=Range1d(start=0, end=width, bounds=(0, width)),
        y_range=Range1d(start=0, end=height, bounds=(0, height)),
        tools=[PanTool(), wheel],
        toolbar_location=None,
        name="picture",
        min_border=0,
    )
    fig.toolbar.active_scroll = wheel
    fig.axis.visible = False
    fig.grid.visible = False
    fig.outline_line_color = None
    fig.image_url("url", x=0, y=height, w=width, h=height, anchor="top_left", source=source)
    if camera is not None:
        changed = on_change or (lambda: None)

        def started(_: events.Event) -> None:
            camera.start_drag()

        def panned(event: events.Event) -> None:
            camera.drag(
                float(getattr(event, "delta_x", 0.0)), float(getattr(event, "delta_y", 0.0))
            )
            changed()

        def wheeled(event: events.Event) -> None:
            camera.zoom(float(getattr(event, "delta", 0.0)))
            changed()

        fig.on_event(events.PanStart, started)
        fig.on_event(events.Pan, panned)
        fig.on_event(events.MouseWheel, wheeled)
    return fig, source
