"""The episode viewer's page: the picture, the transport, and the plots synced with it.

One Bokeh document per browser tab, each with its own position, speed and camera:

- the picture (drawn by the package's renderer at the tab's camera when the
  episode replays; else its stored frames), dragged to orbit, scrolled to zoom;
- play / pause, a step back and forward, a slider to seek, the playing speed;
- beside it, plots on one time axis with a cursor at the step shown: the reward
  terms, the joint speeds against the servo's no-load speed and the speed cap,
  the torques against the servo's torque-speed line, the gait diagram (each
  foot's time on the ground, tripod {1, 3, 5} blue and {2, 4, 6} teal, as the
  renderer colours the legs), the body height, roll and pitch, and the
  commanded and tracked speed.

The models the tests read back have names: ``frame`` (the picture's source, its
``step`` the index shown), ``series`` (the plotted series by name), ``gait`` (the
stance bars), ``seek`` (the slider), ``speed``, ``play``, ``status``.

Bokeh sends each model's change to the page as its own message, in the order they
are made; the picture's is made last, so a page (or a test) that sees the picture
of a step has already received that step's slider, cursors and status.
"""

from __future__ import annotations

import time
from typing import Any, Protocol

import numpy as np
from bokeh.document import Document
from bokeh.layouts import column, row
from bokeh.models import ColumnDataSource, Range1d
from bokeh.models.annotations import Label, Legend, Span
from bokeh.models.widgets.buttons import Button, Toggle
from bokeh.models.widgets.inputs import Select
from bokeh.models.widgets.markups import Div
from bokeh.models.widgets.sliders import Slider
from bokeh.plotting import figure
from numpy.typing import NDArray

from hexapod_gym.view._picture import Camera, Picture, jpeg_data_url, picture_figure
from hexapod_gym.view.episode import LEG_NAMES, Episode, Replay

__all__ = ["SPEEDS", "make_document"]

#: The playing speeds offered (x real time).
SPEEDS = ("0.25", "0.5", "1", "2", "4")
#: The legs' colours by tripod (the renderer's blue and teal).
TRIPOD_COLOURS = {0: "#2456b3", 1: "#138a80"}
#: How often the plots' cursors follow a playing episode, per second.
CURSOR_HZ = 4.0
#: Plot size in pixels.
PLOT_WIDTH = 620
PLOT_HEIGHT = 150
#: Reward terms' colours, in REWARD_TERMS order.
TERM_COLOURS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
    "#393b79",
)


class FrameSource(Protocol):
    """Where the picture of an index comes from."""

    #: Whether the camera can move (replay) or the frames are fixed (stored).
    can_orbit: bool

    def frame(self, index: int) -> NDArray[np.uint8] | bytes:
        """The picture of ``index``: a frame, or JPEG bytes."""
        ...


class ReplayFrames:
    """Draws each index by replaying the episode (its keyframes and actions)."""

    can_orbit = True

    def __init__(self, episode: Episode, camera: Camera):
        self.replay = Replay(episode)
        self.picture = Picture(self.replay.core, camera)

    def frame(self, index: int) -> NDArray[np.uint8]:
        """The frame of ``index`` at the camera's current settings."""
        self.replay.seek(index)
        return self.picture.draw(0)


class StoredFrames:
    """The JPEGs stored with the episode (the camera it was recorded at)."""

    can_orbit = False

    def __init__(self, episode: Episode):
        if not episode.frames:
            raise ValueError("the episode has no stored frames")
        self.episode = episode

    def frame(self, index: int) -> bytes:
        """The stored JPEG of ``index``."""
        return self.episode.frames[index]


def frame_source(episode: Episode, camera: Camera, stored: bool = False) -> FrameSource:
    """Replay where the episode's states restore here (unless ``stored``), else stored frames.

    Raises:
        ValueError: neither works (no frames, and no states this package restores).
    """
    if not stored and episode.keyframes:
        try:
            return ReplayFrames(episode, camera)
        except ValueError:  # StateError: another package version or configuration
            if not episode.frames:
                raise
    return StoredFrames(episode)


def make_document(
    doc: Document,
    episode: Episode,
    *,
    width: int = 640,
    height: int = 480,
    stored_frames: bool = False,
) -> None:
    """Fills ``doc`` with the viewer of ``episode`` (one tab's document)."""
    Player(doc, episode, width=width, height=height, stored_frames=stored_frames)


