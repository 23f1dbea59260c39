"""Start states along the plan through the Python faces: info["start_time"], the
plan's time limit, and evaluation's overrides forcing t = 0."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_gym import HexapodEnv

ALONG_PLAN = {"task.start.along_plan": True}


def test_a_start_along_the_plan_reports_its_time_and_ends_at_the_plans_end() -> None:
    env = HexapodEnv(task="course_random", **ALONG_PLAN, **{"task.start.phase_weights": [0, 0, 1]})
    _, info = env.reset(seed=5)
    t0 = info["start_time"]
    assert 36.0 <= t0 < 80.0 and info["phase"] == 2
    _, again = env.reset(seed=5)
    assert again["start_time"] == t0  # same seed, same start
    zeros = np.zeros(env.action_space.shape, np.float32)
    steps, truncated, terminated = 0, False, False
    while not (truncated or terminated):
        _, _, terminated, truncated, info = env.step(zeros)
        steps += 1
        assert info["start_time"] == t0
    if truncated:
        # info carries float32 (an ulp of 66 s is 8e-6 s).
        assert abs(t0 + steps * 0.04 - 80.0) < 1e-4  # the plan's 80 s, not t0 + 80 s
    env.close()


def test_the_option_is_off_by_default_and_evaluation_turns_it_off() -> None:
    env = HexapodEnv(task="course_random")
    assert env.reset(seed=5)[1]["start_time"] == 0.0
    env.close()
    pytest.importorskip("stable_baselines3")
    from baselines.config import EVALUATION_OVERRIDES

    judged = HexapodEnv(task="course_random", **{**ALONG_PLAN, **EVALUATION_OVERRIDES})
    assert all(judged.reset(seed=s)[1]["start_time"] == 0.0 for s in range(5))
    judged.close()
