"""What the three faces share: constructor arguments, config views, spaces, checks.

Nothing here simulates anything, and nothing here builds infos: the core's
:class:`~hexapod_gym._core.Batch` and :class:`~hexapod_gym._core.VecCore` hand
them out as dicts or columns, keys :data:`INFO_KEYS`, and seed each environment.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from numpy.typing import NDArray

from hexapod_gym._core import SHORTHANDS, ActionError, Config, Renderer, VecCore

#: The render modes of HexapodEnv and HexapodVectorEnv: frames as uint8 [height, width, 3]
#: arrays, or "human": the frames served live to a browser page on 127.0.0.1 (no window,
#: no display: ``hexapod_gym.view.live``; needs the ``viewer`` extra).
RENDER_MODES = ("rgb_array", "human")
#: The SB3 face's: SB3's own "human" opens an OpenCV window, which needs a display.
SB3_RENDER_MODES = ("rgb_array",)
#: Default image size in pixels, as Gymnasium's MuJoCo environments.
DEFAULT_WIDTH = 640
DEFAULT_HEIGHT = 480

#: The real-number dtype kinds accepted for actions (float, signed, unsigned int).
_REAL_KINDS = "fiu"


@dataclasses.dataclass(frozen=True)
class FaceArgs:
    """The constructor arguments of every face; each face takes those its API has.

    Built from a face's ``__init__`` locals by :meth:`of_call`, which is also what
    pickling replays: a face is rebuilt from the arguments it was made with (a
    drawn seed included), at its first state.
    """

    task: str = "straight"
    num_envs: int = 1
    num_threads: int = 0
    seed: int = 0  # a face given seed=None gets a drawn one (of_call)
    max_episode_steps: int | None = None
    #: The core's "SameStep" or "NextStep", or Gymnasium's AutoresetMode of that value.
    autoreset_mode: Any = "SameStep"
    render_mode: str | None = None
    width: int = DEFAULT_WIDTH
    height: int = DEFAULT_HEIGHT
    camera_config: Mapping[str, Any] | None = None
    #: The human mode's TCP port on 127.0.0.1 (None: a free one).
    human_port: int | None = None
    #: The environments the human mode's page shows (None: environment 0).
    human_envs: Any = None
    overrides: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    #: The names the face's signature has, in order (what pickling passes back).
    given: tuple[str, ...] = ()

    @classmethod
    def of_call(cls, call: Mapping[str, Any], **fixed: Any) -> FaceArgs:
        """The arguments of a face's ``__init__``, from its ``locals()``.

        ``fixed`` gives those its API does not take; a ``seed=None`` is drawn here, once.
        The shorthand keywords (``duration_s``, ``action_mode``... :data:`SHORTHANDS`)
        that are not None become overrides, before the dotted ones; the core
        resolves both, and rejects a leaf set twice.
        """
        names = [f.name for f in dataclasses.fields(cls) if f.name not in ("overrides", "given")]
        given = tuple(name for name in call if name in names)
        values = {name: call[name] for name in given}
        if "seed" in given and values["seed"] is None:
            values["seed"] = fresh_seed()
        chosen = {name: call[name] for name in SHORTHANDS if call.get(name) is not None}
        overrides = {**chosen, **(call.get("overrides") or {})}
        return cls(**values, **fixed, overrides=overrides, given=given)

    def pickled(self) -> dict[str, Any]:
        """The keyword arguments that rebuild the face: what it was given, then overrides."""
        return {**{name: getattr(self, name) for name in self.given}, **self.overrides}


class CoreFace:
    """What the three faces share over one :class:`VecCore`.

    Building it from :class:`FaceArgs`, read-only views of the config, fault counters.
    """

    _config: Config
    _core: VecCore | None  # None once the face is closed
    _renderer: Renderer | None
    _human: Any = None  # hexapod_gym.view.live.HumanView, made on the first human render
    _args: FaceArgs

    def _open(self, args: FaceArgs, render_modes: Sequence[str] = RENDER_MODES) -> None:
        """Checks ``args``, builds the config, the core and the renderer."""
        check_render_mode(args.render_mode, render_modes)
        if args.render_mode == "human":
            check_human_mode(args)
        self._args = args
        config = make_config(args.task, args.overrides)
        self._config = limit_episode_steps(config, args.max_episode_steps)
        mode = str(getattr(args.autoreset_mode, "value", args.autoreset_mode))
        self._core = VecCore(self._config, args.num_envs, args.num_threads, args.seed, mode)
        self._renderer = make_renderer(
            self._core, args.render_mode, args.width, args.height, args.camera_config
        )
        EzPickle.__init__(self, **args.pickled())  # type: ignore[arg-type]
        self.render_mode = args.render_mode

    def _close_core(self) -> None:
        self._core = None
        self._renderer = None
        if self._human is not None:
            self._human.close()
            self._human = None

    def _render_human(self, indices: Sequence[int], status: Callable[[], str]) -> None:
        """Human mode: serves the page on the first call, then shows the state on open pages.

        ``status`` makes the line under the picture (called only while a page is open).
        """
        if self._human is None:
            from hexapod_gym.view.live import HumanView

            args = self._args
            self._human = HumanView(
                self._live_core(),
                indices,
                args.width,
                args.height,
                dict(args.camera_config or {}),
                fps=render_fps(self._config),
                port=args.human_port,
                title=f"hexapod_gym: {self._config.task}",
            )
        self._human.show(status)

    def __getstate__(self) -> dict[str, Any]:
        """The constructor arguments (EzPickle's) and the whole state of every environment.

        ``pickle`` and ``copy.deepcopy`` therefore give an environment at the same
        state, in this process or another (a closed one pickles its arguments only).
        """
        state: dict[str, Any] = EzPickle.__getstate__(self)  # type: ignore[arg-type]
        if self._core is not None:
            state["_hexapod_states"] = self._core.get_state(list(range(self._core.num_envs)))
            state["_hexapod_face"] = self._face_state()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Rebuilds the face from its arguments, then restores the saved states."""
        state = dict(state)
        saved = state.pop("_hexapod_states", None)
        face = state.pop("_hexapod_face", None)
        EzPickle.__setstate__(self, state)  # type: ignore[arg-type]
        if saved is not None:
            self._live_core().set_state(list(range(len(saved))), saved)
            self._restore_face_state(face or {})

    def _face_state(self) -> dict[str, Any]:
        """What the Python face keeps beside the core's states (nothing by default)."""
        return {}

    def _restore_face_state(self, face: dict[str, Any]) -> None:
        """Puts back what :meth:`_face_state` saved."""

    @property
    def task(self) -> str:
        """The kind of task, its file's ``task``: ``straight``, ``turn``, ``stairs``, ``course``."""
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

    @property
    def num_threads(self) -> int:
        """Threads of the Rust pool."""
        return self._live_core().num_threads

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

    def set_difficulty(self, levels: float | Sequence[float]) -> None:
        """Sets the curriculum level, in [0, 1], of the episodes from each next reset.

        One level for all environments, or one per environment; an autoreset is a
        reset too. Each per-episode draw of the task's ranges is moved toward its easy end: 0 gives
        the easy end (the stairs' lowest rise, fewest steps and longest tread, the
        course's configured road and a right-angled corner, nominal friction, mass and
        motor strength, no slope, no pushes), 1 (the default) the whole range. The
        draws themselves are made at every level, so level 1 gives the episodes a run
        without a curriculum gives. ``info["difficulty"]`` is the level an episode was
        drawn at. With ``task.curriculum.enabled`` a level set here wins over the
        curriculum's rule for the episode in flight: the next episode is drawn at it
        however this one ends, and the rule moves it from there on. A level outside
        [0, 1] or a list of the wrong length raises ``ValueError`` and changes no level.
        """
        core = self._live_core()
        values = np.asarray(levels, dtype=np.float64)
        if values.ndim == 0:
            values = np.full(core.num_envs, float(values))
        if values.shape != (core.num_envs,):
            raise ValueError(
                f"difficulty: expected one level or {core.num_envs} (one per environment), "
                f"got shape {values.shape}"
            )
        core.set_difficulty(values.tolist())

    @property
    def difficulty(self) -> NDArray[np.float64]:
        """Each environment's curriculum level for its coming episodes ([N])."""
        return self._live_core().difficulty()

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


def action_space(config: Config) -> spaces.Box:
    """The action space of one environment: Box(-1, 1, (config.action_dim,), float32).

    18 joint actions; 22 with gait modulation (``task.action.modulation.enabled``).
    """
    return spaces.Box(low=-1.0, high=1.0, shape=(config.action_dim,), dtype=np.float32)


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


def check_state(state: Any, what: str = "state") -> bytes:
    """``state`` if it is ``bytes`` (a ``bytearray`` is copied to bytes), as ``get_state`` returns.

    Raises:
        TypeError: anything else (a str, a list of ints, a numpy array...).
    """
    if not isinstance(state, bytes | bytearray):
        raise TypeError(f"{what} must be bytes (from get_state()), got {type(state).__name__}")
    return state if isinstance(state, bytes) else bytes(state)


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
    if render_mode != "rgb_array":  # human mode draws with renderers of its own
        Renderer.check_camera(camera)
        return None
    return Renderer(core, camera)


def check_render_mode(render_mode: str | None, modes: Sequence[str] = RENDER_MODES) -> None:
    """Rejects a render mode other than None and those of ``modes``."""
    if render_mode is not None and render_mode not in modes:
        hint = (
            " (SB3's 'human' opens an OpenCV window; for a browser page use "
            "HexapodEnv or HexapodVectorEnv with render_mode='human')"
            if render_mode == "human"
            else ""
        )
        raise ValueError(
            f"render_mode {render_mode!r} is not supported: the render modes are "
            f"{list(modes)}{hint}"
        )


def check_human_mode(args: FaceArgs) -> None:
    """Checks what human mode needs: the ``viewer`` extra (Bokeh, Pillow) and a valid port.

    Raises:
        gymnasium.error.DependencyNotInstalled: Bokeh or Pillow is missing.
        TypeError: ``human_port`` is not None or an int.
        ValueError: ``human_port`` is outside [0, 65535].
    """
    import importlib.util

    from gymnasium.error import DependencyNotInstalled

    missing = [m for m in ("bokeh", "PIL") if importlib.util.find_spec(m) is None]
    if missing:
        raise DependencyNotInstalled(
            f"render_mode='human' serves a page with Bokeh and Pillow ({', '.join(missing)} "
            "missing): pip install 'hexapod_gym[viewer]'"
        )
    port = args.human_port
    if port is not None:
        if isinstance(port, bool) or not isinstance(port, int | np.integer):
            raise TypeError(f"human_port must be None or an int, got {type(port).__name__}")
        if not 0 <= int(port) <= 65535:
            raise ValueError(f"human_port must be in [0, 65535] (got {port})")
