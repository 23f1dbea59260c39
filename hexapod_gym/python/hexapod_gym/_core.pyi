# Hand-written stub of the Rust extension module (hexapod_gym/src/); `make lint`
# checks it against the built module with `python -m mypy.stubtest hexapod_gym._core`.

from collections.abc import Sequence
from typing import Any, Final, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ACTION_DIM",
    "INFO_KEYS",
    "METRICS",
    "POSE_DIM",
    "REWARD_TERMS",
    "START_INFO_KEYS",
    "TASKS",
    "ActionError",
    "Batch",
    "Config",
    "ConfigError",
    "ConfigReadError",
    "EnvPanicError",
    "HexapodError",
    "Renderer",
    "UnknownKeyError",
    "VecCore",
    "__version__",
    "_config_from_toml",
]

__version__: Final[str]
#: Actions per environment: 6 legs x (alpha, beta, gamma).
ACTION_DIM: Final[int]
#: Entries of ``Batch.pose``: x, y, z (m, world), roll, pitch, yaw (rad).
POSE_DIM: Final[int]
#: Reward terms, in the order of ``Batch.terms``; ``info["reward_<term>"]``.
REWARD_TERMS: Final[list[str]]
#: Task metrics, in the order of ``Batch.metrics``; ``info["<metric>"]``.
METRICS: Final[list[str]]
#: Every info key of a step, in order: the pose (x_position, y_position, z_position,
#: roll, pitch; the yaw is the ``yaw`` metric), ``reward_<term>``, the metrics, then
#: ``physics_error`` (bool), ``action_clipped`` (int) and ``foot_forces`` (array of 6, N).
INFO_KEYS: Final[tuple[str, ...]]
#: The info keys of an episode's start (a reset): the pose and the metrics.
START_INFO_KEYS: Final[tuple[str, ...]]
#: The task names, in the order of the paper's Table 2.
TASKS: Final[list[str]]

class HexapodError(Exception):
    """Base class of every error hexapod_gym raises about its input."""

class ConfigError(HexapodError, ValueError):
    """A configuration value is out of range, of the wrong type, or inconsistent."""

class ActionError(HexapodError, ValueError):
    """An action batch was rejected (wrong size, a non-finite entry) before anything moved."""

class UnknownKeyError(HexapodError, TypeError):
    """An override named a key that is not in the configuration; lists the valid keys."""

class ConfigReadError(HexapodError, OSError):
    """A configuration file could not be read."""

class EnvPanicError(HexapodError, RuntimeError):
    """A Rust panic inside one environment's step, caught; names the environment's index."""

def _config_from_toml(text: str) -> Config:
    """A ``Config`` from its pickled TOML text (what ``Config.__reduce__`` returns)."""

@final
class Config:
    """A task's configuration: the shipped robot and task, with overrides applied.

    Arguments:
        task: "straight", "turn", "stairs" or "course".
        overrides: config key -> value; a key is a full dotted path
            ("task.terrain.step_rise_m") or a field name that occurs once ("step_rise_m").

    Raises:
        ConfigError: unknown task, wrong value type or value out of range (a ValueError).
        UnknownKeyError: a key that is not a config key (a TypeError).
        TypeError: a value that is not a bool, int, float, str or a list of them.
    """

    def __new__(cls, task: str = "straight", overrides: dict[str, Any] | None = None) -> Config: ...
    def with_overrides(self, overrides: dict[str, Any]) -> Config:
        """A copy with ``overrides`` applied (same rules as the constructor)."""
    @property
    def task(self) -> str:
        """The task's name."""
    @property
    def dt(self) -> float:
        """Control period in s."""
    @property
    def max_episode_steps(self) -> int:
        """Control steps per episode before truncation."""
    @property
    def action_mode(self) -> str:
        """ "joint_residual", "foot_residual" or "joint_absolute"."""
    @property
    def obs_dim(self) -> int:
        """Length of one observation."""
    @property
    def obs_names(self) -> list[str]:
        """The name of every observation entry, in order."""
    @property
    def obs_groups(self) -> list[tuple[str, int, int, str]]:
        """The observation's groups in order, as (name, start, stop, unit)."""
    def override_keys(self) -> list[str]:
        """Every key an override may name, as full dotted paths, sorted."""
    def to_dict(self) -> dict[str, Any]:
        """Every value as nested dicts: {"robot": {...}, "task": {...}}."""
    def __eq__(self, value: object, /) -> bool: ...
    def __copy__(self) -> Config:
        """Immutable: the same object."""
    def __deepcopy__(self, _memo: Any) -> Config:
        """Immutable: the same object."""

