"""baselines/evaluate/policy.py end to end: a tiny trained policy against the analytic gait."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from hexapod_gym import Config
from hexapod_gym.sb3 import HexapodVecEnv

ROOT = Path(__file__).resolve().parent.parent


def run(command: list[str], **kwargs) -> subprocess.CompletedProcess:
    """`command` from the repository's root, where ``python -m baselines...`` finds the package."""
    return subprocess.run(command, cwd=ROOT, **kwargs)


# Most of these run a script end to end (trainings, evaluations): `make test-fast` leaves them out.
pytestmark = pytest.mark.heavy


def save_tiny_model(folder: Path) -> None:
    """A PPO policy of 128 steps on 1 s straight episodes, as model.zip and vecnormalize.pkl."""
    venv = VecNormalize(HexapodVecEnv(num_envs=2, task="straight", seed=0, duration_s=1.0))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, device="cpu")
    model.learn(128)
    model.save(folder / "model.zip")
    venv.save(folder / "vecnormalize.pkl")


def test_evaluate_compares_a_saved_policy_with_the_gait_and_writes_videos(tmp_path):
    save_tiny_model(tmp_path)  # its VecNormalize statistics beside it: found without a flag
    command = [
        sys.executable,
        "-m",
        "baselines.evaluate.policy",
        "--model",
        str(tmp_path / "model.zip"),
        "--episodes",
        "2",
        "--duration-s",
        "1",
        "--video",
        "--runs",
        str(tmp_path),
    ]
    run(command, check=True, capture_output=True, timeout=240)
    out = tmp_path / "evaluate"
    report = (out / "evaluate.md").read_text()
    assert "| analytic gait |" in report and "| residual PPO |" in report
    assert "| Ended early | Falls |" in report
    assert (out / "evaluate.png").stat().st_size > 1000
    for name in ("analytic_gait.mp4", "residual_PPO.mp4"):
        assert (out / name).stat().st_size > 1000, name
    assert "| Max joint speed / (rad/s) | p99 joint speed / (rad/s) |" in report

    # Per policy: the statistics a later step reads by name, and every episode.
    policies = json.loads((out / "evaluate.json").read_text())["policies"]
    assert list(policies) == ["analytic gait", "residual PPO"]
    for name, policy in policies.items():
        episodes = policy["episodes"]
        assert len(episodes) == 2, name
        assert 0.0 <= policy["success_rate"] <= 1.0, name
        returns = [e["ret"] for e in episodes]
        assert policy["return_mean"] == pytest.approx(sum(returns) / 2), name
        assert policy["return_std"] == pytest.approx(abs(returns[0] - returns[1]) / 2), name
        # Joint speeds of the raw observation: moving, and under the 30 rad/s fault bound.
        fastest = policy["max_joint_speed_rad_s"]
        assert math.isfinite(fastest) and 0.0 < fastest < 30.0, name
        assert fastest == max(e["max_joint_speed_rad_s"] for e in episodes), name
        for e in episodes:
            assert 0.0 < e["p99_joint_speed_rad_s"] <= e["max_joint_speed_rad_s"], name
            assert 0.0 <= e["no_feet_share"] <= e["few_feet_share"] <= 1.0, name
            assert 0.0 <= e["at_cap_share"] <= 1.0, name
            metres = max(abs(e["distance_m"]), 1e-3)
            assert e["energy_per_m_j"] == pytest.approx(e["energy_j"] / metres), name
            assert math.isfinite(e["final_yaw_deg"]), name
        for key in ("final_yaw_deg", "energy_per_m_j", "few_feet_share", "no_feet_share"):
            assert math.isfinite(policy[f"{key}_mean"]), (name, key)
            assert policy[f"{key}_std"] >= 0.0, (name, key)
    # The tripod gait keeps three feet down: within 10 deg of the heading, never airborne.
    gait = policies["analytic gait"]
    assert abs(gait["final_yaw_deg_mean"]) < 10.0 and gait["no_feet_share_mean"] == 0.0


def test_evaluate_at_a_finer_physics_step_keeps_the_control_period_and_episodes(tmp_path):
    # Trained at the shipped 20 ms x 2 (25 Hz control), evaluated at 10 ms x 4 and 2 substeps.
    save_tiny_model(tmp_path)
    command = [
        sys.executable,
        "-m", "baselines.evaluate.policy",
        "--model", str(tmp_path / "model.zip"),
        "--vecnormalize", str(tmp_path / "vecnormalize.pkl"),
        "--episodes", "2",
        "--duration-s", "1",
        "--runs", str(tmp_path),
    ]  # fmt: skip
    finer = [*command, "--physics-dt", "0.01", "--substeps", "2"]
    run(finer, check=True, capture_output=True, timeout=240)
    out = tmp_path / "evaluate"
    summary = json.loads((out / "evaluate.json").read_text())
    assert summary["physics"] == {
        "dt_s": 0.01,
        "substeps": 2,
        "action_repeat": 4,
        "control_dt_s": 0.04,
        "max_episode_steps": 25,
    }
    report = (out / "evaluate.md").read_text()
    assert "Physics step 0.01 s x 4 per 0.04 s control step, 2 solver substep(s)" in report
    episodes = {name: policy["episodes"] for name, policy in summary["policies"].items()}
    assert list(episodes) == ["analytic gait", "residual PPO"]
    for name, eps in episodes.items():
        assert len(eps) == 2, name
        assert all(e["steps"] == 25 or e["ended_early"] for e in eps), name
    assert [e["steps"] for e in episodes["analytic gait"]] == [25, 25]

    # A step that does not divide the 40 ms control period is refused before any episode.
    result = run([*command, "--physics-dt", "0.015"], capture_output=True, text=True)
    assert result.returncode != 0
    assert "--physics-dt 0.015 does not divide the control period 0.04 s" in result.stderr


