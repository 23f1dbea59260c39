"""The terrain curriculum through the Python faces: set_difficulty, info["difficulty"], errors."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_gym import HexapodEnv, HexapodVectorEnv

pytest.importorskip("stable_baselines3")

from hexapod_gym.sb3 import HexapodVecEnv

RISES = {"task.terrain.rise_range_m": [0.01, 0.03]}


def test_a_level_sets_the_next_episodes_rise_and_info_says_the_level() -> None:
    env = HexapodEnv(task="stairs", include_height_scan_in_observation=True, **RISES)
    scan = env.unwrapped.obs_slices["height_scan"]
    scans = {}
    for level in (0.0, 1.0, 0.0):
        env.set_difficulty(level)
        obs, info = env.reset(seed=3)
        assert info["difficulty"] == level
        scans.setdefault(level, []).append(obs[scan])
    # The first riser is in the scan: level 0's 10 mm differs from the drawn rise, and
    # the same seed at the same level gives the same episode.
    assert not np.array_equal(scans[0.0][0], scans[1.0][0])
    np.testing.assert_array_equal(scans[0.0][0], scans[0.0][1])
    env.close()


def test_the_vec_env_takes_one_level_or_one_per_environment() -> None:
    venv = HexapodVecEnv(num_envs=3, task="stairs", seed=0, **RISES)
    assert venv.difficulty.tolist() == [1.0, 1.0, 1.0]  # no curriculum: the whole range
    venv.set_difficulty([0.0, 0.5, 1.0])
    venv.reset()
    assert venv.difficulty.tolist() == [0.0, 0.5, 1.0]
    venv.set_difficulty(0.25)
    assert venv.difficulty.tolist() == [0.25] * 3
    with pytest.raises(ValueError, match=r"expected one level or 3"):
        venv.set_difficulty([0.1, 0.2])
    with pytest.raises(ValueError, match=r"difficulty\[1\].*1\.5"):
        venv.set_difficulty([0.1, 1.5, 0.2])
    with pytest.raises(ValueError, match=r"got NaN"):
        venv.set_difficulty(float("nan"))
    assert venv.difficulty.tolist() == [0.25] * 3  # refused lists change nothing
    venv.close()


def test_a_configured_curriculum_starts_at_its_level_and_a_fall_lowers_it() -> None:
    env = HexapodVectorEnv(
        num_envs=2,
        task="stairs",
        **{
            "task.curriculum.enabled": True,
            "task.curriculum.start_level": 0.4,
            "task.curriculum.step": 0.25,
            "task.termination.min_height_m": 0.5,  # every first step is a fall
        },
    )
    _, info = env.reset(seed=0)
    np.testing.assert_allclose(info["difficulty"], [0.4, 0.4], rtol=1e-6)  # a float32 metric
    zeros = np.zeros(env.action_space.shape, dtype=np.float32)
    _, _, terminated, _, _ = env.step(zeros)
    assert terminated.all()
    _, _, _, _, info = env.step(zeros)  # NEXT_STEP: this step starts the next episodes
    np.testing.assert_allclose(info["difficulty"], [0.15, 0.15], rtol=1e-6)
    env.close()
