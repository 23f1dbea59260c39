"""One episode, recorded: the series a researcher reads, the actions, and what draws its poses.

An :class:`Episode` is what the viewer plays and what ``--record`` writes. It has,
per time index ``k = 0 .. steps`` (``k = 0`` is the reset's state, ``t = k * dt``):

| Series | Shape | Unit | From |
|---|---|---|---|
| ``t`` | [K] | s | ``k * dt`` |
| ``reward`` | [K] | - | the step's reward (0 at ``k = 0``) |
| ``reward_<term>`` | [K] | - | ``info["reward_<term>"]``, each of ``REWARD_TERMS`` |
| ``joint_angles`` | [K, 18] | rad | the observation's ``joint_angles`` |
| ``joint_velocities`` | [K, 18] | rad/s | the observation's ``joint_velocities`` |
| ``joint_torques`` | [K, 18] | N m | the servos' torques (NaN where the binding has none) |
| ``foot_contacts`` | [K, 6] | - | the observation's ``foot_contacts`` (1: the foot is down) |
| ``foot_forces`` | [K, 6] | N | ``info["foot_forces"]`` |
| ``pose`` | [K, 6] | m, rad | x, y, z, roll, pitch, yaw |
| ``height`` | [K] | m | the observation's ``height`` (body centre above the terrain) |
| ``command_speed`` | [K] | m/s | the observation's ``command_forward_speed`` |
| ``speed`` | [K] | m/s | ``info["speed"]``, the tracked speed |
| ``distance`` | [K] | m | ``info["distance"]`` along the route |
| ``success`` | [K] | - | ``info["success"]`` |

and ``actions`` [steps, action_dim] (``actions[k - 1]`` led to index ``k``).

**How its poses are drawn.** Two ways, both kept in the file:

- *stored frames*: the picture of every index as a JPEG, drawn by the package's
  renderer when the episode was recorded, at that camera. They need nothing but
  Pillow to show: a file opens without the simulator, on any version.
- *replay*: the environment's saved state every ``keyframe_every`` steps
  (``HexapodEnv.get_state``, about 70 KB each) and the actions. A viewer of the same
  package version restores the keyframe before an index and steps the recorded
  actions to it (bit-exact: saved states are), then draws it at any camera: the
  camera orbits and zooms. A state from another version or configuration is
  refused by the core, and the viewer falls back to the stored frames.

The file is a compressed ``.npz`` (numpy only, no pickle): the series by name,
``actions``, the keyframes and JPEGs as byte blobs with offsets, and ``meta`` (a
JSON text: task, seed, dt, servo limits, the configuration's TOML, ...).
"""

from __future__ import annotations

import dataclasses
import io
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexapod_gym._core import REWARD_TERMS, Config, Renderer, VecCore, _config_from_toml

__all__ = [
    "FORMAT",
    "LEG_NAMES",
    "Episode",
    "Policy",
    "ServoLimits",
    "load",
    "record",
]

#: The file format's name and version (``meta["format"]``).
FORMAT = "hexapod_gym.episode/1"
#: Legs 1-6, clockwise from above from the right front; tripods {1, 3, 5} and {2, 4, 6}.
LEG_NAMES = ("1 RF", "2 RM", "3 RR", "4 LR", "5 LM", "6 LF")
#: A policy: the observation (float32 [obs_dim]) to an action (action_dim numbers).
Policy = Callable[[NDArray[np.float32]], Any]
#: Keyframe spacing in steps: seeking replays at most this many steps less one.
KEYFRAME_EVERY = 25
#: JPEG quality of the stored frames (about 25 KB a 640 x 480 frame).
JPEG_QUALITY = 85

_SERIES_1D = ("t", "reward", "height", "command_speed", "speed", "distance", "success")
_SERIES_2D = {
    "joint_angles": 18,
    "joint_velocities": 18,
    "joint_torques": 18,
    "foot_contacts": 6,
    "foot_forces": 6,
    "pose": 6,
}


@dataclasses.dataclass(frozen=True)
class ServoLimits:
    """The servo's torque-speed line and the speed cap (``configs/robot.toml``'s ``[servo]``)."""

    #: Stall torque in N m (the line's value at rest).
    stall_torque_nm: float
    #: No-load speed in rad/s (where the line reaches zero torque).
    no_load_speed_rad_s: float
    #: The speed cap in rad/s: the no-load speed x (1 + overspeed margin).
    cap_rad_s: float

    @classmethod
    def of(cls, config: Config) -> ServoLimits:
        """The limits of ``config``'s robot."""
        servo = config.to_dict()["robot"]["servo"]
        no_load = float(servo["speed_limit_rad_s"])
        return cls(
            stall_torque_nm=float(servo["torque_limit_nm"]),
            no_load_speed_rad_s=no_load,
            cap_rad_s=no_load * (1.0 + float(servo["overspeed_margin"])),
        )


