"""hexapod_gym.policies: shipped policies in numpy, equal to SB3's, reproducing their reports."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import hexapod_gym
from hexapod_gym import HexapodVectorEnv, policies
from hexapod_gym.policies import Policy, Report

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "hexapod_gym" / "python" / "hexapod_gym" / "policies" / "data"

#: How many held-out episodes the report test reruns (seeds first_seed, ...).
RERUN_EPISODES = 20


@pytest.fixture(scope="module")
def stairs() -> Policy:
    return policies.load("stairs_hard")


def real_observations(policy: Policy, num_envs: int = 8, steps: int = 64) -> np.ndarray:
    """Observations of the policy's own episodes (reset included): [num_envs * (steps + 1), obs]."""
    env = policy.make_vector_env(num_envs, num_threads=2)
    obs, _ = env.reset(seed=10000)
    seen = [obs]
    for _ in range(steps):
        obs, *_ = env.step(policy(obs))
        seen.append(obs)
    env.close()
    return np.concatenate(seen)


# --- What ships ---------------------------------------------------------------------------


def test_available_lists_every_file_pair_and_each_loads() -> None:
    names = policies.available()
    assert "stairs_hard" in names
    assert names == sorted(p.stem for p in DATA.glob("*.json"))
    assert {p.stem for p in DATA.glob("*.npz")} == set(names)
    for name in names:
        policy = policies.load(name)
        assert policy.name == name and policy.task in hexapod_gym.TASKS
        assert (DATA / f"{name}.npz").stat().st_size < 1_000_000  # small files only


def test_metadata_says_what_a_user_needs(stairs: Policy) -> None:
    assert stairs.task == "stairs" and stairs.env_id == "hexapod_gym/Stairs-v2"
    assert stairs.config == "configs/train/stairs_hard.toml" and (REPO / stairs.config).exists()
    assert re.fullmatch(r"[0-9a-f]{40}", stairs.commit) and stairs.commit.startswith("fe70c88")
    assert stairs.seed == 2
    assert stairs.report.success == 0.99 and stairs.report.episodes == 100
    assert stairs.report.first_seed == 10000 and stairs.report.failed_seeds == (10075,)
    # The keyword arguments are the training config's [env], plus the judged episodes' own.
    assert stairs.env_kwargs["task.terrain.step_rise_m"] == 0.028
    assert stairs.env_kwargs["action_mode"] == "foot_residual"
    assert stairs.env_kwargs["task.curriculum.enabled"] is False
    trained = stairs.metadata["training"]["env"]
    assert {k: stairs.env_kwargs[k] for k in trained} == trained
    assert (stairs.obs_dim, stairs.action_dim) == (88, 18)
    assert stairs.metadata["network"] == {
        "algorithm": "PPO",
        "pi": [128, 128],
        "activation": "Tanh",
        "output": "action_net(latent_pi), clipped to the action Box (the Gaussian's mean)",
    }


def test_the_readme_example_just_works(stairs: Policy) -> None:
    env = stairs.make_env()
    obs, _ = env.reset(seed=10000)
    action = stairs(obs)
    assert action.shape == env.action_space.shape and action.dtype == np.float32
    assert env.action_space.contains(action)
    obs, reward, terminated, truncated, _ = env.step(action)
    assert obs.shape == env.observation_space.shape and np.isfinite(reward)
    assert not terminated and not truncated
    env.close()
    rendered = policies.make_env("stairs_hard", duration_s=1.0)  # overrides on top
    assert rendered.max_episode_steps == 25 and rendered.config.obs_dim == stairs.obs_dim
    rendered.close()


def test_one_observation_or_a_batch(stairs: Policy) -> None:
    obs = real_observations(stairs, num_envs=2, steps=3)
    batch = stairs(obs)
    assert batch.shape == (len(obs), 18) and batch.dtype == np.float32
    assert np.array_equal(np.stack([stairs(o) for o in obs]), batch)
    assert np.array_equal(stairs(obs.astype(np.float64)), batch)  # any real dtype
    assert np.array_equal(stairs.predict(obs)[0], batch) and stairs.predict(obs)[1] is None
    assert np.all(np.abs(batch) <= 1.0)


