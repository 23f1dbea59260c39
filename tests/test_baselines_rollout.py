"""baselines.rollout: the rollout and episode statistics every job uses, in process."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from baselines import rollout

#: 1 s episodes (25 control steps) with reset noise: seeds give different episodes.
SHORT = {"duration_s": 1.0, "reset_noise_scale": 0.05}


class Flail:
    """Seeded uniform actions on every joint: a policy that falls now and then."""

    def __init__(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple:
        return self.rng.uniform(-1, 1, (len(observation), 18)).astype(np.float32), None


def test_episode_k_of_a_batch_is_the_one_environment_on_seed_plus_k() -> None:
    batch = rollout.first_episodes(rollout.make_env("straight", 3, 500, SHORT))
    alone = rollout.first_episodes(rollout.make_env("straight", 1, 502, SHORT))
    assert len(batch) == 3 and batch[2] == alone[0]
    assert len({e.ret for e in batch}) == 3  # the seeds matter
    assert all(e.steps == 25 and not e.ended_early for e in batch)


def test_feet_down_are_the_cores_contacts_and_terms_sum_to_the_return() -> None:
    env = rollout.make_env("stairs", 4, 7, {**SHORT, "duration_s": 4.0})
    forces: list[np.ndarray] = []

    def keep(step: rollout.Step) -> None:
        forces.append(np.array([info["foot_forces"] for info in step.infos]))
        assert step.last_obs.shape == (4, env.observation_space.shape[0])

    episodes = rollout.first_episodes(env, Flail(0), on_step=keep)
    for i, e in enumerate(episodes):
        # The observation's foot_contacts: a foot's normal force above the core's 0.1 N.
        down = np.count_nonzero(np.stack(forces)[: e.steps, i] > 0.1, axis=1)
        assert (e.few_feet_steps, e.no_feet_steps) == (np.sum(down < 3), np.sum(down == 0))
        assert sum(e.reward_terms.values()) == pytest.approx(e.ret, abs=1e-4)
        assert e.few_feet_share == e.few_feet_steps / e.steps
    assert any(e.few_feet_steps for e in episodes)  # flailing lifts feet
    summary = rollout.summarise(episodes)
    assert summary["return_mean"] == pytest.approx(np.mean([e.ret for e in episodes]))
    assert summary["few_feet_share_mean"] == pytest.approx(
        np.mean([e.few_feet_share for e in episodes])
    )
    brief = rollout.headline(episodes)
    assert brief["return"] == summary["return_mean"]
    assert brief["success_rate"] == summary["success_rate"]
    record = episodes[0].record()
    assert record["energy_per_m_j"] == episodes[0].energy_per_m_j and "reward_terms" in record


def test_an_episode_ended_by_the_task_is_not_time_limited() -> None:
    assert rollout.time_limited({"TimeLimit.truncated": True})
    assert not rollout.time_limited({"TimeLimit.truncated": False})
    assert not rollout.time_limited({})


def test_evaluation_finds_each_models_statistics_beside_it(tmp_path, capsys) -> None:
    from baselines.evaluate.policy import statistics_of

    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    saved = [
        run / "best_vecnormalize.pkl",
        run / "vecnormalize.pkl",
        run / "checkpoints" / "ppo_vecnormalize_512_steps.pkl",
    ]
    for path in saved:
        path.touch()
    models = [run / "best_model.zip", run / "model.zip", run / "checkpoints" / "ppo_512_steps.zip"]
    assert statistics_of(models, []) == saved
    # Given ones win; one per model or none.
    assert statistics_of(models[:1], [tmp_path / "x.pkl"]) == [tmp_path / "x.pkl"]
    with pytest.raises(SystemExit, match="1 --vecnormalize for 2 --model"):
        statistics_of(models[:2], [tmp_path / "x.pkl"])
    # A model saved without statistics sees raw observations, and a note says so.
    assert statistics_of([tmp_path / "model.zip"], []) == [None]
    assert "sees raw observations" in capsys.readouterr().err


def test_a_runs_folder_as_model_means_its_best_model_then_its_last(tmp_path) -> None:
    from baselines.config import checkpoint_of

    run = tmp_path / "run"
    run.mkdir()
    with pytest.raises(SystemExit, match=r"without best_model\.zip or model\.zip"):
        checkpoint_of(run)
    (run / "model.zip").touch()
    assert checkpoint_of(run) == run / "model.zip"
    (run / "best_model.zip").touch()
    assert checkpoint_of(run) == run / "best_model.zip"
    assert checkpoint_of(run / "model.zip") == run / "model.zip"  # a file is itself
