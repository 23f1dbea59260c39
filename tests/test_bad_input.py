"""Bad input from Python raises a standard exception that says what was expected,
and the environment stays usable (and unchanged) afterwards."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import hexapod_gym
from conftest import NOISY, random_actions
from hexapod_gym import (
    ActionError,
    Config,
    ConfigError,
    HexapodEnv,
    HexapodError,
    HexapodVectorEnv,
    VecCore,
)

N = 2
RISE = "task.terrain.step_rise_m"


def make_single() -> Any:
    return HexapodEnv(**NOISY)


def make_vector() -> Any:
    return HexapodVectorEnv(num_envs=N, seed=0, **NOISY)


def make_sb3() -> Any:
    sb3 = pytest.importorskip("hexapod_gym.sb3")
    return sb3.HexapodVecEnv(num_envs=N, seed=0, **NOISY)


FACES = {"HexapodEnv": make_single, "HexapodVectorEnv": make_vector, "HexapodVecEnv": make_sb3}


def step(env: Any, actions: Any) -> np.ndarray:
    if isinstance(env, HexapodEnv):
        return env.step(actions)[0]
    return env.step(actions)[0]


def reset(env: Any, seed: int) -> np.ndarray:
    if isinstance(env, HexapodEnv | HexapodVectorEnv):
        return env.reset(seed=seed)[0]
    env.seed(seed)
    return env.reset()


def shaped(env: Any, actions: np.ndarray) -> np.ndarray:
    """One env's action for HexapodEnv, the whole batch for the vector faces."""
    return actions[0] if isinstance(env, HexapodEnv) else actions


def bad_actions(env: Any) -> list[tuple[Any, type[Exception], str]]:
    """(actions, exception, message fragment) triples."""
    single = isinstance(env, HexapodEnv)
    expected = "(18,)" if single else f"({N}, 18)"
    good = np.zeros((18,) if single else (N, 18), np.float32)
    nan, inf = good.copy(), good.copy()
    nan.flat[3] = np.nan
    inf.flat[5] = np.inf
    return [
        (np.zeros(17, np.float32), ActionError, f"expected shape {expected}, got (17,)"),
        (np.zeros((N + 1, 18), np.float32), ActionError, f"expected shape {expected}"),
        (good.astype(str), TypeError, "expected real numbers"),
        (good.astype(np.complex64), TypeError, "dtype complex64"),
        (good.astype(bool), TypeError, "dtype bool"),
        (np.array([{"a": 1}] * 18, dtype=object), TypeError, "dtype object"),
        (None, TypeError, "expected real numbers"),
        ([[0.0] * 18, [0.0] * 5], ActionError, f"expected an array of shape {expected}"),
        (nan, ActionError, "entry 3 is NaN (actions must be finite)"),
        (inf, ActionError, "entry 5 is inf (actions must be finite)"),
    ]


@pytest.mark.parametrize("face", FACES)
def test_bad_actions_raise_and_leave_the_env_unchanged(face: str) -> None:
    env, twin = FACES[face](), FACES[face]()
    actions = random_actions(N, 4)
    np.testing.assert_array_equal(reset(env, 1), reset(twin, 1))
    for t in range(4):
        for bad, error, message in bad_actions(env):
            with pytest.raises(error) as info:
                step(env, bad)
            assert message in str(info.value)
        # The env that saw the errors walks exactly as its twin.
        np.testing.assert_array_equal(
            step(env, shaped(env, actions[t])), step(twin, shaped(twin, actions[t]))
        )


@pytest.mark.parametrize("face", FACES)
def test_lists_and_other_real_dtypes_are_converted_once(face: str) -> None:
    env, twin = FACES[face](), FACES[face]()
    reset(env, 2)
    reset(twin, 2)
    actions = shaped(env, random_actions(N, 1)[0])
    for converted in (actions.astype(np.float64), actions.tolist(), np.asfortranarray(actions)):
        np.testing.assert_array_equal(step(env, converted), step(twin, actions))
    # Out-of-range values are clipped by the core, not rejected.
    np.testing.assert_array_equal(step(env, actions * 5.0), step(twin, np.clip(actions * 5, -1, 1)))
    ints = np.zeros(actions.shape, dtype=np.int64)
    np.testing.assert_array_equal(step(env, ints), step(twin, ints.astype(np.float32)))


def test_nan_errors_are_action_errors_and_hexapod_errors() -> None:
    env = HexapodEnv()
    env.reset(seed=0)
    with pytest.raises(hexapod_gym.ActionError) as info:
        env.step(np.full(18, np.nan, np.float32))
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, HexapodError)