def test_torch_and_sb3_are_not_needed_to_run_one() -> None:
    code = (
        "import sys\n"
        "sys.modules['torch'] = None\n"  # import torch now raises ImportError
        "sys.modules['stable_baselines3'] = None\n"
        "import numpy as np\n"
        "from hexapod_gym import policies\n"
        "policy = policies.load('stairs_hard')\n"
        "env = policy.make_env()\n"
        "obs, _ = env.reset(seed=10000)\n"
        "env.step(policy(obs))\n"
        "print(policy(np.zeros((3, policy.obs_dim))).shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(3, 18)"


# --- Bad input ----------------------------------------------------------------------------


def test_an_unknown_name_lists_the_shipped_ones() -> None:
    with pytest.raises(ValueError, match=r"no shipped policy 'nope'.*stairs_hard") as raised:
        policies.load("nope")
    assert all(name in str(raised.value) for name in policies.available())


@pytest.mark.parametrize("shape", [(87,), (1, 89), (2, 3, 88), ()])
def test_a_malformed_observation_names_its_shape(stairs: Policy, shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match=re.escape(f"observation of shape {shape}")) as raised:
        stairs(np.zeros(shape, dtype=np.float32))
    assert "(88,)" in str(raised.value) and "(N, 88)" in str(raised.value)


def test_non_numbers_and_noise_are_refused(stairs: Policy) -> None:
    with pytest.raises(TypeError, match="real numbers"):
        stairs(np.array(["a"] * 88))
    with pytest.raises(ValueError, match="deterministic"):
        stairs.predict(np.zeros(88), deterministic=False)


def test_a_mismatched_pair_of_files_is_refused(tmp_path: Path) -> None:
    for suffix in (".json", ".npz"):
        (tmp_path / f"stairs_hard{suffix}").write_bytes(
            (DATA / f"stairs_hard{suffix}").read_bytes()
        )
    assert policies.load(tmp_path / "stairs_hard.json").report.success == 0.99  # by path
    npz = tmp_path / "stairs_hard.npz"
    npz.write_bytes(npz.read_bytes() + b"\0")
    with pytest.raises(ValueError, match=r"is not the one its \.json describes"):
        policies.load(str(npz))


def test_an_environment_with_another_observation_layout_is_refused(stairs: Policy) -> None:
    with pytest.raises(ValueError, match="expects the observation layout"):
        stairs.make_env(include_height_scan_in_observation=False)


# --- Equal to SB3 -------------------------------------------------------------------------


def sb3_twin(policy: Policy, venv: Any) -> tuple[Any, Any]:
    """An SB3 PPO and VecNormalize holding ``policy``'s weights and statistics."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    data = DATA / f"{policy.name}.npz"
    arrays = np.load(data)
    hidden = policy.metadata["network"]["pi"]
    kwargs = {
        "net_arch": {"pi": hidden, "vf": [8]},
        "activation_fn": getattr(torch.nn, policy.metadata["network"]["activation"]),
    }
    model = PPO("MlpPolicy", venv, policy_kwargs=kwargs, device="cpu", seed=0)
    linears = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    with torch.no_grad():
        for i, layer in enumerate(linears):
            layer.weight.copy_(torch.from_numpy(arrays[f"pi_{i}_weight"]))
            layer.bias.copy_(torch.from_numpy(arrays[f"pi_{i}_bias"]))
        model.policy.action_net.weight.copy_(torch.from_numpy(arrays["action_weight"]))
        model.policy.action_net.bias.copy_(torch.from_numpy(arrays["action_bias"]))
    norm = VecNormalize(venv, training=False, norm_reward=False, **{
        k: policy.metadata["normalization"][k] for k in ("clip_obs", "epsilon")
    })  # fmt: skip
    norm.obs_rms.mean, norm.obs_rms.var = arrays["obs_mean"], arrays["obs_var"]
    return model, norm


def test_the_shipped_policy_equals_sb3_predict_on_real_observations(stairs: Policy) -> None:
    pytest.importorskip("stable_baselines3")
    from hexapod_gym.sb3 import HexapodVecEnv

    venv = HexapodVecEnv(num_envs=1, task=stairs.task, **stairs.env_kwargs)
    model, norm = sb3_twin(stairs, venv)
    obs = real_observations(stairs)
    expected, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    assert len(obs) == 520 and np.abs(expected).max() == 1.0  # some actions are clipped
    np.testing.assert_allclose(stairs(obs), expected, rtol=0, atol=1e-5)
    one, _ = model.predict(norm.normalize_obs(obs[-1]), deterministic=True)
    np.testing.assert_allclose(stairs(obs[-1]), one, rtol=0, atol=1e-5)
    venv.close()


def make_run(tmp_path: Path, activation: str = "ReLU") -> tuple[Path, Path]:
    """A small PPO run on straight (random weights, statistics of random steps), as
    baselines.train.ppo leaves one: model, VecNormalize and train.json."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hexapod_gym.sb3 import HexapodVecEnv

    env = {"reset_noise_scale": 0.2, "duration_s": 2.0}
    norm = VecNormalize(HexapodVecEnv(num_envs=4, task="straight", seed=3, **env), clip_obs=3.0)
    norm.reset()
    rng = np.random.default_rng(0)
    for _ in range(30):  # the statistics of random steps
        norm.step(rng.uniform(-1, 1, (4, 18)).astype(np.float32))
    kwargs = {
        "net_arch": {"pi": [32, 16], "vf": [8]},
        "activation_fn": getattr(torch.nn, activation),
    }
    model = PPO("MlpPolicy", norm, policy_kwargs=kwargs, device="cpu", seed=0, n_steps=16)
    with torch.no_grad():  # a trained policy's weight sizes: some actions leave the Box
        for p in model.policy.parameters():
            p.add_(0.1 * torch.randn_like(p))
    model.save(tmp_path / "best_model.zip")
    norm.save(str(tmp_path / "best_vecnormalize.pkl"))
    train = {
        "command": "python -m baselines.train.ppo --task straight",
        "args": {
            "task": "straight",
            "config": "configs/train/straight.toml",
            "seed": 0,
            "env": env,
            "eval": {"env": {"duration_s": 1.0}},
        },
        "timesteps": 0,
    }
    (tmp_path / "train.json").write_text(json.dumps(train))
    norm.close()
    return tmp_path / "best_model.zip", tmp_path / "best_vecnormalize.pkl"


def test_export_equals_sb3_predict_on_real_observations(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    import pickle

    from stable_baselines3 import PPO

    model_zip, stats = make_run(tmp_path)
    report = Report(success=0.5, episodes=10, first_seed=10000, source="a test")
    exported = policies.export(model_zip, stats, tmp_path / "out" / "mine", commit="0" * 40,
                               report=report)  # fmt: skip
    policy = policies.load(tmp_path / "out" / "mine.json")
    assert policy.name == "mine" and policy.report == report
    assert policy.metadata["network"]["activation"] == "ReLU"
    # train.json's env with its eval.env on top, then the judged episodes' overrides.
    assert policy.env_kwargs == {
        "reset_noise_scale": 0.2,
        "duration_s": 1.0,
        **policies.JUDGED_OVERRIDES,
    }
    assert exported.metadata == policy.metadata

    model = PPO.load(model_zip, device="cpu")
    with stats.open("rb") as f:
        norm = pickle.load(f)
    obs = real_observations(policy)
    expected, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    assert 0.0 < np.mean(np.abs(expected) == 1.0) < 0.5  # some clipped, most not
    assert np.abs(norm.normalize_obs(obs)).max() == 3.0  # and some observations clipped
    np.testing.assert_allclose(policy(obs), expected, rtol=0, atol=1e-5)

    again = policies.export(model_zip, stats, tmp_path / "again", commit="0" * 40, report=report)
    assert (tmp_path / "again.npz").read_bytes() == (tmp_path / "out" / "mine.npz").read_bytes()
    assert again.metadata["npz_sha256"] == policy.metadata["npz_sha256"]


def test_export_refuses_what_numpy_would_not_reproduce(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    model_zip, stats = make_run(tmp_path, activation="GELU")
    with pytest.raises(ValueError, match="activation GELU"):
        policies.export(model_zip, stats, tmp_path / "gelu", commit="0" * 40,
                        report={"success": 1.0, "episodes": 1, "first_seed": 0})  # fmt: skip
    assert not (tmp_path / "gelu.npz").exists()


# --- Reproducing the report ---------------------------------------------------------------


def test_minimum_successes_is_the_binomial_bound() -> None:
    # 99 of 100: the one-sided 90 % lower bound on the rate is 96.2 %; at that rate, fewer
    # than 17 of 20 successes has probability 0.64 % (fewer than 18: 3.9 %).
    assert Report(0.99, 100, 10000).minimum_successes(20) == 17
    assert Report(0.99, 100, 10000).minimum_successes(20, false_alarm=0.05) == 18
    assert Report(0.5, 100, 0).minimum_successes(20) == 4
    assert Report(0.0, 100, 0).minimum_successes(20) == 0


def test_the_shipped_policies_reproduce_their_reports() -> None:
    # 20 environments side by side in one HexapodVectorEnv, on every core: 7 s on 2 idle
    # cores (75 s beside a training and builds), so not `heavy`.
    for name in policies.available():
        policy = policies.load(name)
        rerun = policy.evaluate(RERUN_EPISODES)
        assert rerun.seeds == tuple(range(10000, 10000 + RERUN_EPISODES))
        needed = policy.report.minimum_successes(RERUN_EPISODES)
        assert rerun.success.sum() >= needed, (
            f"{name}: {rerun.success.sum()} of {RERUN_EPISODES} held-out episodes succeeded "
            f"(seeds {rerun.seeds[0]}-{rerun.seeds[-1]}; failed: "
            f"{[s for s, ok in zip(rerun.seeds, rerun.success, strict=True) if not ok]}); "
            f"its report ({policy.report.success:.0%} of {policy.report.episodes}) needs "
            f"{needed}"
        )


def test_evaluate_runs_each_seed_as_one_env_would(stairs: Policy) -> None:
    rerun = stairs.evaluate(2, seed=10000, duration_s=0.4)  # 10 steps: time-limited episodes
    assert rerun.steps.tolist() == [10, 10] and not rerun.success.any()
    env = stairs.make_env(duration_s=0.4)
    obs, _ = env.reset(seed=10001)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(stairs(obs))
        total, done = total + reward, terminated or truncated
    assert rerun.returns[1] == pytest.approx(total, rel=1e-6)
    vector = stairs.make_vector_env(2)
    assert isinstance(vector, HexapodVectorEnv) and vector.num_envs == 2
    vector.close()
