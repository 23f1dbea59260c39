"""N hexapods stepped in parallel in Rust, as a Stable-Baselines3 ``VecEnv``.

```python
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor
from hexapod_gym.sb3 import HexapodVecEnv

venv = VecMonitor(HexapodVecEnv(num_envs=8, task="straight", seed=0))
PPO("MlpPolicy", venv, device="cpu").learn(100_000)
```

It behaves as SB3's ``DummyVecEnv`` over N :class:`~hexapod_gym.HexapodEnv`:
``reset()`` returns the observations only (infos in ``reset_infos``);
``step_wait()`` returns ``(obs, rewards float32, dones bool, infos)`` with
``dones = terminated | truncated``. For an environment whose episode ended,
the core has already reset it: the returned observation is the new episode's
first, ``info["terminal_observation"]`` is the ended one's last,
``info["TimeLimit.truncated"]`` is ``truncated and not terminated`` (PPO
bootstraps from the terminal observation then), ``info["is_success"]`` is the
task's success flag (SB3 logs ``rollout/success_rate`` from it), and
``reset_infos[i]`` holds the new episode's start. ``seed(s)`` takes effect at
the next ``reset()``: environment ``i`` gets ``s + i``.

The N environments share one configuration, so ``get_attr``, ``set_attr`` and
``env_method`` work on this object and return one entry per requested index
(``env_method`` calls the method once); ``env_is_wrapped`` is false for every
environment (there are no Gymnasium wrappers inside: wrap with ``VecMonitor``,
``VecNormalize``... instead).

With ``render_mode="rgb_array"``, ``get_images()`` returns one uint8
``[height, width, 3]`` frame per environment and ``render("rgb_array")`` tiles
them (``render("human")`` would show that in an OpenCV window: it needs
OpenCV and a display, neither of which this package provides).

The Rust core is already parallel (``num_threads``, default one per core), so
``SubprocVecEnv`` is neither needed nor safe: a rayon pool does not survive
``fork()``. With PyTorch on the same 2 cores, compare ``torch.set_num_threads(1)``.

Faults stay in their environment: a physics fault ends that episode
(``info["physics_error"]``, a done) and resets it; a Rust panic inside one
environment raises ``EnvPanicError`` naming its index after resetting it.
``info["action_clipped"]`` counts the clipped entries of each action;
``physics_error_count`` and ``panic_count`` count the faults.

Saved states: ``env_method("get_state", indices=...)`` returns one ``bytes`` per
environment (its whole state, see ``HexapodEnv``'s Saved states), and
``env_method("set_state", state, indices=...)`` restores that one state into each
listed environment (the others are untouched); ``get_state(indices)`` and
``set_state(states, indices)`` take one state per index. After a restore, the next
step continues from it (an algorithm's own last observation is not updated: read
``reset_infos`` or step). Pickling or copying gives a VecEnv at the same state (its
constructor arguments, the drawn seed included, then every environment's state).

This module needs Stable-Baselines3 (``pip install 'hexapod_gym[sb3]'``); the
rest of ``hexapod_gym`` imports without it.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

try:
    import gymnasium as gym
    from gymnasium.utils import EzPickle
    from stable_baselines3.common.vec_env import VecEnv
    from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError(
        "hexapod_gym.sb3 needs Stable-Baselines3: pip install 'hexapod_gym[sb3]'"
    ) from e

from hexapod_gym import _common
from hexapod_gym._common import CoreFace, FaceArgs

__all__ = ["HexapodVecEnv"]


class HexapodVecEnv(CoreFace, VecEnv, EzPickle):
    """``num_envs`` hexapods doing one task, as an SB3 ``VecEnv`` (see the module docs).

    Args:
        num_envs, task, num_threads, seed, max_episode_steps, width, height, camera_config,
        duration_s, action_mode, reset_noise_scale, reward_weights,
        include_height_scan_in_observation, include_route_offset_in_observation,
        **overrides: as for :class:`~hexapod_gym.HexapodVectorEnv` (environment ``i`` is
            seeded with ``seed + i``). There is no ``autoreset_mode``: SB3's convention
            resets an ended environment inside the step (see the module docs).
        render_mode: ``None`` or ``"rgb_array"``: ``get_images()`` returns one frame per
            environment and ``render("rgb_array")`` tiles them.

    Raises:
        ConfigError: unknown task, a value of the wrong type or out of range (a ValueError).
        UnknownKeyError: an override key that is not a config key (a TypeError).
    """

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "straight",
        *,
        num_threads: int = 0,
        seed: int | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = _common.DEFAULT_WIDTH,
        height: int = _common.DEFAULT_HEIGHT,
        camera_config: dict[str, Any] | None = None,
        duration_s: float | None = None,
        action_mode: str | None = None,
        reset_noise_scale: float | None = None,
        reward_weights: Mapping[str, float] | None = None,
        include_height_scan_in_observation: bool | None = None,
        include_route_offset_in_observation: bool | None = None,
        **overrides: Any,
    ):
        # Sets render_mode, which VecEnv.__init__ reads through get_attr("render_mode").
        self._open(FaceArgs.of_call(locals(), autoreset_mode="SameStep"), _common.SB3_RENDER_MODES)
        self._action_shape = (num_envs, self._config.action_dim)
        self._actions: NDArray[np.float32] | None = None
        super().__init__(
            num_envs, _common.observation_space(self._config), _common.action_space(self._config)
        )
        # VecVideoRecorder writes at this rate (30 fps without it: videos 20 % fast).
        cast("dict[str, Any]", self.metadata)["render_fps"] = _common.render_fps(self._config)
        self.reset_infos = self._live_core().start_info_rows()

    def reset(self) -> NDArray[np.float32]:
        """Resets every environment (with the seeds of ``seed()``, if any); returns observations.

        No reset options are supported (``set_options`` with a key raises here).
        """
        core = self._live_core()
        for options in self._options:
            _common.check_no_options(options)
        # Each environment's seed from seed(), s + i, wrapped as the core wraps its own
        # (None: its random stream goes on; with no seed at all, the first reset keeps
        # the episodes the constructor's seed started).
        seeds = [None if s is None else int(s) % 2**64 for s in self._seeds]
        obs = core.reset(None if all(s is None for s in seeds) else seeds)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = core.start_info_rows()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Checks and stores ``actions`` ``[N, action_dim]`` for :meth:`step_wait`.

        Raises:
            ActionError: wrong shape (a ValueError).
            TypeError: values that are not real numbers.
        """
        self._actions = _common.as_actions(actions, self._action_shape)

    def step_wait(self) -> VecEnvStepReturn:
        """Steps every environment; see the module docs for the done conventions.

        Raises:
            ActionError: a non-finite action (a ValueError; nothing moves).
            EnvPanicError: a Rust panic inside one environment, named by its index (a
                RuntimeError); it was reset, the others took the step.
        """
        core = self._live_core()
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        actions, self._actions = self._actions, None
        batch = core.step(actions)
        dones = batch.terminated | batch.truncated
        infos = batch.info_rows()
        time_limits = (batch.truncated & ~batch.terminated).tolist()
        for info, time_limit in zip(infos, time_limits, strict=True):
            info["TimeLimit.truncated"] = time_limit
        if dones.any():
            starts = core.start_info_rows()
            for i in np.flatnonzero(dones).tolist():
                infos[i]["terminal_observation"] = batch.terminal_obs[i]
                infos[i]["is_success"] = bool(batch.is_success[i])
                self.reset_infos[i] = starts[i]
        return batch.obs, batch.rewards, dones, infos

    def close(self) -> None:
        """Frees the simulations; closing twice is fine."""
        self._close_core()

    def get_images(self) -> Sequence[np.ndarray | None]:
        """One uint8 ``[height, width, 3]`` frame per environment, in its current state.

        Without ``render_mode="rgb_array"`` this warns and returns ``None`` per
        environment, as ``DummyVecEnv`` does.
        """
        self._live_core()
        if self._renderer is None:
            warnings.warn(
                f"The render mode is {self.render_mode!r}, but get_images() needs 'rgb_array'",
                stacklevel=2,
            )
            return [None for _ in range(self.num_envs)]
        return [self._renderer.render(i) for i in range(self.num_envs)]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """This object's ``attr_name`` once per requested environment.

        Raises:
            AttributeError: there is no such attribute.
        """
        value = getattr(self, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Sets ``attr_name`` on this object, which every environment shares.

        Raises:
            ValueError: ``indices`` is not every environment.
        """
        if sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(
                f"set_attr({attr_name!r}): the environments share one configuration, "
                "so an attribute can only be set for all of them (indices=None)"
            )
        setattr(self, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Calls this object's ``method_name`` once; its result once per requested environment.

        ``get_state`` and ``set_state`` are per environment instead: ``get_state``
        returns each requested environment's state, ``set_state(state)`` restores the
        one ``state`` into each of them (a list of None).
        """
        if method_name == "get_state":
            return self.get_state(indices, *method_args, **method_kwargs)
        if method_name == "set_state":
            (state,) = method_args
            chosen = list(self._get_indices(indices))
            self.set_state([state] * len(chosen), chosen)
            return [None for _ in chosen]
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def get_state(self, indices: VecEnvIndices = None) -> list[bytes]:
        """The whole state of each requested environment (default: all), in that order.

        Raises:
            StateError: an index out of range (a ValueError).
        """
        return self._live_core().get_state([int(i) for i in self._get_indices(indices)])

    def set_state(self, states: Sequence[bytes], indices: VecEnvIndices = None) -> None:
        """Restores ``states[k]`` into the k-th requested environment (default: all).

        ``reset_infos`` of each restored environment becomes its state's pose and metrics.

        Raises:
            TypeError: a state that is not bytes.
            StateError: a refused state, an index out of range or given twice, or
                as many states as indices (a ValueError); nothing is restored then.
        """
        chosen = [int(i) for i in self._get_indices(indices)]
        states = [_common.check_state(s, f"states[{k}]") for k, s in enumerate(states)]
        core = self._live_core()
        core.set_state(chosen, states)
        starts = core.start_info_rows()
        for i in chosen:
            self.reset_infos[i] = starts[i]

    def _face_state(self) -> dict[str, Any]:
        return {"reset_infos": self.reset_infos}

    def _restore_face_state(self, face: dict[str, Any]) -> None:
        if "reset_infos" in face:
            self.reset_infos = face["reset_infos"]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        """False for every requested environment: there are no Gymnasium wrappers inside."""
        return [False for _ in self._get_indices(indices)]

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds for the next ``reset()``: environment ``i`` gets ``seed + i``.

        Raises:
            TypeError: ``seed`` is not None or an int.
            ValueError: ``seed`` is outside [0, 2**64).
        """
        _common.check_seed(seed)
        return super().seed(seed)