@final
class Batch:
    """The results of one ``VecCore.step``, row ``i`` for environment ``i``.

    Where an episode ended, the core has already reset that environment: ``obs``
    is the new episode's first observation, ``terminal_obs`` the ended one's last.
    """

    @property
    def obs(self) -> NDArray[np.float32]:
        """Observations [N, obs_dim]."""
    @property
    def rewards(self) -> NDArray[np.float32]:
        """Rewards [N]."""
    @property
    def terminated(self) -> NDArray[np.bool_]:
        """The episode reached a terminal state: a fall or body contact, or a held success [N]."""
    @property
    def truncated(self) -> NDArray[np.bool_]:
        """The episode was cut short: the task's duration, or a physics fault [N]."""
    @property
    def physics_error(self) -> NDArray[np.bool_]:
        """A physics fault ended the episode (implies truncated) [N]: a non-finite or
        unphysical state (e.g. the body faster than 5 m/s), or a non-finite
        observation or reward. That step reports the last sound observation, pose
        and foot forces, and reward 0."""
    @property
    def action_clipped(self) -> NDArray[np.uint32]:
        """Entries of this step's action outside [-1, 1], clipped [N]."""
    @property
    def terms(self) -> NDArray[np.float32]:
        """Weighted reward terms [N, len(REWARD_TERMS)]."""
    @property
    def metrics(self) -> NDArray[np.float32]:
        """Task metrics [N, len(METRICS)]."""
    @property
    def pose(self) -> NDArray[np.float32]:
        """Body pose [N, 6]: x, y, z (m), roll, pitch, yaw (rad)."""
    @property
    def foot_forces(self) -> NDArray[np.float32]:
        """Normal force on each foot, legs 1-6, N [N, 6]."""
    @property
    def terminal_obs(self) -> NDArray[np.float32]:
        """Last observation of the episode that ended [N, obs_dim] (valid where ended)."""
    @property
    def episode_return(self) -> NDArray[np.float32]:
        """Return of the episode that ended [N] (valid where ended)."""
    @property
    def episode_length(self) -> NDArray[np.uint32]:
        """Length in steps of the episode that ended [N] (valid where ended)."""
    @property
    def started(self) -> NDArray[np.bool_]:
        """NextStep: this step started the next episode instead (action ignored) [N]."""
    @property
    def is_success(self) -> NDArray[np.bool_]:
        """The success metric is set; where an episode ended, it succeeded [N]."""
    def info(self) -> dict[str, NDArray[Any]]:
        """The step's info as columns ``{key: [N] or [N, 6]}``, keys ``INFO_KEYS``."""
    def info_rows(self) -> list[dict[str, Any]]:
        """The step's info as one dict per environment, keys ``INFO_KEYS``."""