def test_evaluate_reports_several_models_and_each_episode_is_its_seeds(tmp_path):
    # Two policies (as two training seeds would give), three held-out episodes side by side.
    for name in ("s0", "s1"):
        (tmp_path / name).mkdir()
        save_tiny_model(tmp_path / name)
    command = [
        sys.executable,
        "-m", "baselines.evaluate.policy",
        "--duration-s", "1",
        "--runs", str(tmp_path),
    ]  # fmt: skip
    models = []
    for name in ("s0", "s1"):
        models += ["--model", str(tmp_path / name / "model.zip")]
        models += ["--vecnormalize", str(tmp_path / name / "vecnormalize.pkl")]
    both = [*command, *models, "--episodes", "3", "--name", "both"]
    run(both, check=True, capture_output=True, timeout=240)
    summary = json.loads((tmp_path / "both" / "evaluate.json").read_text())
    policies = summary["policies"]
    assert list(policies) == ["analytic gait", "residual PPO (s0)", "residual PPO (s1)"]
    for policy in policies.values():
        assert {"success_rate", "return_mean", "return_std", "episodes"} <= set(policy)
        assert len(policy["episodes"]) == 3
    over = summary["over_models"]
    each = [policies[n]["success_rate"] for n in ("residual PPO (s0)", "residual PPO (s1)")]
    assert over["policies"] == 2 and over["success_rate_each"] == each
    assert over["success_rate_min"] == min(each)
    means = [policies[n]["return_mean"] for n in ("residual PPO (s0)", "residual PPO (s1)")]
    assert over["return_mean_mean"] == pytest.approx(sum(means) / 2)
    assert "Over the 2 trained policies" in (tmp_path / "both" / "evaluate.md").read_text()

    # Episode 2 of the side-by-side run is the one a run of its own on seed 10002 gives.
    alone = [*command, *models[:4], "--episodes", "1", "--seed", "10002", "--name", "alone"]
    run(alone, check=True, capture_output=True, timeout=240)
    single = json.loads((tmp_path / "alone" / "evaluate.json").read_text())["policies"]
    assert single["analytic gait"]["episodes"][0] == policies["analytic gait"]["episodes"][2]
    # (The policy's batch of 3 and of 1 may round differently in torch's kernels.)
    ret = policies["residual PPO (s0)"]["episodes"][2]["ret"]
    assert single["residual PPO"]["episodes"][0]["ret"] == pytest.approx(ret, rel=1e-3)
    # The three episodes differ (reset noise): seeds matter.
    assert len({e["ret"] for e in policies["analytic gait"]["episodes"]}) == 3

    # A --vecnormalize per --model, or none.
    bad = [*command, *models[:4], "--model", str(tmp_path / "s1" / "model.zip")]
    result = run(bad, capture_output=True, text=True, timeout=240)
    assert result.returncode != 0
    assert "1 --vecnormalize for 2 --model" in result.stderr