class Player:
    """One tab: its position in the episode, its speed, its camera and its models."""

    def __init__(
        self, doc: Document, episode: Episode, *, width: int, height: int, stored_frames: bool
    ):
        self.doc = doc
        self.episode = episode
        camera = dict(episode.meta.get("camera") or {})
        for key in ("width_px", "height_px"):
            camera.pop(key, None)
        self.camera = Camera(camera, width, height)
        self.source = frame_source(episode, self.camera, stored_frames)
        self.index = 0
        self.playing = False
        self.rate = 1.0
        self._carry = 0.0  # fractional steps not yet played
        self._last_tick = time.perf_counter()
        self._shown: tuple[int, int] | None = None
        self._url = ""  # the picture of ``_shown``, as a data URL
        self._seeking = False
        self._cursor_moved = 0.0
        self._build(width, height)
        fps = max(1, round(1.0 / episode.dt))
        doc.add_periodic_callback(self._tick, max(10, round(1000 / fps)))
        self.show(0)

    # ---- transport ----

    def _tick(self) -> None:
        now = time.perf_counter()
        elapsed, self._last_tick = now - self._last_tick, now
        if self.playing:
            self._carry += elapsed * self.rate / self.episode.dt
            advance = int(self._carry)
            self._carry -= advance
            if advance:
                target = min(self.index + advance, self.episode.steps)
                if target >= self.episode.steps:
                    self.index = target
                    self.set_playing(False)  # shows the end, cursors and status included
                else:
                    self.show(target)
                return
        if self._shown != (self.index, self.camera.version):
            self.show(self.index)

    def set_playing(self, playing: bool) -> None:
        """Plays or pauses (playing from the end starts over)."""
        if playing == self.playing and self.play_button.active == playing:
            return
        if playing and self.index >= self.episode.steps:
            self.show(0)
        was_playing, self.playing = self.playing, playing
        if was_playing and not playing:
            self.show(self.index)  # the cursors catch up
        self._carry = 0.0
        self._last_tick = time.perf_counter()
        self.play_button.label = "\u23f8 Pause" if playing else "\u25b6 Play"
        if self.play_button.active != playing:
            self.play_button.active = playing  # calls back here, with nothing to change

    def step_by(self, steps: int) -> None:
        """Pauses and moves ``steps`` steps (back if negative)."""
        self.set_playing(False)
        self.show(self.index + steps)

    def show(self, index: int) -> None:
        """Shows index ``index``: the picture, the slider, the cursors and the status.

        While playing, the plots' cursors, the slider and the status follow at most
        :data:`CURSOR_HZ` times a second (each moves redraws seven plots in the
        page); the picture shows every frame.
        """
        self.index = max(0, min(int(index), self.episode.steps))
        k = self.index
        shown = (k, self.camera.version)
        if shown != self._shown:
            self._url = jpeg_data_url(self.source.frame(k))
            self._shown = shown
        now = time.perf_counter()
        if not (self.playing and now - self._cursor_moved < 1.0 / CURSOR_HZ):
            self._cursor_moved = now
            self._follow(k)
        # Last: the page receives the picture of ``k`` after the rest of ``k``.
        self.frame.data = {"url": [self._url], "step": [k]}

    def _follow(self, k: int) -> None:
        """Moves the slider, the plots' cursors and the status to index ``k``."""
        self._seeking = True
        try:
            self.seek.value = k
        finally:
            self._seeking = False
        t = float(self.episode.series["t"][k])
        for cursor in self.cursors:
            cursor.location = t
        speeds = np.abs(self.episode.series["joint_velocities"][k])
        torques = np.abs(self.episode.series["joint_torques"][k])
        self.now.data = {"speed": speeds, "torque": np.nan_to_num(torques, nan=0.0)}
        s = self.episode.series
        self.status.text = (
            f"step <b>{k}</b> / {self.episode.steps} &middot; t = {t:.2f} s &middot; "
            f"reward {s['reward'][k]:+.4f} (return so far {s['reward'][: k + 1].sum():+.3f})"
            f" &middot; feet down {int((s['foot_contacts'][k] > 0.5).sum())}"
            f" &middot; max joint speed {speeds.max():.2f} rad/s"
        )

    # ---- the page ----

    def _build(self, width: int, height: int) -> None:
        ep = self.episode
        meta = ep.meta
        fig, self.frame = picture_figure(
            width, height, self.camera if self.source.can_orbit else None, None
        )
        # A toggle, not a button: its state is the one the user saw when clicking, so a
        # click that crosses the episode's end (which pauses) cannot restart it.
        self.play_button = Toggle(label="\u25b6 Play", active=False, name="play", width=90)
        self.play_button.on_change("active", lambda _a, _o, new: self.set_playing(bool(new)))
        back = Button(label="\u25c0 Step", name="step_back", width=70)
        back.on_click(lambda: self.step_by(-1))
        forward = Button(label="Step \u25b6", name="step_forward", width=70)
        forward.on_click(lambda: self.step_by(1))
        self.seek = Slider(
            start=0, end=max(ep.steps, 1), value=0, step=1, title="step", name="seek", width=width
        )
        self.seek.on_change("value", self._on_seek)
        options: list[Any] = list(SPEEDS)
        speed = Select(title="speed (x real time)", value="1", options=options, name="speed")
        speed.on_change("value", lambda _a, _o, new: setattr(self, "rate", float(new)))
        reset = Button(label="Reset camera", name="reset_camera", width=110)
        reset.on_click(self.camera.reset)
        self.status = Div(text="", name="status", width=width)
        outcome = (
            "success"
            if meta.get("is_success")
            else ("fell" if meta.get("terminated") else "no success")
        )
        camera_note = (
            "drag to orbit, scroll to zoom (replayed at your camera)"
            if self.source.can_orbit
            else "stored frames: the recorded camera"
        )
        heading = Div(
            text=(
                f"<b>{meta['task']}</b>, seed {meta.get('seed')}, {meta.get('policy', '')}: "
                f"{ep.steps} steps, return {meta.get('return', 0.0):+.3f}, {outcome}<br>"
                f"<small>{camera_note}</small>"
            ),
            width=width,
        )
        transport = row(self.play_button, back, forward, speed, reset)
        left = column(heading, fig, transport, self.seek, self.status)
        self.doc.add_root(row(left, column(*self._plots())))
        self.doc.title = f"hexapod_gym viewer: {meta['task']}"

    def _on_seek(self, _attr: str, _old: Any, new: Any) -> None:
        if not self._seeking:
            self.set_playing(False)
            self.show(int(new))

    def _plots(self) -> list[Any]:
        ep = self.episode
        s = ep.series
        servo = ep.servo
        t = s["t"]
        data: dict[str, Any] = {
            "t": t,
            "reward": s["reward"],
            "height": s["height"],
            "roll_deg": np.degrees(s["pose"][:, 3]),
            "pitch_deg": np.degrees(s["pose"][:, 4]),
            "command_speed": s["command_speed"],
            "speed": s["speed"],
        }
        terms = [name for name in ep.meta["reward_terms"] if np.any(s[f"reward_{name}"] != 0)]
        for name in terms:
            data[f"reward_{name}"] = s[f"reward_{name}"]
        for j in range(18):
            data[f"joint_speed_{j}"] = np.abs(s["joint_velocities"][:, j])
            data[f"joint_torque_{j}"] = np.abs(s["joint_torques"][:, j])
        series = ColumnDataSource(data, name="series")
        x_range = Range1d(start=0.0, end=float(t[-1]) if len(t) > 1 else 1.0)
        self.cursors: list[Span] = []

        def plot(title: str, y_label: str, **kwargs: Any) -> Any:
            fig = figure(
                title=title,
                width=PLOT_WIDTH,
                height=PLOT_HEIGHT,
                x_range=kwargs.pop("x_range", x_range),
                tools="xpan,xwheel_zoom,reset",
                toolbar_location="right",
                **kwargs,
            )
            fig.yaxis.axis_label = y_label
            # On the overlay layer: moving it repaints the cursor, not the plot's lines.
            cursor = Span(
                location=0.0, dimension="height", line_color="black", line_width=1, level="overlay"
            )
            fig.add_layout(cursor)
            self.cursors.append(cursor)
            return fig

        rewards = plot("reward terms (per step, weighted)", "reward")
        items = []
        for name in terms:
            colour = TERM_COLOURS[ep.meta["reward_terms"].index(name) % len(TERM_COLOURS)]
            line = rewards.line("t", f"reward_{name}", source=series, color=colour)
            items.append((name, [line]))
        total = rewards.line("t", "reward", source=series, color="black", line_width=1.5)
        items.append(("total", [total]))
        legend = Legend(items=items, label_text_font_size="8pt", spacing=0, ncols=2)
        rewards.add_layout(legend, "right")
        rewards.legend.click_policy = "hide"

        fastest = float(np.nanmax(np.abs(s["joint_velocities"]), initial=0.0))
        speeds = plot(
            "joint speeds |w| (18 joints) against the no-load speed and the cap",
            "rad/s",
            y_range=Range1d(start=0.0, end=max(servo.cap_rad_s, fastest) * 1.08),
        )
        for j in range(18):
            leg = j // 3
            speeds.line(
                "t",
                f"joint_speed_{j}",
                source=series,
                color=TRIPOD_COLOURS[leg % 2],
                alpha=0.55,
            )
        for value, label, dash in (
            (servo.no_load_speed_rad_s, "no-load", "dashed"),
            (servo.cap_rad_s, "cap", "solid"),
        ):
            speeds.add_layout(
                Span(location=value, dimension="width", line_color="#c0392b", line_dash=dash)
            )
            speeds.add_layout(
                Label(x=0, y=value, text=f"{label} {value:.2f}", text_font_size="8pt")
            )

        envelope = figure(
            title=(
                "torque against speed, each joint (dots: this step)"
                if ep.has_torques
                else "servo line; dots: this step's joint speeds (torques not recorded)"
            ),
            width=PLOT_WIDTH,
            height=PLOT_HEIGHT + 40,
            x_range=Range1d(start=0.0, end=servo.cap_rad_s * 1.15),
            tools="",
            toolbar_location=None,
        )
        envelope.xaxis.axis_label = "|w| rad/s"
        envelope.yaxis.axis_label = "|torque| N m"
        envelope.line(
            [0.0, servo.no_load_speed_rad_s],
            [servo.stall_torque_nm, 0.0],
            color="#c0392b",
            legend_label="servo line",
        )
        envelope.line(
            [servo.no_load_speed_rad_s, servo.cap_rad_s],
            [0.0, servo.stall_torque_nm],
            color="#c0392b",
            line_dash="dashed",
            legend_label="brake to the cap",
        )
        envelope.legend.label_text_font_size = "8pt"
        self.now = ColumnDataSource({"speed": np.zeros(18), "torque": np.zeros(18)}, name="now")
        if ep.has_torques:
            everything = ColumnDataSource(
                {
                    "speed": np.abs(s["joint_velocities"]).ravel(),
                    "torque": np.abs(s["joint_torques"]).ravel(),
                }
            )
            envelope.scatter("speed", "torque", source=everything, size=2, alpha=0.15)
        # This step's dots, on the overlay layer (they move without repainting the rest).
        envelope.scatter("speed", "torque", source=self.now, size=7, color="black", level="overlay")

        gait = plot(
            "gait diagram: feet on the ground",
            "leg",
            y_range=Range1d(start=6.5, end=0.5),
        )
        bars = _stance_bars(s["foot_contacts"], t, ep.dt)
        gait.quad(
            left="left",
            right="right",
            bottom="bottom",
            top="top",
            color="color",
            source=ColumnDataSource(bars, name="gait"),
        )
        gait.yaxis.ticker = list(range(1, 7))
        gait.yaxis.major_label_overrides = {k + 1: name for k, name in enumerate(LEG_NAMES)}

        body = plot("body height above the terrain", "m")
        body.line("t", "height", source=series, color="#444444")
        attitude = plot("roll and pitch", "deg")
        attitude.line("t", "roll_deg", source=series, color="#1f77b4", legend_label="roll")
        attitude.line("t", "pitch_deg", source=series, color="#ff7f0e", legend_label="pitch")
        attitude.legend.label_text_font_size = "8pt"
        tracking = plot("forward speed: commanded and tracked", "m/s")
        tracking.line(
            "t", "command_speed", source=series, color="#888888", legend_label="commanded"
        )
        tracking.line("t", "speed", source=series, color="#d62728", legend_label="tracked")
        tracking.legend.label_text_font_size = "8pt"
        tracking.xaxis.axis_label = "t (s)"
        return [rewards, speeds, envelope, gait, body, attitude, tracking]


def _stance_bars(contacts: NDArray[Any], t: NDArray[Any], dt: float) -> dict[str, Any]:
    """Each run of a foot on the ground as a bar (leg row, from, to, tripod colour)."""
    left: list[float] = []
    right: list[float] = []
    bottom: list[float] = []
    top: list[float] = []
    colour: list[str] = []
    legs: list[int] = []
    down = np.asarray(contacts) > 0.5
    for leg in range(down.shape[1]):
        padded = np.concatenate([[False], down[:, leg], [False]])
        edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
        for start, stop in zip(edges[0::2], edges[1::2], strict=True):
            left.append(float(t[start]) - dt / 2)
            right.append(float(t[stop - 1]) + dt / 2)
            bottom.append(leg + 1 - 0.35)
            top.append(leg + 1 + 0.35)
            colour.append(TRIPOD_COLOURS[leg % 2])
            legs.append(leg + 1)
    return {
        "left": left,
        "right": right,
        "bottom": bottom,
        "top": top,
        "color": colour,
        "leg": legs,
    }
