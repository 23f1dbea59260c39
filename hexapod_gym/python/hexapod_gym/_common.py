"""What the three faces share: config, spaces, action conversion, info keys and rows.

Nothing here simulates anything: it turns Python arguments into a
:class:`~hexapod_gym._core.Config`, actions into the float32 ``[N, 18]`` array the
core takes, and the core's :class:`~hexapod_gym._core.Batch` into info entries.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from hexapod_gym._core import (
    ACTION_DIM,
    METRICS,
    REWARD_TERMS,
    ActionError,
    Config,
    Renderer,
    VecCore,
)

#: Info keys of the body pose, in the order of ``Batch.pose`` (the core's yaw is
#: replaced by the ``yaw`` metric: the same heading, unwrapped; see ``INFO_KEYS``).
POSE_KEYS = ("x_position", "y_position", "z_position", "roll", "pitch")
#: Info keys of the reward terms, in the order of ``Batch.terms``.
TERM_KEYS = tuple(f"reward_{term}" for term in REWARD_TERMS)
#: Info keys of the task metrics, in the order of ``Batch.metrics`` (``yaw`` included).
METRIC_KEYS = tuple(METRICS)
#: The float-valued info keys of a step, in order: pose, reward terms, metrics.
STEP_FLOAT_KEYS = POSE_KEYS + TERM_KEYS + METRIC_KEYS
#: The float-valued info keys of a reset: pose and metrics.
RESET_FLOAT_KEYS = POSE_KEYS + METRIC_KEYS
#: Every info key of a step: the float keys, then ``physics_error`` (bool),
#: ``action_clipped`` (int: entries of the action outside [-1, 1], clipped) and
#: ``foot_forces`` (float32 array of 6, N, legs 1-6).
INFO_KEYS = (*STEP_FLOAT_KEYS, "physics_error", "action_clipped", "foot_forces")
_SUCCESS = METRIC_KEYS.index("success")

#: The render modes of every face: frames as uint8 [height, width, 3] arrays. There
#: is no "human" mode: drawing to a window needs a display, which the machines
#: this runs on (CPU-only, headless) do not have.
RENDER_MODES = ("rgb_array",)
#: Default image size in pixels, as Gymnasium's MuJoCo environments.
DEFAULT_WIDTH = 640
DEFAULT_HEIGHT = 480

#: The real-number dtype kinds accepted for actions (float, signed, unsigned int).
_REAL_KINDS = "fiu"


class ConfigViews:
    """Read-only views of ``self._config``, the same on all three faces."""

    _config: Config

    @property
    def task(self) -> str:
        """The task's name."""
        return self._config.task

    @property
    def config(self) -> Config:
        """The configuration, overrides applied."""
        return self._config

    @property
    def dt(self) -> float:
        """Control period in s (the time one ``step`` simulates)."""
        return self._config.dt

    @property
    def max_episode_steps(self) -> int:
        """Steps per episode before truncation (``duration_s / dt``)."""
        return self._config.max_episode_steps

    @property
    def obs_names(self) -> tuple[str, ...]:
        """The name of every observation entry, in order."""
        return tuple(self._config.obs_names)

    @property
    def obs_slices(self) -> dict[str, slice]:
        """The observation's groups as slices of the last axis: ``obs[..., s["joint_angles"]]``."""
        return obs_slices(self._config)


class FaultCounts:
    """Fault counters of ``self._live_core()``, the same on all three faces."""

    _core: VecCore | None  # each face's core, None once the face is closed

    def _live_core(self) -> VecCore:
        if self._core is None:
            raise RuntimeError("the environment is closed")
        return self._core

    @property
    def physics_error_count(self) -> int:
        """Physics faults since construction, all environments together.

        Each is an episode that ended with ``info["physics_error"]`` (a non-finite
        or unphysical state, see ``HexapodEnv``'s Episode End); the environment
        was then reset.
        """
        return int(self._live_core().physics_error_counts().sum())

    @property
    def panic_count(self) -> int:
        """Rust panics caught since construction, all environments together.

        Each raised ``EnvPanicError`` from the step it happened in.
        """
        return int(self._live_core().panic_counts().sum())