def test_train_ppo_checkpoints_resumes_and_its_model_evaluates(tmp_path):
    train = [
        sys.executable,
        "-m", "baselines.train.ppo",
        "--task", "straight",
        "--runs", str(tmp_path),
        "--name", "tiny",
        "--num-envs", "4",
        "--ppo.n-steps", "128",
        "--ppo.batch-size", "256",
        "--ppo.n-epochs", "1",
        "--eval.every-steps", "512",
        "--eval.episodes", "2",
        "--checkpoint.every-steps", "512",
        "--no-progress-bar",
        "--no-tensorboard",
    ]  # fmt: skip
    run([*train, "--total-timesteps", "1024"], check=True, capture_output=True)
    out = tmp_path / "tiny"
    summary = json.loads((out / "train.json").read_text())
    assert summary["timesteps"] == 1024
    # Evaluated at 512 and 1024 steps during training, then once more after the last update,
    # beside the gait on the same seeds (configs/train/straight.toml: noise, randomisation).
    assert [h["timesteps"] for h in summary["history"]] == [512, 1024, 1024]
    assert (out / "curve.png").stat().st_size > 1000  # success and return against wall minutes
    assert summary["gait"]["success_rate"] == 1.0
    assert 1.0 < summary["gait"]["distance_m"] < 1.3
    # A budget inside a rollout stops there (not at the rollout's end, 1024).
    cut = [*("cut" if a == "tiny" else a for a in train), "--total-timesteps", "640"]
    run(cut, check=True, capture_output=True)
    history = json.loads((tmp_path / "cut" / "train.json").read_text())["history"]
    assert [h["timesteps"] for h in history] == [512, 640]
    # Both runs' curves in one figure.
    plot = [sys.executable, "-m", "baselines.train.curves", str(out), str(tmp_path / "cut")]
    run([*plot, "--out", str(tmp_path / "curves.png")], check=True, capture_output=True)
    assert (tmp_path / "curves.png").stat().st_size > 1000
    # ... and against env steps, up to a budget both reached.
    by_steps = [*plot, "--against", "steps", "--until", "512", "--out", str(tmp_path / "s.png")]
    run(by_steps, check=True, capture_output=True)
    assert (tmp_path / "s.png").stat().st_size > 1000
    checkpoint = out / "checkpoints" / "ppo_512_steps.zip"
    assert (out / "checkpoints" / "ppo_vecnormalize_512_steps.pkl").exists()
    # Every model the run wrote has its statistics where evaluation and --resume look.
    from baselines.config import vecnormalize_beside

    for model in [out / "model.zip", out / "best_model.zip", checkpoint]:
        assert vecnormalize_beside(model).exists(), model

    # Resuming continues the step count from the checkpoint's 512.
    resumed = [*train, "--total-timesteps", "1536", "--resume", str(checkpoint)]
    run(resumed, check=True, capture_output=True)
    assert json.loads((out / "train.json").read_text())["timesteps"] == 1536

    # The saved model and its statistics reload and evaluate on the training config's episodes.
    evaluate = [
        sys.executable,
        "-m", "baselines.evaluate.policy",
        "--config", str(ROOT / "configs" / "train" / "straight.toml"),
        "--model", str(out / "model.zip"),
        "--vecnormalize", str(out / "vecnormalize.pkl"),
        "--episodes", "2",
        "--duration-s", "2",
        "--runs", str(tmp_path),
    ]  # fmt: skip
    run(evaluate, check=True, capture_output=True)
    report = (tmp_path / "evaluate" / "evaluate.md").read_text()
    assert "| residual PPO |" in report and "| analytic gait |" in report


def test_train_ppo_rejects_an_unknown_config_key(tmp_path):
    config = tmp_path / "bad.toml"
    config.write_text('task = "straight"\nnum_env = 4\n')
    command = [sys.executable, "-m", "baselines.train.ppo", "--config", str(config)]
    result = run(command, capture_output=True, text=True)
    assert result.returncode != 0
    assert "unknown key 'num_env'" in result.stderr


def test_a_task_without_a_train_config_trains_on_the_built_in_defaults_and_says_so(capsys):
    from baselines import config

    turn = config.parse_args(["--task", "turn"])
    assert (turn.task, turn.config, turn.name) == ("turn", None, "turn")
    assert turn.ppo == config.PPOArgs() and turn.env == {}
    note = capsys.readouterr().err
    assert "trains 'turn'" in note and "built-in defaults" in note
    straight = config.parse_args(["--task", "straight"])
    assert straight.config is not None and straight.config.name == "straight.toml"
    assert straight.ppo != config.PPOArgs() and capsys.readouterr().err == ""
    with pytest.raises(SystemExit, match="no such file"):
        config.parse_args(["--config", "missing.toml"])


def test_a_curriculum_trains_on_its_range_and_is_judged_on_eval_env(tmp_path):
    from baselines.train import ppo as train_ppo

    config = tmp_path / "curriculum.toml"
    config.write_text(
        'task = "stairs"\n[env]\n"task.terrain.rise_range_m" = [0.02, 0.03]\n'
        '"task.reward.lateral" = 2.0\n[eval.env]\n"task.terrain.rise_range_m" = [0.028, 0.028]\n'
    )
    args = train_ppo.parse_args(["--config", str(config)])
    assert args.env["task.terrain.rise_range_m"] == [0.02, 0.03]
    judged = args.judged_env()
    assert judged == {
        "task.terrain.rise_range_m": [0.028, 0.028],
        "task.reward.lateral": 2.0,
        "task.curriculum.enabled": False,  # judged on the whole range, whatever [env] says
        "task.start.along_plan": False,  # and from t = 0
        "task.randomization.physics_dt_s": [],  # and at one physics step
    }
    # A range of one rise is a valid config: the judged episodes all have 28 mm steps.
    stairs = Config("stairs", judged).to_dict()["task"]["terrain"]
    assert stairs["rise_range_m"] == [0.028, 0.028]
    train_ppo.make_venv(args, 1, 0, evaluation=True).close()


