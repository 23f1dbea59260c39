"""Shared helpers: short episodes, noisy configs (so that seeds matter), seeded actions."""

from __future__ import annotations

import numpy as np
import pytest

import hexapod_gym

#: Episodes of 5 control steps (0.2 s / 0.04 s) from the paper's start: no reset
#: noise (the v1 default is 0.03 rad), so every episode starts the same. The noise
#: keys are NOISY's, so that ``{**SHORT, **NOISY}`` is noisy.
SHORT = {"duration_s": 0.2, "task.reset.joint_noise_rad": 0.0, "task.reset.yaw_noise_rad": 0.0}
SHORT_STEPS = 5
#: Start-state and observation noise: trajectories then depend on the seed.
NOISY = {
    "task.reset.joint_noise_rad": 0.02,
    "task.observation.joint_angle_noise_rad": 0.01,
    "task.reset.yaw_noise_rad": 0.05,
}

#: The check_env warnings we intend (see HexapodEnv's "Observation Space"): the
#: observation Box is unbounded, as Gymnasium's MuJoCo environments' are.
DOCUMENTED_CHECK_ENV_WARNINGS = (
    "A Box observation space minimum value is -infinity. This is probably too low.",
    "A Box observation space maximum value is infinity. This is probably too high.",
)


def random_actions(num_envs: int, steps: int, seed: int = 0) -> np.ndarray:
    """[steps, num_envs, 18] float32 actions in [-1, 1]."""
    rng = np.random.default_rng(seed)
    shape = (steps, num_envs, hexapod_gym.ACTION_DIM)
    return rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)


@pytest.fixture(params=hexapod_gym.TASKS)
def task(request: pytest.FixtureRequest) -> str:
    return request.param
