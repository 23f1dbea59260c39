"""HexapodVecEnv: SB3's VecEnv conventions, PPO, evaluation, wrappers, equality with HexapodEnv."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from conftest import NOISY, SHORT, SHORT_STEPS, random_actions
from hexapod_gym import INFO_KEYS, HexapodEnv, HexapodVectorEnv

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from hexapod_gym.sb3 import HexapodVecEnv


def test_ppo_learns_for_2048_steps_on_8_envs() -> None:
    venv = VecMonitor(HexapodVecEnv(num_envs=8, task="straight", seed=0, duration_s=2.0))
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=2, device="cpu", seed=0)
    model.learn(2048)
    assert model.num_timesteps == 2048
    assert len(model.ep_info_buffer) > 0  # VecMonitor saw episodes end


def test_evaluate_policy_under_vec_monitor() -> None:
    venv = VecMonitor(HexapodVecEnv(num_envs=2, seed=0, **SHORT))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, device="cpu", seed=0)
    rewards, lengths = evaluate_policy(
        model, venv, n_eval_episodes=4, deterministic=True, return_episode_rewards=True
    )
    assert lengths == [SHORT_STEPS] * 4
    assert all(np.isfinite(rewards))


def test_eval_callback_and_monitor_see_success_through_gym_make_too() -> None:
    # DummyVecEnv around gym.make: SB3 reads info["is_success"] where an episode ends.
    venv = make_vec_env(
        "hexapod_gym/Straight-v2", n_envs=2, env_kwargs={**SHORT, "max_episode_steps": SHORT_STEPS}
    )
    callback = EvalCallback(venv, n_eval_episodes=2, eval_freq=16, verbose=0)
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, n_epochs=1, device="cpu", seed=0)
    model.learn(32, callback=callback)
    assert callback._is_success_buffer == [False, False]  # 5 steps are no 1.08 m walk
    assert list(model.ep_success_buffer) == [False] * len(model.ep_success_buffer)
    assert len(model.ep_success_buffer) >= 2


def test_max_episode_steps_cuts_episodes_as_in_the_vector_env() -> None:
    venv = HexapodVecEnv(2, seed=0, max_episode_steps=3)
    venv.reset()
    dones = [venv.step(np.zeros((2, 18), np.float32))[2].all() for _ in range(3)]
    assert dones == [False, False, True] and venv.max_episode_steps == 3


def test_vec_normalize_and_vec_monitor_wrap_it() -> None:
    venv = VecNormalize(VecMonitor(HexapodVecEnv(num_envs=2, seed=0, **SHORT)))
    obs = venv.reset()
    assert obs.shape == (2, 74)
    for _ in range(SHORT_STEPS):
        obs, rewards, dones, infos = venv.step(np.zeros((2, 18), np.float32))
    assert dones.all()
    assert "episode" in infos[0]
    # VecNormalize normalises the terminal observation too.
    raw = venv.get_original_obs()
    assert infos[0]["terminal_observation"].shape == (74,)
    assert not np.array_equal(infos[0]["terminal_observation"], raw[0])
    assert np.isfinite(rewards).all()


def test_terminal_observation_is_the_last_observation_of_the_episode() -> None:
    venv = HexapodVecEnv(num_envs=2, seed=3, **{**SHORT, **NOISY})
    single = HexapodEnv(**{**SHORT, **NOISY})
    first = venv.reset()
    np.testing.assert_array_equal(first[0], single.reset(seed=3)[0])
    zeros = np.zeros((2, 18), np.float32)
    for k in range(1, SHORT_STEPS + 1):
        obs, rewards, dones, infos = venv.step(zeros)
        last, _, _, truncated, _ = single.step(zeros[0])
        assert dones.all() == (k == SHORT_STEPS)
        assert rewards.dtype == np.float32 and dones.dtype == np.bool_
    assert truncated
    np.testing.assert_array_equal(infos[0]["terminal_observation"], last)
    assert infos[0]["TimeLimit.truncated"] is True
    assert infos[0]["is_success"] is False
    # The returned observation is the new episode's first, and reset_infos describe its start.
    np.testing.assert_array_equal(obs[0], single.reset()[0])
    assert venv.reset_infos[0]["distance"] == 0.0
    assert set(INFO_KEYS) <= set(infos[0])


def test_dones_are_not_time_limits_before_the_end() -> None:
    venv = HexapodVecEnv(num_envs=2, seed=0)
    venv.reset()
    _, _, dones, infos = venv.step(np.zeros((2, 18), np.float32))
    assert not dones.any()
    assert infos[1]["TimeLimit.truncated"] is False
    assert "terminal_observation" not in infos[1]


def test_trajectories_equal_n_separate_envs_and_the_gymnasium_vector_env() -> None:
    n, seed, steps = 3, 21, 2 * SHORT_STEPS + 1
    actions = random_actions(n, steps, seed=1)
    sb3 = HexapodVecEnv(num_envs=n, seed=seed, **{**SHORT, **NOISY})
    # SB3's convention is Gymnasium's SAME_STEP: the reset inside the ending step.
    gym_venv = HexapodVectorEnv(
        num_envs=n, seed=seed, autoreset_mode=AutoresetMode.SAME_STEP, **{**SHORT, **NOISY}
    )
    singles = [HexapodEnv(**{**SHORT, **NOISY}) for _ in range(n)]
    obs = sb3.reset()
    np.testing.assert_array_equal(obs, gym_venv.reset()[0])
    np.testing.assert_array_equal(
        obs, np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(singles)])
    )
    for t in range(steps):
        obs, rewards, dones, infos = sb3.step(actions[t])
        gobs, grewards, *_ = gym_venv.step(actions[t])
        np.testing.assert_array_equal(obs, gobs)
        np.testing.assert_array_equal(rewards, grewards.astype(np.float32))
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(actions[t, i])
            assert dones[i] == (te or tr) and rewards[i] == np.float32(r)
            if te or tr:
                np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
                o, _ = env.reset()
            np.testing.assert_array_equal(obs[i], o)


def test_seed_is_honoured_at_the_next_reset() -> None:
    venv = HexapodVecEnv(num_envs=2, **NOISY)
    assert venv.seed(5) == [5, 6]
    seeded = venv.reset()
    fresh = HexapodVecEnv(num_envs=2, seed=5, **NOISY).reset()
    np.testing.assert_array_equal(seeded, fresh)
    # Seeds are used once: the next reset continues the random streams.
    assert not np.array_equal(venv.reset(), fresh)


def test_attributes_methods_and_wrappers_one_entry_per_env() -> None:
    venv = HexapodVecEnv(num_envs=3, seed=0)
    assert venv.get_attr("render_mode") == [None, None, None]
    assert venv.get_attr("dt", indices=[0, 2]) == [pytest.approx(0.04)] * 2
    assert venv.get_attr("obs_names", indices=1)[0][0] == "gait_phase_sin"
    assert venv.has_attr("task") and not venv.has_attr("no_such_attribute")
    with pytest.raises(AttributeError):
        venv.get_attr("no_such_attribute")
    venv.set_attr("curriculum_level", 2)
    assert venv.get_attr("curriculum_level") == [2, 2, 2]
    with pytest.raises(ValueError, match="share one configuration"):
        venv.set_attr("curriculum_level", 3, indices=[0])
    assert venv.env_method("seed", 9) == [[9, 10, 11]] * 3
    assert venv.env_is_wrapped(Monitor) == [False, False, False]
    assert venv.env_is_wrapped(Monitor, indices=[1]) == [False]
    venv.close()
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.reset()


def test_the_package_imports_without_stable_baselines3() -> None:
    code = (
        "import sys; sys.modules['stable_baselines3'] = None\n"
        "import hexapod_gym, gymnasium\n"
        "env = gymnasium.make('hexapod_gym/Straight-v2'); env.reset(seed=0)\n"
        "try:\n"
        "    import hexapod_gym.sb3\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install 'hexapod_gym[sb3]'" in out.stdout, out.stderr


def test_sb3_seeds_past_the_last_wrap_modulo_2_64_as_the_cores_own_do() -> None:
    # SB3's seed(s) gives environment i the seed s + i, which may pass 2**64 - 1.
    venv = HexapodVecEnv(num_envs=2, seed=0, **NOISY)
    venv.seed(2**64 - 1)
    obs = venv.reset()
    for i, seed in enumerate((2**64 - 1, 0)):
        single, _ = HexapodEnv(**NOISY).reset(seed=seed)
        np.testing.assert_array_equal(obs[i], single)
