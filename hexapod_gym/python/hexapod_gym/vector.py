"""N hexapods stepped in parallel in Rust, as a Gymnasium vector environment.

:class:`HexapodVectorEnv` is what ``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")`` returns for the ``hexapod_gym/*`` ids.
Each environment owns a rapier world; a rayon pool of ``num_threads`` threads
steps them while the GIL is released, and results come back as numpy arrays
with no per-environment Python objects.

Autoreset is ``AutoresetMode.NEXT_STEP`` by default, as for Gymnasium's own vector
envs (its vector wrappers such as ``NormalizeObservation`` and
``RecordEpisodeStatistics`` require it, and Ray RLlib's env runners assume it): the
step that ends an episode returns its last observation and info as any other step,
and that environment's next step ignores its action and starts the next episode
instead (reward 0, neither terminated nor truncated, the start's info: pose and
metrics).

``autoreset_mode=AutoresetMode.SAME_STEP`` (this class's default before 0.2.0) is
also supported: an environment whose episode ends is reset inside that same
``step``. The returned observation is then the new episode's first; the ended
episode's last observation is in ``infos["final_obs"]`` (an object array, ``None``
where nothing ended) and its step info in ``infos["final_info"]`` (a dict of
arrays), each with a boolean ``_final_obs`` / ``_final_info`` mask. At the top
level of ``infos`` an ended environment has its new episode's start info (pose and
metrics), as ``SyncVectorEnv`` does in this mode: the reward terms,
``physics_error`` and ``foot_forces`` of that step are in ``final_info`` and masked
out at the top. Each environment's episodes are the same in both modes, one step
apart, and equal ``SyncVectorEnv``'s in that mode. ``gymnasium.make_vec(id,
num_envs=N, vectorization_mode="vector_entry_point", autoreset_mode=...)`` passes the
mode through. (The SB3 face, ``hexapod_gym.sb3.HexapodVecEnv``, keeps SB3's own
convention: reset inside the step, the last observation in ``terminal_observation``.)

Every info key ``k`` comes with a boolean mask ``infos["_k"]`` saying which
environments have it. Keys and their meaning are those of
:class:`hexapod_gym.HexapodEnv`.

Environment ``i`` is seeded with ``seed + i``, so its trajectory equals that of
a :class:`~hexapod_gym.HexapodEnv` reset with ``seed + i``; results do not depend
on ``num_threads``.

Faults stay in their environment: a physics fault ends that episode with
``infos["final_info"]["physics_error"]`` and resets it (``physics_error_count``
counts them); a Rust panic inside one environment raises ``EnvPanicError``
naming its index, after that environment was reset and the others took the
step (their new observations: ``reset(options={"reset_mask": none_true})``
returns them, or simply ``reset()``). ``info["action_clipped"]`` counts the
entries of each environment's action that were outside [-1, 1] and clipped.

``get_state(indices)`` returns the whole state of each listed environment as
``bytes`` and ``set_state(indices, states)`` restores them, into any index of any
vector env of the same configuration (the others are untouched): see
``HexapodEnv``'s Saved states for what a state holds. Pickling or copying gives a
vector env at the same state (its constructor arguments, the drawn seed
included, then every environment's state), as for ``HexapodEnv``.

``render_mode="human"`` serves a page on 127.0.0.1 as ``HexapodEnv``'s does (see its
Rendering), showing environment ``human_envs`` (default 0), or several tiled in a
grid; ``reset`` and ``step`` show their states on it, nothing is drawn while no page
is open.

Do not wrap this in ``AsyncVectorEnv`` or SB3's ``SubprocVecEnv``: it is
already parallel, and a rayon pool does not survive ``fork()``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import EzPickle
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from hexapod_gym import _common
from hexapod_gym._common import CoreFace, FaceArgs
from hexapod_gym._core import START_INFO_KEYS, Batch, VecCore

__all__ = ["HexapodVectorEnv"]


class HexapodVectorEnv(CoreFace, VectorEnv, EzPickle):
    """``num_envs`` hexapods doing one task, stepped in parallel (see the module docs).

    Args:
        num_envs: number of environments (>= 1).
        task: a shipped task's name (one of ``hexapod_gym.TASKS``), or the path of a
            task file (``.toml``, read at run time; see ``configs/tasks/base.toml``).
        num_threads: threads of the Rust pool; 0 (default) means one per core.
        seed: environment ``i`` is seeded with ``seed + i``; ``None`` draws a seed.
        max_episode_steps: truncate episodes after at most this many steps
            (``make_vec`` passes the registered value); ``duration_s`` also applies
            and the shorter wins, as with ``gymnasium.make``'s ``TimeLimit``.
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default, Gymnasium's) or
            ``SAME_STEP`` (see the module docs); ``DISABLED`` is not supported.
        render_mode: ``None``, ``"rgb_array"`` (``render()`` returns one frame per
            environment) or ``"human"``: a live page on 127.0.0.1, as for
            :class:`~hexapod_gym.HexapodEnv`, of the environments ``human_envs``.
        width: image width in pixels (in human mode, of each environment shown).
        height: image height in pixels.
        camera_config: camera settings, as for :class:`~hexapod_gym.HexapodEnv`.
        human_port: the human mode's TCP port on 127.0.0.1; None picks a free one.
        human_envs: the environments the human mode's page shows: an index, or a
            list of indices tiled in a grid (at most 16); None: environment 0.
        duration_s, action_mode, reset_noise_scale, reward_weights,
        include_height_scan_in_observation, include_route_offset_in_observation,
        **overrides: the task's knobs and any config value by its full dotted path, as
            for :class:`~hexapod_gym.HexapodEnv`.

    Raises:
        ConfigError: unknown task, a value of the wrong type or out of range (a ValueError).
        UnknownKeyError: an override key that is not a config key (a TypeError).
        ValueError: an autoreset mode other than ``NEXT_STEP`` and ``SAME_STEP``.
    """

    metadata: dict[str, Any] = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": list(_common.RENDER_MODES),
        "render_fps": 25,
    }

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "straight",
        *,
        num_threads: int = 0,
        seed: int | None = None,
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        width: int = _common.DEFAULT_WIDTH,
        height: int = _common.DEFAULT_HEIGHT,
        camera_config: dict[str, Any] | None = None,
        human_port: int | None = None,
        human_envs: int | Sequence[int] | None = None,
        duration_s: float | None = None,
        action_mode: str | None = None,
        reset_noise_scale: float | None = None,
        reward_weights: Mapping[str, float] | None = None,
        include_height_scan_in_observation: bool | None = None,
        include_route_offset_in_observation: bool | None = None,
        **overrides: Any,
    ):
        args = FaceArgs.of_call(locals())
        mode = _autoreset_mode(autoreset_mode)
        self._open(dataclasses.replace(args, autoreset_mode=mode))
        self.num_envs = num_envs
        self.single_action_space = _common.action_space(self._config)
        self.single_observation_space = _common.observation_space(self._config)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.metadata = {
            **type(self).metadata,
            "autoreset_mode": mode,
            "render_fps": _common.render_fps(self._config),
        }
        self._action_shape = (num_envs, self._config.action_dim)
        self._human_envs = _human_envs(human_envs, num_envs)
        self._last_rewards = np.zeros(num_envs)

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets the environments; returns observations ``[N, obs_dim]`` and infos.

        Args:
            seed: one seed (environment ``i`` gets ``seed + i``), one per environment,
                or ``None`` (continue each environment's random stream; the first
                reset keeps the episodes the constructor's seed started).
            options: ``{"reset_mask": bool array [N]}`` resets only where the mask is
                true (Gymnasium's convention); no other option is supported.
        """
        for s in seed if isinstance(seed, list) else [seed]:
            _common.check_seed(s)
        super().reset(seed=seed[0] if isinstance(seed, list) else seed)
        _common.check_no_options(options, supported=("reset_mask",))
        core = self._live_core()
        mask = (options or {}).get("reset_mask")
        if mask is None:
            obs = core.reset(seed)
        else:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(
                    f"options['reset_mask']: expected a bool array of shape ({self.num_envs},), "
                    f"got dtype {mask.dtype} and shape {mask.shape}"
                )
            if isinstance(seed, list):
                raise ValueError("reset_mask takes one seed (environment i gets seed + i)")
            obs = core.reset_where(mask.tolist(), seed)
        if self.render_mode == "human":
            self.render()
        return obs, _with_masks(core.start_info(), np.ones(self.num_envs, dtype=np.bool_))

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict
    ]:
        """Steps every environment with ``actions`` ``[N, action_dim]``; autoreset: the module docs.

        Raises:
            ActionError: wrong shape, or a non-finite entry (a ValueError; nothing moves).
            TypeError: values that are not real numbers.
            EnvPanicError: a Rust panic inside one environment, named by its index (a
                RuntimeError); it was reset, the others took the step.
        """
        core = self._live_core()
        batch = core.step(_common.as_actions(actions, self._action_shape))
        ended = batch.terminated | batch.truncated
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP:
            infos = _same_step_infos(batch, ended, core)
        else:
            # The core wrote each restarted environment's start into its rows.
            infos = _infos_with_starts(batch.info(), batch.started)
            if ended.any():
                # An ended episode's info has is_success, as HexapodEnv's (SB3 reads it).
                infos.update(_with_masks({"is_success": batch.is_success}, ended))
        if self.render_mode == "human":
            self._last_rewards = batch.rewards.astype(np.float64)
            self.render()
        return (
            batch.obs,
            batch.rewards.astype(np.float64),
            batch.terminated,
            batch.truncated,
            infos,
        )

    def get_state(self, indices: Sequence[int] | None = None) -> list[bytes]:
        """The whole state of each environment of ``indices`` (default: all), in that order.

        Each is what ``HexapodEnv.get_state`` returns for one environment (with this
        vector env's bookkeeping of it: a pending NEXT_STEP restart), and restores
        into any index of a vector env, or a ``HexapodEnv``, of the same configuration.

        Raises:
            StateError: an index out of range (a ValueError).
        """
        return self._live_core().get_state(self._indices(indices))

    def set_state(self, indices: Sequence[int] | None, states: Sequence[bytes]) -> None:
        """Restores ``states[k]`` into environment ``indices[k]`` (None: all, in order).

        The other environments are untouched; the next ``step`` continues each
        restored one from its state, bit for bit.

        Raises:
            TypeError: a state that is not bytes.
            StateError: a refused state (truncated, corrupted, another format or
                package version, another configuration; the message names which
                state and why), an index out of range or given twice, or as many
                states as indices (a ValueError); nothing is restored then.
        """
        states = [_common.check_state(s, f"states[{k}]") for k, s in enumerate(states)]
        self._live_core().set_state(self._indices(indices), states)

    def _indices(self, indices: Sequence[int] | None) -> list[int]:
        return list(range(self.num_envs)) if indices is None else [int(i) for i in indices]

    # Gymnasium 1.2 types the frame as an unbound TypeVar (an override error), 1.4 does not.
    def render(self) -> tuple[NDArray[np.uint8], ...] | None:  # type: ignore[override, unused-ignore]
        """One uint8 ``[height, width, 3]`` frame per environment, in order (None without a mode).

        With ``render_mode="human"`` it returns None and shows ``human_envs`` on the
        page (served on the first call; ``reset`` and ``step`` call it).

        Each environment is drawn in its current state (after a SAME_STEP
        autoreset: the new episode's start; NEXT_STEP shows the ended episode's
        last state until the next step), one after another, with the GIL released.
        """
        self._live_core()
        if self.render_mode == "human":
            self._render_human(self._human_envs, self._human_status)
            return None
        if self._renderer is None:
            return None
        return tuple(self._renderer.render(i) for i in range(self.num_envs))

    def _human_status(self) -> str:
        steps = self._live_core().episode_steps()
        return " &middot; ".join(
            f"env {i}: step {steps[i]}, reward {self._last_rewards[i]:+.4f}"
            for i in self._human_envs
        )

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the simulations."""
        self._close_core()


#: The most environments the human mode's page tiles.
MAX_HUMAN_ENVS = 16


def _human_envs(human_envs: int | Sequence[int] | None, num_envs: int) -> list[int]:
    """The indices the human mode shows (checked against ``num_envs``)."""
    if human_envs is None:
        return [0]
    indices = (
        [human_envs] if isinstance(human_envs, int | np.integer) else [int(i) for i in human_envs]
    )
    if not indices or len(indices) > MAX_HUMAN_ENVS:
        raise ValueError(f"human_envs: expected 1 to {MAX_HUMAN_ENVS} indices, got {len(indices)}")
    bad = [i for i in indices if not 0 <= int(i) < num_envs]
    if bad:
        raise ValueError(f"human_envs: {bad} out of range for {num_envs} environments")
    return [int(i) for i in indices]


def _autoreset_mode(mode: AutoresetMode | str) -> AutoresetMode:
    """``mode`` as an ``AutoresetMode`` the core supports (its value string is accepted)."""
    supported = (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP)
    try:
        parsed = AutoresetMode(mode)
    except ValueError:
        parsed = None
    if parsed is None or parsed not in supported:
        raise ValueError(
            f"autoreset_mode: expected AutoresetMode.SAME_STEP or AutoresetMode.NEXT_STEP, "
            f"got {mode!r}"
        )
    return parsed


def _same_step_infos(batch: Batch, ended: NDArray[np.bool_], core: VecCore) -> dict[str, Any]:
    """The infos of a SAME_STEP step, as ``SyncVectorEnv``'s.

    The ended step's info goes to ``final_info``; the top level has the new
    episode's start where an episode ended.
    """
    columns = batch.info()
    if not ended.any():
        return _with_masks(columns, np.ones(len(ended), dtype=np.bool_))
    infos = _infos_with_starts(columns, ended, core.start_info())
    final_obs = np.full(len(ended), None, dtype=object)
    for i in np.flatnonzero(ended):
        final_obs[i] = batch.terminal_obs[i]
    infos.update(final_obs=final_obs, _final_obs=ended.copy())
    infos["final_info"] = _with_masks({**columns, "is_success": batch.is_success}, ended)
    infos["_final_info"] = ended.copy()
    return infos


def _infos_with_starts(
    columns: dict[str, Any], started: NDArray[np.bool_], start: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The step's info ``columns``, with an episode start's info where ``started``.

    Where an episode started, only the keys of a reset's info are present, as in
    ``SyncVectorEnv``; every other environment has the whole step info (a key no
    environment has is left out, as there). ``start`` holds the start's columns,
    unless ``columns`` already has them in those rows (NEXT_STEP).
    """
    everywhere = np.ones(len(started), dtype=np.bool_)
    if not started.any():
        return _with_masks(columns, everywhere)
    running = ~started
    step_only = {key: column for key, column in columns.items() if key not in START_INFO_KEYS}
    infos = _with_masks(step_only, running) if running.any() else {}
    at_start = {
        key: columns[key] if start is None else _where(started, start[key], columns[key])
        for key in START_INFO_KEYS
    }
    infos.update(_with_masks(at_start, everywhere))
    return infos


def _with_masks(columns: dict[str, Any], present: NDArray[np.bool_]) -> dict[str, Any]:
    """Gymnasium's vector infos: each key's values (zero where absent) and its ``_key`` mask."""
    infos: dict[str, Any] = {}
    everywhere = bool(present.all())
    for key, column in columns.items():
        infos[key] = column if everywhere else _where(present, column, np.zeros_like(column))
        infos[f"_{key}"] = present.copy()
    return infos


def _where(mask: NDArray[np.bool_], a: NDArray[Any], b: NDArray[Any]) -> NDArray[Any]:
    """Rows of ``a`` where ``mask``, else of ``b`` (for 1-D and 2-D columns)."""
    return np.where(mask if a.ndim == 1 else mask[:, None], a, b)