@pytest.mark.parametrize("face", ["HexapodEnv", "HexapodVectorEnv", "HexapodVecEnv"])
def test_config_errors_from_every_face(face: str) -> None:
    def make(**kwargs: Any) -> Any:
        if face == "HexapodEnv":
            return HexapodEnv(**kwargs)
        if face == "HexapodVectorEnv":
            return HexapodVectorEnv(num_envs=1, **kwargs)
        return pytest.importorskip("hexapod_gym.sb3").HexapodVecEnv(num_envs=1, **kwargs)

    with pytest.raises(ValueError, match=r'unknown task "jump" \(expected one of: straight, turn'):
        make(task="jump")
    with pytest.raises(TypeError, match="task must be a str"):
        make(task=3)
    with pytest.raises(TypeError) as unknown:
        make(task="stairs", step_rise=0.02)
    message = str(unknown.value)
    assert '"step_rise" is not a config key' in message
    assert "task.terrain.step_rise_m" in message and "robot.servo.stiffness_nm_per_rad" in message
    assert isinstance(unknown.value, hexapod_gym.UnknownKeyError)
    with pytest.raises(
        ValueError,
        match=r'task\.terrain\.step_rise_m: invalid type: string "high", expected f64 \(got',
    ):
        make(task="stairs", **{RISE: "high"})
    with pytest.raises(ValueError, match=r"terrain\.step_rise_m: must be > 0 m"):
        make(task="stairs", **{RISE: -0.01})
    with pytest.raises(TypeError, match=r'override "task.terrain.step_rise_m": expected a bool'):
        make(task="stairs", **{RISE: object()})
    # A bare field name is not a key: the error names the full path it could mean.
    with pytest.raises(
        TypeError,
        match=r'"step_rise_m" is not a config key: keys are full dotted paths '
        r'\("task\.terrain\.step_rise_m"\)',
    ):
        make(task="stairs", step_rise_m=0.03)
    with pytest.raises(TypeError, match=r'"reward_weights\.energie" is not a config key \(task\.'):
        make(reward_weights={"energie": 0.01})
    with pytest.raises(ValueError, match=r'is set twice, by "reset_noise_scale" and "task\.reset'):
        make(reset_noise_scale=0.0, **{"task.reset.yaw_noise_rad": 0.1})
    with pytest.raises(
        TypeError, match=r'"durationn_s" is not a config key \(did you mean "duration_s"\?\)'
    ):
        make(task="straight", durationn_s=2.0)
    with pytest.raises(TypeError, match='"width_m" is not a config key'):
        make(task="straight", width_m=1.0)  # a stairs key: the flat road has no width
    with pytest.raises(TypeError, match="not a config key"):
        make(**{"task.task": "turn"})
    with pytest.raises(ValueError, match="render_mode 'window' is not supported"):
        make(render_mode="window")
    if face == "HexapodVecEnv":  # SB3's human mode is an OpenCV window
        with pytest.raises(ValueError, match="render_mode 'human' is not supported"):
            make(render_mode="human")
    # Still usable: the same face builds fine right after.
    assert make(task="stairs", **{RISE: 0.01}) is not None


def test_bad_counts_and_seeds() -> None:
    for num_envs in (0, -1):
        with pytest.raises(ConfigError, match=rf"num_envs: must be >= 1 \(got {num_envs}\)"):
            HexapodVectorEnv(num_envs=num_envs)
    with pytest.raises(ConfigError, match=r"num_threads: must be >= 0 \(got -1\)"):
        HexapodVectorEnv(num_envs=1, num_threads=-1)
    with pytest.raises(ValueError, match="seed must be in"):
        HexapodVectorEnv(num_envs=1, seed=-3)
    env = HexapodEnv()
    with pytest.raises(ValueError, match="reset options"):
        env.reset(options={"reset_mask": [True]})
    with pytest.raises(ValueError, match="seed must be in"):
        env.reset(seed=2**64)


def test_the_core_rejects_what_the_faces_would_have_converted() -> None:
    core = VecCore(Config(), 2)
    with pytest.raises(TypeError, match="expected dtype float32, got float64"):
        core.step(np.zeros((2, 18)))
    with pytest.raises(
        TypeError, match="expected a numpy float32 array of shape \\(2, 18\\), got list"
    ):
        core.step([[0.0] * 18] * 2)
    with pytest.raises(ActionError, match="expected shape \\(2, 18\\), got \\(18, 2\\)"):
        core.step(np.zeros((18, 2), np.float32))
    with pytest.raises(ActionError, match="C-contiguous"):
        core.step(np.zeros((18, 2), np.float32).T)
    with pytest.raises(ValueError, match="reset mask: expected 2 entries, got 3"):
        core.reset_where([True, False, True])
    assert core.step(np.zeros((2, 18), np.float32)).obs.shape == (2, 74)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork()")
def test_a_forked_child_gets_an_error_instead_of_a_deadlock() -> None:
    core = VecCore(Config(), 2, 2)
    core.step(np.zeros((2, 18), np.float32))  # the pool's threads are running
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: the pool did not survive the fork
        try:
            core.step(np.zeros((2, 18), np.float32))
            os.write(write, b"stepped")
        except RuntimeError as e:
            os.write(write, str(e).encode()[:200])
        finally:
            os._exit(0)
    os.close(write)
    message = os.read(read, 200).decode()
    os.waitpid(pid, 0)
    assert "created in another process" in message
    core.step(np.zeros((2, 18), np.float32))  # the parent's pool still works


@pytest.mark.parametrize("make", [make_single, make_vector, make_sb3])
def test_stepping_a_closed_env_says_so(make: Callable[[], Any]) -> None:
    env = make()
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        step(env, shaped(env, np.zeros((N, 18), np.float32)))