def test_finish_trains_its_last_steps_on_finish_env_and_carries_levels_and_statistics(
    tmp_path, monkeypatch
):
    from baselines.train import ppo as train_ppo

    config = tmp_path / "finish.toml"
    config.write_text(
        'task = "stairs"\nnum_envs = 4\ntotal_timesteps = 256\n'
        '[env]\n"task.curriculum.enabled" = true\n"task.curriculum.start_level" = 0.3\n'
        '"task.terrain.rise_range_m" = [0.01, 0.03]\n'
        "[ppo]\nn_steps = 16\nbatch_size = 64\nn_epochs = 1\nanneal_lr = true\n"
        "[eval]\nevery_steps = 64\nepisodes = 1\n[checkpoint]\nevery_steps = 128\n"
        '[finish]\nfrom_steps = 128\nenv = { "task.randomization.physics_dt_s" = [0.01, 0.02] }\n'
    )
    args = train_ppo.parse_args(
        ["--config", str(config), "--runs", str(tmp_path), "--no-progress-bar", "--no-tensorboard"]
    )
    assert train_ppo.learning_stages(args, 0) == [(128, False), (256, True)]
    assert train_ppo.learning_stages(args, 128) == [(256, True)]  # resumed past the switch
    switches, rates = [], []
    finish_on = train_ppo.finish_on

    def recording(args, model, norm, venv):
        venv.set_difficulty([0.1, 0.2, 0.5, 0.9])  # as if the environments had moved apart
        statistics, at = norm.obs_rms, model.num_timesteps
        rates.append(model.policy.optimizer.param_groups[0]["lr"])  # the last update's
        finishing, carried = finish_on(args, model, norm, venv)
        task = finishing.config.to_dict()["task"]
        counts = (statistics.count, carried.obs_rms.count)
        switches.append((at, finishing.difficulty.copy(), task, counts, carried))
        return finishing, carried

    monkeypatch.setattr(train_ppo, "finish_on", recording)
    judge = train_ppo.GaitComparison.judge

    def worse_after_the_switch(self, model, norm, timesteps):
        result = judge(self, model, norm, timesteps)
        if timesteps > 128:
            result["success_rate"], result["return"] = -1.0, -1e9
        return result

    monkeypatch.setattr(train_ppo.GaitComparison, "judge", worse_after_the_switch)
    summary = train_ppo.train(args)
    assert summary["timesteps"] == 256
    # best_model.zip is the finished policy's, however much better the one before scored,
    # and not the one judged at 192 steps, in the finish's first rollout before its update.
    assert [h["timesteps"] for h in summary["history"]] == [64, 128, 192, 256, 256]
    assert PPO.load(tmp_path / "finish" / "best_model.zip").num_timesteps == 256
    [(at, carried_levels, task, counts, carried)] = switches
    assert at == 128
    # The annealed rate falls over the whole run, not to 0 at the switch: the last update
    # before it (at 128 of 256 steps, after the second rollout) ran at half the rate.
    assert rates[0] == pytest.approx(3e-4 * (1 - 128 / 256))
    assert summary["args"]["ppo"]["anneal_lr"]
    assert task["randomization"]["physics_dt_s"] == [0.01, 0.02]
    assert task["curriculum"]["enabled"]  # [env] still holds under [finish.env]
    np.testing.assert_array_equal(carried_levels, [0.1, 0.2, 0.5, 0.9])  # not 0.3 again
    assert counts[0] == counts[1] > 0  # the statistics carried over
    assert carried.obs_rms.count > counts[1] and carried.training  # and went on learning
    # The judged episodes stay at one physics step.
    assert args.judged_env()["task.randomization.physics_dt_s"] == []
    # With restart_curriculum every environment climbs again from the start level.
    restarting = config.read_text().replace(
        "from_steps = 128", "from_steps = 128\nrestart_curriculum = true"
    )
    config.write_text(restarting)
    switches.clear()
    args = train_ppo.parse_args(
        ["--config", str(config), "--runs", str(tmp_path), "--no-progress-bar", "--no-tensorboard"]
    )
    assert train_ppo.train(args)["timesteps"] == 256
    [(at, restarted_levels, _, counts, _)] = switches
    np.testing.assert_array_equal(restarted_levels, [0.3] * 4)
    assert counts[0] == counts[1] > 0  # the statistics carry over all the same
    bad = config.read_text().replace("from_steps = 128", "from_steps = 100")
    config.write_text(bad)
    with pytest.raises(SystemExit, match="not a whole number of rollouts"):
        train_ppo.train(train_ppo.parse_args(["--config", str(config), "--runs", str(tmp_path)]))


