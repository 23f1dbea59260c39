"""baselines/evaluate.py end to end: a tiny trained policy against the analytic gait."""

import subprocess
import sys
from pathlib import Path

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from hexapod_gym.sb3 import HexapodVecEnv

BASELINES = Path(__file__).resolve().parent.parent / "baselines"


def test_evaluate_compares_a_saved_policy_with_the_gait_and_writes_videos(tmp_path):
    venv = VecNormalize(HexapodVecEnv(num_envs=2, task="straight", seed=0, duration_s=1.0))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, device="cpu")
    model.learn(128)
    model.save(tmp_path / "model.zip")
    venv.save(tmp_path / "vecnormalize.pkl")
    command = [
        sys.executable,
        str(BASELINES / "evaluate.py"),
        "--model",
        str(tmp_path / "model.zip"),
        "--vecnormalize",
        str(tmp_path / "vecnormalize.pkl"),
        "--episodes",
        "2",
        "--duration-s",
        "1",
        "--video",
        "--runs",
        str(tmp_path),
    ]
    subprocess.run(command, check=True, capture_output=True, timeout=240)
    out = tmp_path / "evaluate"
    report = (out / "evaluate.md").read_text()
    assert "| analytic gait |" in report and "| residual PPO |" in report
    assert (out / "evaluate.png").stat().st_size > 1000
    for name in ("analytic_gait.mp4", "residual_PPO.mp4"):
        assert (out / name).stat().st_size > 1000, name