@dataclasses.dataclass
class Episode:
    """A recorded episode (see the module docs for its series)."""

    #: JSON-able facts: task, seed, dt, steps, servo limits, config TOML, camera...
    meta: dict[str, Any]
    #: The series by name, each with ``steps + 1`` rows.
    series: dict[str, NDArray[Any]]
    #: float32 [steps, action_dim].
    actions: NDArray[np.float32]
    #: Saved states at steps 0, ``keyframe_every``, ... (empty: no replay).
    keyframes: list[bytes] = dataclasses.field(default_factory=list)
    #: JPEG bytes of each index's picture (empty: none stored).
    frames: list[bytes] = dataclasses.field(default_factory=list)

    @property
    def steps(self) -> int:
        """Steps taken (the last index)."""
        return len(self.actions)

    @property
    def dt(self) -> float:
        """Control period in s."""
        return float(self.meta["dt"])

    @property
    def servo(self) -> ServoLimits:
        """The servo's limits of the recorded robot."""
        return ServoLimits(**self.meta["servo"])

    @property
    def has_torques(self) -> bool:
        """Whether the servos' torques were recorded (the binding exposes them)."""
        return bool(np.isfinite(self.series["joint_torques"]).any())

    def config(self) -> Config:
        """The recorded configuration, rebuilt from its TOML text."""
        return _config_from_toml(self.meta["config_toml"])

    def save(self, path: str | Path) -> Path:
        """Writes the episode as a compressed ``.npz`` (see the module docs); returns the path."""
        path = Path(path)
        arrays: dict[str, Any] = {f"series_{k}": v for k, v in self.series.items()}
        arrays["actions"] = self.actions
        for name, blobs in (("keyframes", self.keyframes), ("frames", self.frames)):
            arrays[name], arrays[f"{name}_offsets"] = _pack(blobs)
        arrays["meta"] = np.frombuffer(json.dumps(self.meta).encode(), dtype=np.uint8)
        with path.open("wb") as f:
            np.savez_compressed(f, **arrays)
        return path

    def frame_jpeg(self, index: int) -> bytes:
        """The stored JPEG of ``index`` (IndexError without stored frames)."""
        return self.frames[index]

    def stored_frame(self, index: int) -> NDArray[np.uint8]:
        """The stored picture of ``index`` as uint8 [height, width, 3]."""
        from PIL import Image

        with Image.open(io.BytesIO(self.frames[index])) as image:
            return np.asarray(image.convert("RGB"))


def load(path: str | Path) -> Episode:
    """Reads an episode written by :meth:`Episode.save`.

    Raises:
        ValueError: not an episode file, or another format version.
    """
    with np.load(Path(path), allow_pickle=False) as data:
        if "meta" not in data.files:
            raise ValueError(f"{path}: not a hexapod_gym episode (no 'meta')")
        meta = json.loads(data["meta"].tobytes().decode())
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
        series = {k[len("series_") :]: data[k] for k in data.files if k.startswith("series_")}
        return Episode(
            meta=meta,
            series=series,
            actions=data["actions"],
            keyframes=_unpack(data["keyframes"], data["keyframes_offsets"]),
            frames=_unpack(data["frames"], data["frames_offsets"]),
        )


def record(
    env: Any,
    policy: Policy | None = None,
    *,
    seed: int | None = 0,
    max_steps: int | None = None,
    frames: bool = False,
    camera: dict[str, Any] | None = None,
    keyframe_every: int = KEYFRAME_EVERY,
    description: str = "zero action (the paper's gait)",
    progress: Callable[[int, int], None] | None = None,
) -> Episode:
    """Runs one episode of ``env`` (a :class:`~hexapod_gym.HexapodEnv`) and records it.

    Args:
        env: the environment (``gymnasium.make``'s wrappers are looked through).
        policy: observation -> action; None: the zero action, the paper's gait.
        seed: the reset's seed.
        max_steps: stop after this many steps if the episode has not ended.
        frames: also store each index's picture as a JPEG (for a file opened
            without the simulator; about 10 ms a frame at 640 x 480).
        camera: the stored frames' camera (``camera_config`` keys, plus
            ``width_px``/``height_px``; default 640 x 480, the renderer's camera).
        keyframe_every: steps between saved states (the replay's keyframes).
        description: what ``policy`` is, kept in ``meta["policy"]``.
        progress: called with (steps done, steps at most) every 100 steps.
    """
    base = env.unwrapped
    config: Config = base.config
    obs, info = base.reset(seed=seed)
    limit = (
        config.max_episode_steps if max_steps is None else min(max_steps, config.max_episode_steps)
    )
    slices = base.obs_slices
    command = base.obs_names.index("command_forward_speed")
    torques = getattr(base._live_core(), "joint_torques", None)
    rows: list[dict[str, Any]] = []
    actions: list[NDArray[np.float32]] = []
    keyframes: list[bytes] = []
    jpegs: list[bytes] = []
    renderer = Renderer(base._live_core(), camera) if frames else None
    zero = np.zeros(config.action_dim, dtype=np.float32)
    terminated = truncated = False
    reward = 0.0
    step = 0
    while True:
        if step % keyframe_every == 0:
            keyframes.append(base.get_state())
        rows.append(_row(obs, info, reward, slices, command, torques))
        if renderer is not None:
            jpegs.append(_jpeg(renderer.render(0)))
        if terminated or truncated or step >= limit:
            break
        action = zero if policy is None else np.asarray(policy(obs), dtype=np.float32)
        actions.append(action.reshape(config.action_dim).copy())
        obs, reward, terminated, truncated, info = base.step(action)
        step += 1
        if progress is not None and step % 100 == 0:
            progress(step, limit)
    series = _stack(rows, config.dt)
    meta = {
        "format": FORMAT,
        "task": config.task,
        "seed": seed,
        "dt": config.dt,
        "steps": step,
        "action_dim": config.action_dim,
        "policy": description,
        "terminated": bool(terminated),
        "truncated": bool(truncated),
        "is_success": bool(info.get("is_success", info.get("success", 0.0) > 0.5)),
        "return": float(series["reward"].sum()),
        "keyframe_every": keyframe_every,
        "servo": dataclasses.asdict(ServoLimits.of(config)),
        "reward_terms": list(REWARD_TERMS),
        "legs": list(LEG_NAMES),
        "camera": None if renderer is None else renderer.camera,
        "package_version": _version(),
        "config_toml": config.__reduce__()[1][0],
    }
    return Episode(
        meta=meta,
        series=series,
        actions=np.asarray(actions, dtype=np.float32).reshape(step, config.action_dim),
        keyframes=keyframes,
        frames=jpegs,
    )