def test_training_seeds_have_disjoint_environments_and_the_seed_sets_do_not_overlap():
    from baselines import config

    seeds = config.SeedArgs()
    firsts = [seeds.training_env_seed(s, 64) for s in range(3)]
    environments = [set(range(first, first + 64)) for first in firsts]
    assert not (environments[0] & environments[1] or environments[1] & environments[2])
    spans = seeds.spans()
    for name, span in spans.items():
        for env_seeds in environments:
            assert name == "training" or not env_seeds & set(span), name
    # Every shipped training config names its sets, and they are disjoint.
    for path in sorted((ROOT / "configs" / "train").glob("*.toml")):
        args = config.parse_args(["--config", str(path)])
        args.seeds.check()
        assert args.seeds.held_out == 10_000 and args.seeds.design != args.seeds.held_out, path
    with pytest.raises(SystemExit, match=r"held_out .* overlap"):
        config.SeedArgs(design=10_050).check()
    with pytest.raises(SystemExit, match="seed must be in"):
        seeds.training_env_seed(100, 64)


def test_bench_ppo_splits_ppo_time_into_environment_and_learner(tmp_path):
    config = tmp_path / "tiny.toml"
    config.write_text(
        'task = "straight"\nnum_envs = 4\n[ppo]\nn_steps = 64\nbatch_size = 128\nn_epochs = 1\n'
    )
    table = tmp_path / "bench_ppo.md"
    command = [
        sys.executable,
        "-m", "baselines.bench.ppo",
        "--config", str(config),
        "--repeats", "1",
        "--rollouts", "2",
        "--markdown", str(table),
    ]  # fmt: skip
    run(command, check=True, capture_output=True, timeout=240)
    rows = {
        cells[0]: cells[1:]
        for line in table.read_text().splitlines()
        if line.startswith("| ") and not line.startswith("| VecEnv")
        for cells in [[c.strip() for c in line.strip("|").split("|")]]
    }
    ours, null = rows["HexapodVecEnv"], rows["null VecEnv"]
    fps, us, env_us = (0, 2, 3)
    assert float(ours[fps]) < float(null[fps])
    # The null VecEnv's step is bookkeeping; ours steps rapier worlds, so E dominates.
    assert float(null[env_us]) < 0.1 * float(ours[env_us])
    assert 0 < float(ours[env_us]) < float(ours[us])
    assert 0 < float(rows["ratio ours / null"][0].rstrip("%")) < 100
    assert "stepped alone (no PPO)" in table.read_text()


def test_ppo_vector_trains_saves_and_evaluates_against_the_gait(tmp_path):
    import torch

    command = [
        sys.executable,
        "-m", "baselines.train.ppo_vector",
        "--runs", str(tmp_path),
        "--name", "tiny",
        "--total-timesteps", "512",
        "--num-envs", "2",
        "--num-steps", "128",
        "--eval-episodes", "2",
        "--duration-s", "1",
    ]  # fmt: skip
    run(command, check=True, capture_output=True, timeout=120)
    out = tmp_path / "tiny"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["global_step"] == 512
    # 1 s episodes (25 steps, then a restart step) on 2 environments: about 9 in 256 steps each.
    assert summary["episodes"] >= 10
    assert math.isfinite(summary["final_mean_return"]) and summary["wall_s"] > 0
    for name in ("policy", "gait"):
        result = summary[name]
        assert len(result["returns"]) == 2, name
        assert all(math.isfinite(r) for r in result["returns"]), name
        assert 0.0 < result["max_joint_speed_rad_s"] < 30.0, name
        assert 0.0 <= result["no_feet_share"] <= result["few_feet_share"] <= 1.0, name
    # The held-out seeds are baselines.evaluate.policy's: the gait's episodes there, cut to 1 s.
    assert summary["gait"]["return_std"] > 0 and summary["gait"]["ended_early"] == 0
    assert list((out / "tb").glob("events.out.tfevents.*"))

    # The saved agent and statistics reload; the actor maps a normalised observation.
    saved = torch.load(out / "model.pt", weights_only=False)
    stats = saved["obs_rms"]
    assert stats["mean"].shape == stats["var"].shape == (74,) and stats["count"] > 500
    actor_out = [v for k, v in saved["agent"].items() if k.startswith("actor_mean")][-1]
    assert actor_out.shape == (18,)
    assert all(torch.isfinite(v).all() for v in saved["agent"].values())


def test_evaluate_takes_more_task_keywords_and_reports_the_command(tmp_path):
    # The gait alone on straight_random, its command fixed at the gait's own speed.
    command = [
        sys.executable,
        "-m", "baselines.evaluate.policy",
        "--task", "straight_random",
        "--env", "task.command.forward_speed_m_s=[0.0475, 0.0475]",
        "--env", "reset_noise_scale=0.0",
        "--episodes", "2",
        "--duration-s", "6",
        "--runs", str(tmp_path),
    ]  # fmt: skip
    run(command, check=True, capture_output=True, timeout=240)
    summary = json.loads((tmp_path / "evaluate" / "evaluate.json").read_text())
    episodes = summary["policies"]["analytic gait"]["episodes"]
    assert [e["command_speed_m_s"] for e in episodes] == [pytest.approx(0.0475)] * 2
    # 2 s of full window: the gait tracks its own speed (a slope or push aside).
    assert all(0.0 <= e["speed_error"] < 0.5 for e in episodes), episodes
    assert all(e["deviation_m"] >= 0.0 for e in episodes)
    report = (tmp_path / "evaluate" / "evaluate.md").read_text()
    assert "| Command / (mm/s) | Speed error |" in report and "47.50 +/- 0.00" in report
    bad = run([*command, "--env", "novalue"], capture_output=True, text=True)
    assert bad.returncode != 0 and "expected KEY=VALUE" in bad.stderr


