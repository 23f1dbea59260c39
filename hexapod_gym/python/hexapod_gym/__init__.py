"""Gymnasium and Stable-Baselines3 environments for the hexapod of Liu et al. (2020).

- :class:`HexapodEnv`: one environment (``gymnasium.Env``); also through
  ``gymnasium.make("hexapod_gym/Straight-v2")``, one id per task of :data:`TASKS`
  (``hexapod_gym.registration.ENV_IDS``);
- :class:`HexapodVectorEnv`: N environments (``gymnasium.vector.VectorEnv``), what
  ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` returns;
- ``hexapod_gym.sb3.HexapodVecEnv``: N environments as a Stable-Baselines3 ``VecEnv``
  (import it from ``hexapod_gym.sb3``; needs the ``sb3`` extra).

All three run the same Rust core (``hexapod_gym._core.VecCore``). Errors about
the input are :class:`HexapodError` subclasses that are also the standard
types: :class:`ConfigError` and :class:`ActionError` are ``ValueError``,
:class:`UnknownKeyError` is a ``TypeError``, :class:`ConfigReadError` an ``OSError``,
:class:`StateError` (a refused saved state, see ``HexapodEnv.get_state``) a ``ValueError``.
:class:`EnvPanicError` (a ``RuntimeError``) is a Rust panic inside one environment's
step, caught and named by the environment's index; that environment was reset.
"""

from importlib.metadata import version as _installed_version

from hexapod_gym._core import (
    ACTION_DIM,
    INFO_KEYS,
    METRICS,
    REWARD_TERMS,
    TASKS,
    ActionError,
    Config,
    ConfigError,
    ConfigReadError,
    EnvPanicError,
    HexapodError,
    StateError,
    UnknownKeyError,
    VecCore,
)
from hexapod_gym.env import HexapodEnv
from hexapod_gym.registration import ENV_IDS, register_envs
from hexapod_gym.vector import HexapodVectorEnv

__all__ = [
    "ACTION_DIM",
    "ENV_IDS",
    "INFO_KEYS",
    "METRICS",
    "REWARD_TERMS",
    "TASKS",
    "ActionError",
    "Config",
    "ConfigError",
    "ConfigReadError",
    "EnvPanicError",
    "HexapodEnv",
    "HexapodError",
    "HexapodVectorEnv",
    "StateError",
    "UnknownKeyError",
    "VecCore",
    "__version__",
    "register_envs",
]

#: The installed distribution's version (the package metadata, which maturin takes from
#: the crates' version; ``_core.__version__`` is the same number compiled in).
__version__: str = _installed_version("hexapod_gym")

register_envs()