@final
class VecCore:
    """``num_envs`` hexapods of one configuration, stepped in parallel (GIL released).

    Arguments:
        config: the configuration.
        num_envs: number of environments (>= 1).
        num_threads: threads of the pool; 0 means one per core.
        seed: environment ``i`` is seeded with ``seed + i``.
        autoreset_mode: ``"SameStep"`` (an ended episode restarts in the step that
            ends it; ``Batch.terminal_obs`` keeps its last observation) or
            ``"NextStep"`` (in that environment's next step, which ignores its action).
    """

    def __new__(
        cls,
        config: Config,
        num_envs: int = 1,
        num_threads: int = 0,
        seed: int = 0,
        autoreset_mode: str = "SameStep",
    ) -> VecCore: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int: ...
    @property
    def autoreset_mode(self) -> str:
        """``"SameStep"`` or ``"NextStep"``."""
    @property
    def obs_dim(self) -> int: ...
    @property
    def config(self) -> Config: ...
    def reset(self, seed: int | Sequence[int | None] | None = None) -> NDArray[np.float32]:
        """Resets every environment; first observations.

        ``seed``: one (environment ``i`` reseeded with ``seed + i``), one or None per
        environment, or None; the first reset without one, before any step, keeps
        the episodes construction started.
        """
    def reset_where(self, mask: Sequence[bool], seed: int | None = None) -> NDArray[np.float32]:
        """Resets where ``mask`` is true; every environment's current observation."""
    def step(self, actions: NDArray[np.float32]) -> Batch:
        """One batch step with C-contiguous float32 ``actions`` of shape (num_envs, 18).

        Raises:
            ActionError: wrong shape, not C-contiguous, or a non-finite entry (a
                ValueError; nothing is stepped).
            TypeError: not a numpy array, or not float32.
            EnvPanicError: a Rust panic inside one environment (a RuntimeError), named
                by its index; it was reset, the others took the step.
        """
    def observations(self) -> NDArray[np.float32]:
        """Every environment's current observation [N, obs_dim]."""
    def current_pose(self) -> NDArray[np.float32]:
        """Every environment's current pose [N, 6] (after an autoreset: the new start)."""
    def current_metrics(self) -> NDArray[np.float32]:
        """Every environment's current metrics [N, len(METRICS)]."""
    def start_info(self) -> dict[str, NDArray[np.float32]]:
        """The current states as episode starts' infos, columns ``{key: [N]}``."""
    def start_info_rows(self) -> list[dict[str, float]]:
        """The current states as episode starts' infos, one dict per environment."""
    def episode_steps(self) -> NDArray[np.uint32]:
        """Control steps taken in each environment's current episode [N]."""
    def physics_error_counts(self) -> NDArray[np.uint64]:
        """Physics faults of each environment since the core was built [N]."""
    def panic_counts(self) -> NDArray[np.uint64]:
        """Panics caught in each environment since the core was built [N]."""
    def _corrupt_state(self, index: int) -> None:
        """Test hook: corrupts environment ``index``'s physics state."""
    def _panic_at_next_step(self, index: int) -> None:
        """Test hook: environment ``index`` panics at its next step."""

@final
class Renderer:
    """Draws the environments of one ``VecCore`` from a camera that follows the body.

    Rendering is a pure function of the state: it never changes the simulation.

    Arguments:
        core: the environments to draw.
        camera: CameraConfig fields -> values (``distance_m``, ``azimuth_rad``,
            ``elevation_rad``, ``vertical_fov_rad``, ``width_px``, ``height_px``);
            missing ones keep their defaults (1 m, 45 deg, 30 deg down, 45 deg, 640 x 480).

    Raises:
        UnknownKeyError: a key that is not a camera field; lists them (a TypeError).
        ConfigError: a value of the wrong type or out of range, naming the field (a ValueError).
        TypeError: a value that is not a bool, int, float or str.
    """

    def __new__(cls, core: VecCore, camera: dict[str, Any] | None = None) -> Renderer: ...
    @staticmethod
    def check_camera(camera: dict[str, Any] | None = None) -> None:
        """Checks ``camera`` as the constructor would, without making a renderer."""
    @property
    def width(self) -> int:
        """Image width in pixels."""
    @property
    def height(self) -> int:
        """Image height in pixels."""
    @property
    def camera(self) -> dict[str, Any]:
        """The camera settings as a dict of CameraConfig fields."""
    @property
    def core(self) -> VecCore:
        """The environments this renderer draws."""
    def render(self, index: int = 0, out: NDArray[np.uint8] | None = None) -> NDArray[np.uint8]:
        """Draws environment ``index`` now; uint8 [height, width, 3] (``out`` if given).

        The GIL is released while drawing.

        Raises:
            IndexError: ``index`` is not an environment of the core.
            TypeError: ``out`` is not a uint8 numpy array.
            ValueError: ``out`` has the wrong shape, or is not C-contiguous and writeable.
        """
    def project(
        self, point_m: tuple[float, float, float] | Sequence[float]
    ) -> tuple[float, float] | None:
        """Pixel (x right, y down) where world point ``point_m`` landed in the last frame.

        None if it was behind the camera; before any frame the camera aims at the origin.
        """