def test_action_noise_measures_what_exploration_costs_the_gait():
    command = [
        sys.executable,
        "-m", "baselines.diagnose.action_noise",
        "--task", "straight_random",
        "--std", "0.37",
        "--groups", "joints", "stride",
        "--episodes", "2",
        "--env", "duration_s=2",
    ]  # fmt: skip
    out = run(command, check=True, capture_output=True, text=True, timeout=240).stdout
    rows = [line.split("|")[1:-1] for line in out.splitlines() if line.startswith("| ")][1:]
    names = [r[0].strip() for r in rows]
    assert names == ["nothing (the gait)", "joints, 0.37", "stride, 0.37"]
    gait, noisy, stride = (float(r[1]) for r in rows)
    assert noisy > 3 * gait > 0, out
    # Noise on the stride alone, through the factors' lag: less, but still more than the gait.
    assert noisy > stride > gait, out
    # One modulation action of a task without modulation: an error that says so.
    no_modulation = [*command[:4], "turn", *command[5:7], "--groups", "stride"]
    failed = run(no_modulation, capture_output=True, text=True, timeout=240)
    assert failed.returncode != 0
    assert "--groups stride needs task.action.modulation.enabled" in failed.stderr


def reward_terms_on_straight_random(*options: str) -> str:
    """baselines/diagnose/reward_terms.py's report on 2 held-out episodes of the training config."""
    command = [
        sys.executable,
        "-m", "baselines.diagnose.reward_terms",
        "--config", str(ROOT / "configs" / "train" / "straight_random.toml"),
        "--episodes", "2",
        *options,
    ]  # fmt: skip
    return run(command, check=True, capture_output=True, text=True, timeout=240).stdout


def test_reward_terms_splits_the_gaits_return_by_term():
    out = reward_terms_on_straight_random()
    lines = out.splitlines()
    assert lines[0] == "analytic gait", out
    total, _, paid = lines[1].removeprefix("  return ").partition(": ")
    terms = {name: float(value) for name, value in (t.split() for t in paid.split(", "))}
    assert "progress" not in terms and terms["speed"] > 0 > terms["lateral"], out
    assert float(total) == pytest.approx(sum(terms.values()), abs=0.02)
    assert "modulation actions: mean [0. 0. 0. 0.]" in out and "mean |a| 0.000" in out
    assert out.count("x:") == 2  # each episode's command and speed error


def test_reward_terms_steering_reference_holds_the_road_the_gait_leaves():
    out = reward_terms_on_straight_random("--steering")
    gait, steering = out.split("\nsteering\n")
    off_road = [float(re.search(r"([0-9.]+) m off the road", part)[1]) for part in (gait, steering)]
    assert off_road[1] < 0.5 * off_road[0], out
    turn_std = float(re.search(r"std \[[^]]*? ([0-9.]+)\]", steering)[1])
    assert turn_std > 0.01, out  # it steers: the turn action moves


def test_anneal_lr_takes_the_learning_rate_linearly_to_zero(tmp_path):
    from baselines.train import ppo as train_ppo

    config = tmp_path / "anneal.toml"
    config.write_text(
        'task = "straight"\n[ppo]\nlearning_rate = 4e-4\nanneal_lr = true\nbatch_size = 512\n'
    )
    args = train_ppo.parse_args(["--config", str(config), "--num-envs", "2"])
    venv = HexapodVecEnv(num_envs=2, task="straight", seed=0, duration_s=1.0)
    annealed, _ = train_ppo.new_model(args, venv)
    # SB3 calls the schedule with the share of the run still to go: 1 at the start.
    rates = [annealed.lr_schedule(left) for left in (1.0, 0.5, 0.0)]
    assert rates == pytest.approx([4e-4, 2e-4, 0.0])
    args.ppo.anneal_lr = False
    constant, _ = train_ppo.new_model(args, venv)
    assert [constant.lr_schedule(left) for left in (1.0, 0.0)] == pytest.approx([4e-4, 4e-4])
    venv.close()


