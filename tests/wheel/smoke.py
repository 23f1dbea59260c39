"""Smoke suite of the installed wheel: what a user does first, outside the source tree.

Run by ``tests/wheel/check.py`` with ``python -I`` from an empty directory in a fresh
venv that has only the wheel and its dependencies: no pytest, no Rust on ``PATH``.
Each check prints one line; the first failure ends the run with a traceback.
"""

from __future__ import annotations

import importlib.metadata
import shutil
import sys
import sysconfig
import warnings
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import hexapod_gym

#: check_env's warnings about the unbounded observation Box, which the env documents.
UNBOUNDED_BOX = "A Box observation space m"


def installed_not_from_source() -> None:
    site_packages = Path(sysconfig.get_paths()["purelib"]).resolve()
    package = Path(hexapod_gym.__file__).resolve()
    assert package.is_relative_to(site_packages), f"{package} is not in {site_packages}"
    assert shutil.which("cargo") is None and shutil.which("rustc") is None, "Rust on PATH"
    extension = Path(hexapod_gym._core.__file__).name
    assert extension == "_core.abi3.so", f"not the stable-ABI module: {extension}"
    print(f"installed: {package.parent} ({extension}), no Rust on PATH")


def version_from_metadata() -> None:
    version = importlib.metadata.version("hexapod_gym")
    assert hexapod_gym.__version__ == version, (hexapod_gym.__version__, version)
    assert hexapod_gym._core.__version__ == version, (hexapod_gym._core.__version__, version)
    print(f"__version__: {version}")


def every_id_passes_check_env() -> None:
    for env_id in hexapod_gym.ENV_IDS.values():
        env = gym.make(env_id, duration_s=0.4)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped, skip_render_check=True)
        unexpected = [str(w.message) for w in caught if UNBOUNDED_BOX not in str(w.message)]
        assert not unexpected, f"{env_id}: {unexpected}"
        env.close()
        print(f"check_env: {env_id}")


def vector_step_on_two_threads() -> None:
    envs = gym.make_vec(
        "hexapod_gym/Stairs-v2", num_envs=4, vectorization_mode="vector_entry_point", num_threads=2
    )
    obs, _ = envs.reset(seed=7)
    actions = np.zeros(envs.action_space.shape, dtype=np.float32)
    for _ in range(10):
        obs, rewards, _, _, _ = envs.step(actions)
    assert obs.shape[0] == 4 and np.isfinite(obs).all() and np.isfinite(rewards).all()
    assert envs.unwrapped.num_threads == 2
    envs.close()
    print(f"vector: 4 envs x 10 steps on 2 threads, observation {obs.shape}")


def one_rendered_frame() -> None:
    env = gym.make("hexapod_gym/Straight-v2", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5.0, "a blank frame"
    env.close()
    print(f"render: one {frame.shape} frame, pixel std {frame.std():.1f}")


def config_error_as_documented() -> None:
    rise = {"task.terrain.step_rise_m": -0.01}
    negative_rise = raised(lambda: hexapod_gym.HexapodEnv(task="stairs", **rise))
    assert isinstance(negative_rise, hexapod_gym.ConfigError), negative_rise
    assert isinstance(negative_rise, ValueError)
    assert "terrain.step_rise_m: must be > 0 m" in str(negative_rise)
    unknown_key = raised(lambda: hexapod_gym.HexapodEnv(task="stairs", step_rise=0.02))
    assert isinstance(unknown_key, hexapod_gym.UnknownKeyError), unknown_key
    assert isinstance(unknown_key, TypeError)
    assert '"step_rise" is not a config key' in str(unknown_key)
    print("errors: ConfigError (ValueError) and UnknownKeyError (TypeError) as documented")


def shipped_policies_reproduce_their_reports() -> None:
    from hexapod_gym import policies  # numpy only: this venv has no torch and no SB3

    assert policies.available(), "no shipped policies in the wheel"
    for name in policies.available():
        policy = policies.load(name)
        rerun = policy.evaluate(20)  # held-out seeds from the report's first, side by side
        needed = policy.report.minimum_successes(20)
        successes = int(rerun.success.sum())
        assert successes >= needed, f"{name}: {successes} of 20 succeeded, needs {needed}"
        print(
            f"policy {name}: {successes} of 20 held-out episodes succeeded (seeds "
            f"{rerun.seeds[0]}-{rerun.seeds[-1]}; its report {policy.report.success:.0%} of "
            f"{policy.report.episodes}, so at least {needed})"
        )


def raised(build: Callable[[], object]) -> Exception | None:
    """The exception ``build()`` raises, or None."""
    try:
        build()
    except Exception as error:
        return error
    return None


def main() -> None:
    print(f"CPython {sys.version.split()[0]} at {sys.executable}")
    installed_not_from_source()
    version_from_metadata()
    every_id_passes_check_env()
    vector_step_on_two_threads()
    one_rendered_frame()
    config_error_as_documented()
    shipped_policies_reproduce_their_reports()
    print("smoke suite passed")


if __name__ == "__main__":
    main()