def make_config(task: str, overrides: Mapping[str, Any]) -> Config:
    """The shipped configuration of ``task`` with keyword ``overrides`` applied.

    Raises:
        ConfigError: an unknown task, a value of the wrong type or out of range (a ValueError).
        UnknownKeyError: a key that is not a config key; lists the valid keys (a TypeError).
    """
    if not isinstance(task, str):
        raise TypeError(f"task must be a str (one of the task names), got {type(task).__name__}")
    return Config(task, dict(overrides) if overrides else None)


def action_space() -> spaces.Box:
    """The action space of one environment: Box(-1, 1, (18,), float32)."""
    return spaces.Box(low=-1.0, high=1.0, shape=(ACTION_DIM,), dtype=np.float32)


def observation_space(config: Config) -> spaces.Box:
    """The observation space of one environment: unbounded float32, ``config.obs_dim`` entries.

    The entries are velocities, angles and heights without physical bounds,
    so the Box is unbounded, as Gymnasium's MuJoCo environments are.
    """
    return spaces.Box(low=-np.inf, high=np.inf, shape=(config.obs_dim,), dtype=np.float32)


def obs_slices(config: Config) -> dict[str, slice]:
    """The observation's named groups as slices, e.g. ``obs[slices["joint_angles"]]``."""
    return {name: slice(start, stop) for name, start, stop, _ in config.obs_groups}


def as_actions(actions: Any, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """``actions`` as the C-contiguous float32 array of ``shape`` the core takes.

    A float32 C-contiguous array of the right shape passes through untouched.
    Anything else that numpy reads as real numbers (other float or integer
    dtypes, lists, tuples, non-contiguous arrays) is converted once; values
    too large for float32 become inf, which the core then rejects.

    Raises:
        TypeError: the values are not real numbers (bool, complex, str, object...).
        ActionError: the shape is not ``shape`` (a ValueError).
    """
    if (
        type(actions) is np.ndarray
        and actions.dtype == np.float32
        and actions.shape == shape
        and actions.flags.c_contiguous
    ):
        return actions
    try:
        array = np.asarray(actions)
    except (ValueError, TypeError) as e:
        raise ActionError(f"actions: expected an array of shape {shape}; {e}") from e
    if array.dtype.kind not in _REAL_KINDS:
        raise TypeError(
            f"actions: expected real numbers (float32, or another float or integer dtype), "
            f"got dtype {array.dtype}"
        )
    if array.shape != shape:
        raise ActionError(f"actions: expected shape {shape}, got {array.shape}")
    with np.errstate(over="ignore"):
        return np.ascontiguousarray(array, dtype=np.float32)


def episode_success(batch: Any) -> NDArray[np.bool_]:
    """Each environment's success flag after a step (the metric is 0.0 or 1.0).

    Every face reports it as ``info["is_success"]`` where an episode ends: the key
    SB3's ``Monitor``, ``VecMonitor`` and ``EvalCallback`` read.
    """
    return batch.metrics[:, _SUCCESS] == 1.0


def limit_episode_steps(config: Config, max_episode_steps: int | None) -> Config:
    """``config`` with its episodes cut to ``max_episode_steps`` if that is shorter.

    As ``gymnasium.make``'s ``TimeLimit`` does: the shorter of the two limits wins.

    Raises:
        ValueError: ``max_episode_steps`` < 1.
    """
    if max_episode_steps is None or max_episode_steps >= config.max_episode_steps:
        return config
    if max_episode_steps < 1:
        raise ValueError(f"max_episode_steps must be >= 1 (got {max_episode_steps})")
    return config.with_overrides({"task.duration_s": max_episode_steps * config.dt})


def float_table(pose: NDArray[np.float32], *parts: NDArray[np.float32]) -> NDArray[np.float32]:
    """Pose (without its yaw column) and ``parts`` side by side: one row per environment."""
    return np.concatenate((pose[:, :5], *parts), axis=1)


def step_infos(batch: Any) -> list[dict[str, Any]]:
    """One info dict per environment for a step, keys :data:`INFO_KEYS`."""
    table = float_table(batch.pose, batch.terms, batch.metrics).tolist()
    errors = batch.physics_error.tolist()
    clipped = batch.action_clipped.tolist()
    forces = batch.foot_forces
    infos = []
    for i, row in enumerate(table):
        info = dict(zip(STEP_FLOAT_KEYS, row, strict=True))
        info["physics_error"] = errors[i]
        info["action_clipped"] = clipped[i]
        info["foot_forces"] = forces[i]
        infos.append(info)
    return infos


def reset_infos(pose: NDArray[np.float32], metrics: NDArray[np.float32]) -> list[dict[str, Any]]:
    """One info dict per environment at an episode's start: pose and metrics."""
    return [
        dict(zip(RESET_FLOAT_KEYS, row, strict=True)) for row in float_table(pose, metrics).tolist()
    ]


def reset_core(core: VecCore, seeds: Sequence[int | None] | int | None) -> NDArray[np.float32]:
    """Resets every environment of ``core``; returns the first observations.

    ``seeds`` is one seed (environment ``i`` gets ``seed + i``, as the core
    does), ``None`` (no reseeding), or one seed or ``None`` per environment.
    """
    if seeds is None or isinstance(seeds, int | np.integer):
        return core.reset(None if seeds is None else int(seeds))
    given = [None if s is None else int(s) for s in seeds]
    if len(given) != core.num_envs:
        raise ValueError(f"seed: expected {core.num_envs} seeds, got {len(given)}")
    first = given[0]
    if first is not None and given == [first + i for i in range(len(given))]:
        return core.reset(first)
    # Environment i is reseeded with base + i: choose the base so that it gets s.
    obs = core.reset_where([s is None for s in given], None)
    for i, s in enumerate(given):
        if s is not None:
            mask = [j == i for j in range(core.num_envs)]
            obs = core.reset_where(mask, (s - i) % 2**64)
    return obs


def fresh_seed() -> int:
    """A seed from OS entropy, for ``seed=None``.

    Drawn once and kept, so that a pickled vector env is rebuilt with the seed it drew.
    """
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> 1)