def test_pretrain_clones_the_steering_reference_on_the_clones_own_walk(tmp_path):
    from baselines.references import reference_named
    from baselines.train import ppo as train_ppo
    from baselines.train import pretrain

    config = tmp_path / "clone.toml"
    config.write_text(
        'task = "straight_random"\nnum_envs = 16\n[env]\nduration_s = 4.0\n'
        "[ppo]\nn_steps = 64\nbatch_size = 256\n"
        '[pretrain]\nreference = "steering"\nrounds = 2\nsteps_per_round = 100\n'
        "epochs = 30\nbatch_size = 128\n"
    )
    args = train_ppo.parse_args(["--config", str(config)])
    model, norm = train_ppo.new_model(args, VecMonitor(train_ppo.make_venv(args, 16, 0)))
    steering = reference_named("steering", norm.unwrapped)

    def action_mse() -> float:
        """The policy's deterministic action against the reference's, on a fresh walk of it."""
        walk = pretrain.record(model, norm, steering, use_reference=False, steps=100)
        obs = walk.obs.reshape(-1, walk.obs.shape[-1])
        ours = model.predict(norm.normalize_obs(obs), deterministic=True)[0]
        return float(((ours - steering(obs)) ** 2).mean())

    before = action_mse()
    summary = pretrain.clone_reference(model, norm, args.pretrain, seed=0)
    after = action_mse()
    # The fresh walk's 16 commands are none of the 32 it was fitted on.
    assert after < 0.1 * before, (before, after)
    assert [r["walker"] for r in summary["rounds"]] == ["reference", "clone"]
    assert summary["env_steps"] == 2 * 100 * 16
    assert all(r["episodes"] == 16 for r in summary["rounds"])  # one 4 s episode each
    norm.close()


def test_discounted_returns_stop_at_a_fall_and_go_on_past_the_time_limit():
    from baselines.train.pretrain import Walk, discounted_returns

    steps, gamma = 4, 0.5
    rewards = np.ones((steps, 2))
    rewards[1, 1] = 3.0  # the round's mean reward is 1.25: the rest, for ever, 2.5
    fell, timed_out = np.zeros((steps, 2), dtype=bool), np.zeros((steps, 2), dtype=bool)
    fell[1, 0] = True  # env 0 falls at step 1, then a new episode runs to the round's end
    timed_out[1, 1] = True  # env 1's episode reaches its time limit at step 1, then another
    walk = Walk(np.zeros((steps, 2, 1)), np.zeros((steps, 2, 1)), rewards, fell, timed_out, [])
    returns = discounted_returns(rewards, walk, gamma)
    assert returns[:, 0] == pytest.approx([1.5, 1.0, 2.125, 2.25])
    assert returns[:, 1] == pytest.approx([3.125, 4.25, 2.125, 2.25])


def test_pretrain_names_what_its_reference_needs():
    from baselines.references import reference_named

    straight = HexapodVecEnv(num_envs=1, task="straight", seed=0)
    with pytest.raises(SystemExit, match="needs the observation group"):
        reference_named("steering", straight)
    with pytest.raises(SystemExit, match="modulation"):
        reference_named("feed-forward", straight)
    with pytest.raises(SystemExit, match="unknown reference 'steer'; known: feed-forward"):
        reference_named("steer", straight)
    straight.close()
    blind = HexapodVecEnv(
        num_envs=1, task="course_random", seed=0, **{"task.observation.phase_time_left": False}
    )
    with pytest.raises(SystemExit, match=r"'course' needs the observation group\(s\) \['phase_t"):
        reference_named("course", blind)
    blind.close()


def test_curves_average_a_recipes_seeds_and_keep_recipes_apart():
    from baselines.train.curves import mean_over_seeds

    def evaluation(steps: int, success: float, ret: float) -> dict[str, float]:
        return {"timesteps": steps, "wall_s": steps / 100, "success_rate": success, "return": ret}

    means = mean_over_seeds(
        {
            "mod_s0": [evaluation(10, 0.0, -4.0), evaluation(20, 1.0, 6.0)],
            "mod_s1": [evaluation(10, 0.5, 0.0), evaluation(20, 0.5, 2.0)],
            "mod_s2": [evaluation(10, 1.0, 1.0)],  # stopped early: the mean ends with it
            "mod_start_s0": [evaluation(10, 0.25, 3.0)],
        }
    )
    assert list(means) == ["mod (3 seeds)", "mod_start (1 seed)"]
    assert [h["success_rate"] for h in means["mod (3 seeds)"]] == [0.5]
    assert means["mod (3 seeds)"][0]["return"] == pytest.approx(-1.0)
    assert means["mod_start (1 seed)"] == [evaluation(10, 0.25, 3.0)]


def test_the_high_step_rule_climbs_the_28_mm_risers_that_stop_the_paper_gait():
    from baselines.references import reference_named

    def height_gained_in_15_s(rule: str | None) -> np.ndarray:
        env = HexapodVecEnv(
            num_envs=4,
            task="stairs",
            seed=50_000,
            **{"task.terrain.step_rise_m": 0.028, "task.action.modulation.enabled": True},
        )
        zero = np.zeros((env.num_envs, *env.action_space.shape), np.float32)
        act = reference_named(rule, env) if rule else (lambda _: zero)
        obs = env.reset()
        for _ in range(375):  # 15 s: the gait's front feet meet the first riser in its first stride
            obs, _, done, infos = env.step(act(obs))
            assert not done.any()
        env.close()
        return np.array([info["height_gained"] for info in infos])

    # The paper's gait lifts its feet 25 mm and stands at the first 28 mm riser; at
    # x1.67 (42 mm) the same gait is two or more risers up by 15 s.
    assert height_gained_in_15_s(None).max() < 0.01
    assert height_gained_in_15_s("high-step").min() > 2 * 0.028 - 0.005


