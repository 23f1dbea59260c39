"""HexapodVectorEnv: the vector API, both autoreset modes, infos, and equality with N HexapodEnv."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import RecordEpisodeStatistics

from conftest import NOISY, SHORT, SHORT_STEPS, random_actions
from hexapod_gym import INFO_KEYS, HexapodEnv, HexapodVectorEnv


def test_make_vec_returns_the_native_vector_env() -> None:
    venv = gym.make_vec(
        "hexapod_gym/Straight-v2", num_envs=64, vectorization_mode="vector_entry_point"
    )
    assert isinstance(venv, HexapodVectorEnv)
    assert venv.num_envs == 64
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP, "Gymnasium's default"
    assert venv.single_action_space == gym.spaces.Box(-1.0, 1.0, (18,), np.float32)
    assert venv.action_space.shape == (64, 18)
    assert venv.single_observation_space.shape == (74,)
    assert venv.observation_space.shape == (64, 74)
    assert venv.unwrapped.dt == pytest.approx(0.04)
    assert len(venv.unwrapped.obs_names) == 74
    obs, infos = venv.reset(seed=0)
    assert obs.shape == (64, 74) and obs.dtype == np.float32
    assert obs in venv.observation_space
    obs, rewards, terminated, truncated, infos = venv.step(venv.action_space.sample())
    assert rewards.shape == (64,) and terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    for key in INFO_KEYS:
        assert infos[key].shape[0] == 64, key
        assert infos[f"_{key}"].dtype == np.bool_ and infos[f"_{key}"].all(), key
    assert infos["foot_forces"].shape == (64, 6)
    venv.close()
    venv.close()


def test_same_step_autoreset_reports_final_obs_and_final_info() -> None:
    venv = HexapodVectorEnv(num_envs=3, seed=0, autoreset_mode=AutoresetMode.SAME_STEP, **SHORT)
    single = HexapodEnv(**SHORT)
    first, _ = venv.reset(seed=0)
    single.reset(seed=0)
    zeros = np.zeros((3, 18), np.float32)
    for k in range(1, SHORT_STEPS + 1):
        obs, rewards, terminated, truncated, infos = venv.step(zeros)
        last, reward, _, _, single_info = single.step(zeros[0])
        assert truncated.all() == (k == SHORT_STEPS)
        assert ("final_obs" in infos) == (k == SHORT_STEPS)
    assert not terminated.any()
    # Reset inside the step: obs is the next episode's first, final_obs the last of the ended one.
    np.testing.assert_array_equal(obs, first)
    assert infos["_final_obs"].all() and infos["_final_info"].all()
    assert infos["final_obs"].dtype == object
    np.testing.assert_array_equal(infos["final_obs"][0], last)
    final = infos["final_info"]
    assert final["reward_progress"][0] == single_info["reward_progress"]
    assert final["_reward_progress"].all()
    # At the top level, an ended environment has its new episode's start.
    assert (infos["distance"] == 0).all() and infos["_distance"].all()
    assert "reward_progress" not in infos, "every environment restarted, as in SyncVectorEnv"
    assert final["is_success"].dtype == np.bool_ and final["_is_success"].all()
    assert rewards[0] == pytest.approx(reward)


def test_only_ended_environments_are_reset() -> None:
    venv = HexapodVectorEnv(num_envs=2, seed=0, **SHORT)
    venv.reset(seed=0)
    zeros = np.zeros((2, 18), np.float32)
    for _ in range(3):
        venv.step(zeros)
    mid, _ = venv.reset(options={"reset_mask": np.array([True, False])})
    start, _ = HexapodVectorEnv(num_envs=2, seed=0, **SHORT).reset(seed=0)
    np.testing.assert_array_equal(mid[0], start[0])
    assert not np.array_equal(mid[1], start[1])
    # Env 0 restarted: its episode ends 3 steps after env 1's.
    ends = [venv.step(zeros)[3] for _ in range(SHORT_STEPS)]
    assert [bool(e[1]) for e in ends] == [False, True, False, False, False]
    assert [bool(e[0]) for e in ends] == [False, False, False, False, True]
    with pytest.raises(ValueError, match="reset options"):
        venv.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": [1, 0]})


@pytest.mark.parametrize("num_envs", [1, 3])
def test_trajectories_equal_n_separate_envs_with_seed_plus_i(num_envs: int) -> None:
    seed, steps = 11, 2 * SHORT_STEPS + 2  # crosses two episode boundaries
    actions = random_actions(num_envs, steps)
    venv = HexapodVectorEnv(
        num_envs=num_envs, seed=seed, autoreset_mode=AutoresetMode.SAME_STEP, **{**SHORT, **NOISY}
    )
    obs, _ = venv.reset(seed=seed)
    singles = [HexapodEnv(**{**SHORT, **NOISY}) for _ in range(num_envs)]
    firsts = [env.reset(seed=seed + i)[0] for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(firsts))
    for t in range(steps):
        obs, rewards, terminated, truncated, infos = venv.step(actions[t])
        for i, env in enumerate(singles):
            o, r, te, tr, info = env.step(actions[t, i])
            assert (te, tr) == (terminated[i], truncated[i])
            assert r == pytest.approx(rewards[i], abs=0)
            if te or tr:
                np.testing.assert_array_equal(infos["final_obs"][i], o)
                assert infos["final_info"]["x_position"][i] == info["x_position"]
                o, _ = env.reset()
            else:
                assert infos["x_position"][i] == info["x_position"]
            np.testing.assert_array_equal(obs[i], o)


def test_results_do_not_depend_on_the_thread_count() -> None:
    actions = random_actions(4, 6)
    streams = []
    for threads in (1, 2):
        venv = HexapodVectorEnv(num_envs=4, num_threads=threads, seed=5, **NOISY)
        assert venv.unwrapped.num_threads == threads
        stream = [venv.reset(seed=5)[0]]
        stream += [venv.step(a)[0] for a in actions]
        streams.append(np.stack(stream))
    np.testing.assert_array_equal(streams[0], streams[1])


def test_per_environment_seeds_and_a_seed_list() -> None:
    venv = HexapodVectorEnv(num_envs=3, **NOISY)
    by_base, _ = venv.reset(seed=7)
    by_list, _ = venv.reset(seed=[7, 8, 9])
    np.testing.assert_array_equal(by_base, by_list)
    mixed, _ = venv.reset(seed=[9, None, 7])
    np.testing.assert_array_equal(mixed[0], by_base[2])
    np.testing.assert_array_equal(mixed[2], by_base[0])
    with pytest.raises(ValueError, match="expected 3 seeds"):
        venv.reset(seed=[1, 2])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_record_episode_statistics_sees_the_episodes(mode: AutoresetMode) -> None:
    venv = RecordEpisodeStatistics(
        HexapodVectorEnv(num_envs=2, seed=0, autoreset_mode=mode, **SHORT)
    )
    venv.reset(seed=0)
    for _ in range(SHORT_STEPS):
        *_, infos = venv.step(np.zeros((2, 18), np.float32))
    assert infos["_episode"].all()
    np.testing.assert_array_equal(infos["episode"]["l"], [SHORT_STEPS, SHORT_STEPS])


def test_make_vec_max_episode_steps_truncates_like_time_limit() -> None:
    venv = gym.make_vec(
        "hexapod_gym/Turn-v2",
        num_envs=2,
        vectorization_mode="vector_entry_point",
        max_episode_steps=3,
    )
    venv.reset(seed=0)
    truncated = [venv.step(np.zeros((2, 18), np.float32))[3].all() for _ in range(3)]
    assert truncated == [False, False, True]
    # The registered value (300) does not lengthen a shorter duration_s.
    short = gym.make_vec(
        "hexapod_gym/Turn-v2", num_envs=1, vectorization_mode="vector_entry_point", **SHORT
    )
    assert short.unwrapped.max_episode_steps == SHORT_STEPS


# ---- NEXT_STEP autoreset ----


def step_both_and_compare(
    ours: gym.vector.VectorEnv, sync: gym.vector.VectorEnv, action: np.ndarray, k: int
) -> tuple[dict, dict]:
    """Steps both; asserts equal observations, rewards, terminations, truncations; the infos."""
    step, sync_step = ours.step(action), sync.step(action)
    for ours_part, sync_part in zip(step[:4], sync_step[:4], strict=True):
        np.testing.assert_array_equal(ours_part, sync_part, err_msg=f"step {k}")
    return step[4], sync_step[4]


def test_next_step_autoreset_equals_sync_vector_env_step_for_step() -> None:
    kwargs = {**SHORT, **NOISY}
    ours = gym.make_vec(
        "hexapod_gym/Straight-v2", num_envs=3, autoreset_mode=AutoresetMode.NEXT_STEP, **kwargs
    )
    assert isinstance(ours, HexapodVectorEnv)
    assert ours.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    sync = gym.vector.SyncVectorEnv(
        [lambda: HexapodEnv(**kwargs) for _ in range(3)], autoreset_mode=AutoresetMode.NEXT_STEP
    )
    obs, _ = ours.reset(seed=4)
    sync_obs, _ = sync.reset(seed=4)
    np.testing.assert_array_equal(obs, sync_obs)
    actions = random_actions(3, 2 * SHORT_STEPS + 3, seed=5)
    restarts = 0
    for k, action in enumerate(actions):
        infos, sync_infos = step_both_and_compare(ours, sync, action, k)
        assert set(infos) == set(sync_infos), k
        keys = {"x_position", "distance", "reward_progress", "foot_forces", "is_success"}
        for key in keys & set(infos):
            np.testing.assert_array_equal(infos[f"_{key}"], sync_infos[f"_{key}"], err_msg=key)
            np.testing.assert_array_equal(infos[key], sync_infos[key], err_msg=key)
        assert "final_obs" not in infos
        restarts += 3 - int(infos.get("_reward_progress", np.zeros(3, np.bool_)).sum())
    assert restarts == 6, "each of the 3 environments restarted twice"


def test_next_step_autoreset_takes_gymnasiums_vector_observation_wrappers() -> None:
    from gymnasium.wrappers.vector import NormalizeObservation

    # Gymnasium 1.4 raises ValueError naming autoreset_mode; 1.2 (ray's pin) asserts.
    with pytest.raises((ValueError, AssertionError)):
        NormalizeObservation(
            HexapodVectorEnv(num_envs=2, seed=0, autoreset_mode=AutoresetMode.SAME_STEP, **SHORT)
        )
    venv = NormalizeObservation(HexapodVectorEnv(num_envs=2, seed=0, **SHORT))
    venv.reset(seed=0)
    for _ in range(SHORT_STEPS + 2):
        obs, *_ = venv.step(np.zeros((2, 18), np.float32))
    assert np.isfinite(obs).all() and np.abs(obs).max() < 10.0
    with pytest.raises(ValueError, match=r"autoreset_mode: expected AutoresetMode\.SAME_STEP"):
        HexapodVectorEnv(num_envs=2, autoreset_mode=AutoresetMode.DISABLED)
    with pytest.raises(ValueError, match="got 'next'"):
        HexapodVectorEnv(num_envs=2, autoreset_mode="next")


def test_gymnasiums_vector_wrappers_on_the_default_make_vec_equal_sync_vector_env() -> None:
    from gymnasium.wrappers.vector import ClipAction, NormalizeObservation

    def wrapped(venv: gym.vector.VectorEnv) -> gym.vector.VectorEnv:
        return NormalizeObservation(ClipAction(RecordEpisodeStatistics(venv)))

    kwargs = {**SHORT, **NOISY}
    ours = wrapped(
        gym.make_vec(
            "hexapod_gym/Stairs-v2", num_envs=3, vectorization_mode="vector_entry_point", **kwargs
        )
    )
    sync = wrapped(
        gym.make_vec("hexapod_gym/Stairs-v2", num_envs=3, vectorization_mode="sync", **kwargs)
    )
    assert isinstance(ours.unwrapped, HexapodVectorEnv)
    np.testing.assert_array_equal(ours.reset(seed=8)[0], sync.reset(seed=8)[0])
    # Actions beyond the Box, so that ClipAction has work to do.
    actions = 2.0 * random_actions(3, 3 * SHORT_STEPS + 2, seed=9)
    episodes = 0
    for k, action in enumerate(actions):
        infos, sync_infos = step_both_and_compare(ours, sync, action, k)
        assert ("episode" in infos) == ("episode" in sync_infos), k
        if "episode" in infos:
            np.testing.assert_array_equal(infos["_episode"], sync_infos["_episode"])
            for stat in ("r", "l"):
                np.testing.assert_array_equal(infos["episode"][stat], sync_infos["episode"][stat])
            episodes += int(infos["_episode"].sum())
        if "action_clipped" in infos:  # not on a restart step, which ignores its action
            assert (infos["action_clipped"] == 0).all(), "ClipAction clipped before the env"
    assert episodes == 9, "3 environments, 3 episodes each"


def test_the_core_gives_one_info_as_columns_and_as_rows_alike() -> None:
    # Every face's info comes from the core's one layout: the vector face's columns
    # and the per-environment dicts of HexapodEnv and the SB3 face are the same values.
    from hexapod_gym._core import START_INFO_KEYS, Config, VecCore

    core = VecCore(Config("straight", NOISY), num_envs=3, num_threads=2, seed=4)
    batch = core.step(random_actions(3, 1)[0])
    columns, rows = batch.info(), batch.info_rows()
    assert list(columns) == list(INFO_KEYS) and [list(r) for r in rows] == [list(INFO_KEYS)] * 3
    for i, row in enumerate(rows):
        for key in INFO_KEYS:
            np.testing.assert_array_equal(columns[key][i], row[key], err_msg=key)
        assert type(row["physics_error"]) is bool and type(row["action_clipped"]) is int
    assert columns["x_position"].dtype == np.float32 and columns["foot_forces"].shape == (3, 6)
    starts = core.start_info()
    assert list(starts) == list(START_INFO_KEYS) == [k for k in INFO_KEYS if k in starts]
    # Before any reset the current state is the step's: the start info reads it.
    np.testing.assert_array_equal(starts["distance"], columns["distance"])
    assert core.start_info_rows()[2]["yaw"] == pytest.approx(float(columns["yaw"][2]))