class Replay:
    """Puts a private core at any index of ``episode`` by its keyframes and actions.

    Raises:
        StateError: the episode's keyframes do not restore here (another package
            version or configuration; a ValueError).
        ValueError: the episode has no keyframes.
    """

    def __init__(self, episode: Episode):
        if not episode.keyframes:
            raise ValueError("the episode has no keyframes: replay needs saved states")
        self.episode = episode
        self.core = VecCore(episode.config(), 1, 1, 0, "NextStep")
        self._every = int(episode.meta["keyframe_every"])
        self.core.set_state([0], [episode.keyframes[0]])
        self.index = 0

    def seek(self, index: int) -> None:
        """Moves the core to ``index`` (0 .. steps): forward by the actions, else a keyframe."""
        index = max(0, min(int(index), self.episode.steps))
        if not self.index <= index < self.index + self._every:
            key = index // self._every
            self.core.set_state([0], [self.episode.keyframes[key]])
            self.index = key * self._every
        while self.index < index:
            self.core.step(self.episode.actions[self.index].reshape(1, -1))
            self.index += 1


def _row(
    obs: NDArray[np.float32],
    info: dict[str, Any],
    reward: float,
    slices: dict[str, slice],
    command: int,
    torques: Callable[[], NDArray[Any]] | None,
) -> dict[str, Any]:
    row: dict[str, Any] = {
        "reward": float(reward),
        "joint_angles": obs[slices["joint_angles"]],
        "joint_velocities": obs[slices["joint_velocities"]],
        "joint_torques": np.full(18, np.nan) if torques is None else np.asarray(torques())[0],
        "foot_contacts": obs[slices["foot_contacts"]],
        "foot_forces": np.asarray(info.get("foot_forces", np.zeros(6)), dtype=np.float32),
        "pose": [info[k] for k in ("x_position", "y_position", "z_position", "roll", "pitch")]
        + [info["yaw"]],
        "height": float(obs[slices["height"]][0]),
        "command_speed": float(obs[command]),
        "speed": float(info["speed"]),
        "distance": float(info["distance"]),
        "success": float(info["success"]),
    }
    for term in REWARD_TERMS:
        row[f"reward_{term}"] = float(info.get(f"reward_{term}", 0.0))
    return row


def _stack(rows: Sequence[dict[str, Any]], dt: float) -> dict[str, NDArray[Any]]:
    series: dict[str, NDArray[Any]] = {"t": np.arange(len(rows), dtype=np.float64) * dt}
    for name in (*_SERIES_1D[1:], *(f"reward_{t}" for t in REWARD_TERMS)):
        series[name] = np.array([row[name] for row in rows], dtype=np.float64)
    for name, width in _SERIES_2D.items():
        series[name] = np.array([row[name] for row in rows], dtype=np.float64).reshape(-1, width)
    return series


def _jpeg(frame: NDArray[np.uint8]) -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(frame).save(buffer, format="JPEG", quality=JPEG_QUALITY)
    return buffer.getvalue()


def _pack(blobs: Sequence[bytes]) -> tuple[NDArray[np.uint8], NDArray[np.int64]]:
    offsets = np.cumsum([0, *(len(b) for b in blobs)], dtype=np.int64)
    return np.frombuffer(b"".join(blobs), dtype=np.uint8), offsets


def _unpack(data: NDArray[np.uint8], offsets: NDArray[np.int64]) -> list[bytes]:
    raw = data.tobytes()
    return [raw[offsets[i] : offsets[i + 1]] for i in range(len(offsets) - 1)]


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("hexapod_gym")
    except PackageNotFoundError:
        return "unknown"