def check_seed(seed: Any) -> None:
    """Rejects a seed that is not None or an int in [0, 2**64) (bool is not a seed).

    Raises:
        TypeError: not an int (numpy integers are ints here).
        ValueError: out of range.
    """
    if seed is None:
        return
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"seed must be None or an int in [0, 2**64), got {type(seed).__name__}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed must be in [0, 2**64) (got {seed})")


def check_no_options(options: Mapping[str, Any] | None, supported: Sequence[str] = ()) -> None:
    """Rejects reset options this environment does not understand."""
    unknown = sorted(set(options or {}) - set(supported))
    if unknown:
        valid = ", ".join(supported) if supported else "none"
        raise ValueError(f"reset options {unknown} are not supported (supported: {valid})")


def render_fps(config: Config) -> int:
    """Frames per second of a video with one frame per step: ``1 / dt``, rounded (25 at 0.04 s).

    An integer, as video writers (and ``RecordVideo``) expect; when ``1 / dt`` is not
    a whole number the video plays slightly off real time.
    """
    return max(1, round(1.0 / config.dt))


def make_renderer(
    core: VecCore,
    render_mode: str | None,
    width: int,
    height: int,
    camera_config: Mapping[str, Any] | None,
) -> Renderer | None:
    """The renderer of ``render_mode`` (None when rendering is off).

    The size and camera are checked either way: a bad value is an error when
    the env is made, not later when someone turns rendering on.

    Raises:
        ValueError: an unsupported render mode, ``width_px``/``height_px`` given in
            ``camera_config``, or a camera value out of range (naming the field).
        TypeError: ``width`` or ``height`` not an int, or an unknown camera key.
    """
    check_render_mode(render_mode)
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            hint = (
                " (the weight of the height reward term is the override 'task.reward.height')"
                if name == "height"
                else ""
            )
            raise TypeError(
                f"{name} is the image {name} in pixels and must be an int, "
                f"got {type(value).__name__}{hint}"
            )
    camera = dict(camera_config or {})
    for key in ("width_px", "height_px"):
        if key in camera:
            raise ValueError(
                f"camera_config: give the image size as width= and height=, not {key!r}"
            )
    camera["width_px"] = int(width)
    camera["height_px"] = int(height)
    if render_mode is None:
        Renderer.check_camera(camera)
        return None
    return Renderer(core, camera)


def check_render_mode(render_mode: str | None) -> None:
    """Rejects a render mode other than None and those of :data:`RENDER_MODES`."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(
            f"render_mode {render_mode!r} is not supported: the render modes are "
            f"{list(RENDER_MODES)} (no 'human' window: rendering is headless)"
        )
