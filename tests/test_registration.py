"""The Gymnasium ids: entry points, episode lengths, overrides through make, make_vec modes."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit

import hexapod_gym
from hexapod_gym import ENV_IDS, Config, HexapodEnv, HexapodVectorEnv

STEPS = {
    "straight": 600,
    "turn": 300,
    "stairs": 1100,
    "course": 2000,
    "straight_random": 600,
    "course_random": 2000,
}
IDS = {
    "straight_random": "hexapod_gym/StraightRandom-v2",
    "course_random": "hexapod_gym/CourseRandom-v2",
}
KINDS = {"straight_random": "straight", "course_random": "course"}


def test_every_task_has_an_id_with_its_episode_length(task: str) -> None:
    env_id = ENV_IDS[task]
    assert env_id == IDS.get(task, f"hexapod_gym/{task.capitalize()}-v2")
    spec = gym.spec(env_id)
    assert spec.entry_point == "hexapod_gym.env:HexapodEnv"
    assert spec.vector_entry_point == "hexapod_gym.vector:HexapodVectorEnv"
    assert spec.max_episode_steps == STEPS[task] == Config(task).max_episode_steps
    assert spec.kwargs == {"task": task}
    env = gym.make(env_id)
    assert isinstance(env, TimeLimit)
    assert isinstance(env.unwrapped, HexapodEnv)
    # The kind of task its file declares: straight_random is a straight walk.
    assert env.unwrapped.task == KINDS.get(task, task)
    assert env.spec is not None and env.spec.max_episode_steps == STEPS[task]


def test_the_ids_are_exactly_the_shipped_tasks() -> None:
    ours = sorted(i for i in gym.registry if i.startswith("hexapod_gym/"))
    assert ours == sorted(
        [
            "hexapod_gym/Straight-v2",
            "hexapod_gym/Turn-v2",
            "hexapod_gym/Stairs-v2",
            "hexapod_gym/Course-v2",
            "hexapod_gym/StraightRandom-v2",
            "hexapod_gym/CourseRandom-v2",
        ]
    )


def test_make_passes_overrides_and_time_limit_follows_max_episode_steps() -> None:
    env = gym.make(
        "hexapod_gym/Stairs-v2", max_episode_steps=4, **{"task.terrain.step_rise_m": 0.03}
    )
    assert env.unwrapped.config.to_dict()["task"]["terrain"]["step_rise_m"] == 0.03
    env.reset(seed=0)
    truncated = [env.step(np.zeros(18, np.float32))[3] for _ in range(4)]
    assert truncated == [False, False, False, True]


def test_make_vec_modes() -> None:
    native = gym.make_vec(
        "hexapod_gym/Turn-v2", num_envs=4, vectorization_mode="vector_entry_point"
    )
    assert isinstance(native, HexapodVectorEnv)
    assert native.unwrapped.task == "turn"
    # The default mode for an id with a vector entry point is the native env too.
    assert isinstance(gym.make_vec("hexapod_gym/Turn-v2", num_envs=2), HexapodVectorEnv)
    # Sync mode still works: N HexapodEnv in Gymnasium's SyncVectorEnv.
    sync = gym.make_vec("hexapod_gym/Turn-v2", num_envs=2, vectorization_mode="sync")
    obs, _ = sync.reset(seed=0)
    np.testing.assert_array_equal(obs, native.reset(seed=0)[0][:2])
    sync.close()


def test_registering_again_is_a_silent_no_op() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hexapod_gym.register_envs()


def test_an_unknown_id_raises_gymnasiums_error() -> None:
    # Gymnasium's own error for ids (not a ValueError); it suggests the close names.
    with pytest.raises(gym.error.NameNotFound, match="Straight"):
        gym.make("hexapod_gym/Straigth-v2")
    with pytest.raises(gym.error.VersionNotFound):
        gym.make("hexapod_gym/Straight-v3")
    # v0's and v1's rewards and physics are gone: Gymnasium warns, then points to the
    # version that replaced them.
    for old in ("v0", "v1"):
        with (
            pytest.warns(DeprecationWarning, match="v2"),
            pytest.raises(gym.error.DeprecatedEnv, match="Straight-v2"),
        ):
            gym.make(f"hexapod_gym/Straight-{old}")