def test_the_course_rule_paces_the_turn_by_the_time_left_where_steering_overshoots():
    from baselines.references import reference_named

    def heading_error_at_the_turns_end(rule: str) -> np.ndarray:
        env = HexapodVecEnv(num_envs=8, task="course_random", seed=20)
        act = reference_named(rule, env)
        obs = env.reset()
        for _ in range(899):  # to 35.96 s: the last observation of the 24 + 12 s
            obs, *_ = env.step(act(obs))
        env.close()
        return np.degrees(np.abs(obs[:, env.obs_slices["command"]][:, 1]))

    # Drawn corners of 70-110 deg: the turning gait turns at least half its rate
    # at any action, so a rule blind to the time left turns on past the angle.
    paced, memoryless = (
        heading_error_at_the_turns_end("course"),
        heading_error_at_the_turns_end("steering"),
    )
    assert paced.max() < 6.0, paced
    assert memoryless.min() > 12.0, memoryless


def test_the_course_rule_lowers_its_step_before_the_turn_and_enters_it_upright(monkeypatch):
    from baselines import references

    settle_s = references.COURSE_SETTLE_S

    def ends_entering_the_turn(seed: int, settle: float) -> bool:
        monkeypatch.setattr(references, "COURSE_SETTLE_S", settle)
        env = HexapodVecEnv(num_envs=1, task="course_random", seed=seed)
        act = references.reference_named("course", env)
        obs, ended = env.reset(), False
        for _ in range(650):  # to 26 s: the 24 s straight and the turn's first 2 s
            obs, _, done, _ = env.step(act(obs))
            if ended := bool(done[0]):
                break
        env.close()
        return ended

    # Two design seeds where the step x1.67, carried into the turn by the gait's
    # 0.5 s lift lag, toppled the turn's first tripod at 24.6 s. The rule's settled
    # step was its way round a simulator bug, since fixed (gait::PhaseStart: the turn
    # held a tripod in the air while it lifted the other); now it enters the turn
    # upright either way, and a return of that bug fails here.
    for seed in (50022, 50051):
        assert not ends_entering_the_turn(seed, settle_s), seed
        assert not ends_entering_the_turn(seed, 0.0), seed


def test_train_ppo_with_pretrain_judges_and_saves_the_clone_as_step_0(tmp_path):
    from baselines.train import ppo as train_ppo

    config = tmp_path / "clone.toml"
    config.write_text(
        'task = "straight_random"\nnum_envs = 4\ntotal_timesteps = 256\n[env]\nduration_s = 2.0\n'
        "[ppo]\nn_steps = 64\nbatch_size = 256\n[eval]\nepisodes = 2\nevery_steps = 1_000_000\n"
        '[pretrain]\nreference = "steering"\nrounds = 1\nsteps_per_round = 50\nepochs = 2\n'
    )
    args = train_ppo.parse_args(["--config", str(config), "--runs", str(tmp_path)])
    args.progress_bar = args.tensorboard = False
    summary = train_ppo.train(args)
    assert summary["pretrain"]["env_steps"] == 50 * 4
    assert summary["history"][0]["timesteps"] == 0  # the clone, judged before PPO's first step
    assert [h["timesteps"] for h in summary["history"]][-1] == summary["timesteps"]
    assert (tmp_path / "clone" / "checkpoints" / "ppo_0_steps.zip").exists()
    assert (tmp_path / "clone" / "checkpoints" / "ppo_vecnormalize_0_steps.pkl").exists()


def test_evaluate_reports_a_scripted_reference_beside_the_gait(tmp_path):
    command = [
        sys.executable,
        "-m",
        "baselines.evaluate.policy",
        "--config",
        "configs/train/straight_random_clone.toml",
        "--reference",
        "steering",
        "--episodes",
        "2",
        "--duration-s",
        "8",
        "--env",
        "task.command.forward_speed_m_s=[0.07125,0.07125]",  # 1.5 x the gait's speed
        "--runs",
        str(tmp_path),
    ]
    run(command, check=True, capture_output=True, timeout=240)
    report = json.loads((tmp_path / "evaluate" / "evaluate.json").read_text())
    gait, rule = report["policies"]["analytic gait"], report["policies"]["steering rule (scripted)"]
    assert "over_models" not in report  # a rule is not a training seed
    assert len(rule["episodes"]) == 2
    # The rule's stride walks the command; the gait walks its own 47.5 mm/s, a third short.
    assert gait["speed_error_mean"] > 0.25 and rule["speed_error_mean"] < 0.1, (gait, rule)
    bad = run([*command[:5], "--reference", "steer"], capture_output=True, text=True)
    assert bad.returncode != 0 and "invalid choice 'steer'" in bad.stderr
