"""HexapodEnv: Gymnasium's and SB3's checkers, the documented layout, episodes, seeding."""

from __future__ import annotations

import inspect
import itertools
import pickle
import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hexapod_gym
from conftest import DOCUMENTED_CHECK_ENV_WARNINGS, NOISY, SHORT, SHORT_STEPS
from hexapod_gym import (
    ENV_IDS,
    INFO_KEYS,
    METRICS,
    REWARD_TERMS,
    Config,
    HexapodEnv,
    HexapodVectorEnv,
)
from hexapod_gym._core import SHORTHANDS

REPO = Path(__file__).resolve().parent.parent

ANSI = re.compile(r"\x1b\[[0-9;]*m")


def assert_only_documented_warnings(env: gym.Env) -> None:
    """Gymnasium's check_env passes, warning at most what the env docs list."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    messages = {ANSI.sub("", str(w.message)).removeprefix("WARN: ") for w in caught}
    assert messages <= set(DOCUMENTED_CHECK_ENV_WARNINGS), messages


def test_gymnasium_check_env_passes_with_only_the_documented_warnings(task: str) -> None:
    env = gym.make(ENV_IDS[task]).unwrapped
    assert_only_documented_warnings(env)
    env.close()


def test_sb3_check_env_passes_without_warnings(task: str) -> None:
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = HexapodEnv(task=task)
    sb3_checker.check_env(env)  # filterwarnings = error: any warning fails


def test_spaces_dt_and_names() -> None:
    env = gym.make("hexapod_gym/Straight-v2")
    u = env.unwrapped
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (18,), np.float32)
    assert env.observation_space.shape == (74,)
    assert env.observation_space.dtype == np.float32
    assert u.dt == pytest.approx(0.04)
    assert u.metadata["render_modes"] == ["rgb_array", "human"]
    assert u.metadata["render_fps"] == 25 == round(1 / u.dt)
    assert len(u.obs_names) == 74
    assert u.obs_names[u.obs_slices["joint_angles"]][0] == "joint_angle_leg1_alpha"
    slices = list(u.obs_slices.values())
    assert slices[0].start == 0 and slices[-1].stop == 74
    assert all(a.stop == b.start for a, b in itertools.pairwise(slices))


def test_the_optional_groups_pass_both_checkers_and_see_the_road() -> None:
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(
        "hexapod_gym/Stairs-v2",
        include_route_offset_in_observation=True,
        include_height_scan_in_observation=True,
    )
    u = env.unwrapped
    assert env.observation_space.shape == (88,)
    assert list(u.obs_slices)[-2:] == ["route_offset", "height_scan"]
    assert_only_documented_warnings(u)
    sb3_checker.check_env(HexapodEnv(task="stairs", include_route_offset_in_observation=True))
    # The stairs' road runs along +x through y = 0: the offset is the body's -y.
    obs, info = env.reset(seed=4)
    for _ in range(50):
        obs, *_, info = env.step(np.zeros(18, np.float32))
    forward, left = obs[u.obs_slices["route_offset"]]
    assert np.hypot(forward, left) == pytest.approx(info["deviation"], abs=1e-5)
    assert abs(forward) < 0.1 * np.hypot(forward, left) + 1e-4
    assert np.sign(left) == -np.sign(info["y_position"])
    env.close()


def test_step_info_has_pose_terms_metrics_and_fault_flag() -> None:
    env = HexapodEnv()
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs.shape == (74,)
    assert set(info) == {"x_position", "y_position", "z_position", "roll", "pitch", *METRICS}
    obs, reward, terminated, truncated, info = env.step(np.zeros(18, np.float32))
    assert list(info) == list(INFO_KEYS)
    for term in REWARD_TERMS:
        assert isinstance(info[f"reward_{term}"], float)
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert reward == pytest.approx(sum(info[f"reward_{t}"] for t in REWARD_TERMS), abs=1e-6)
    assert info["physics_error"] is False
    assert 0.05 < info["z_position"] < 0.15
    assert info["foot_forces"].shape == (6,)
    # The robot's weight rests on its feet (mass about 2 kg).
    assert 5.0 < float(info["foot_forces"].sum()) < 60.0


def test_episode_truncates_and_returns_its_last_observation() -> None:
    env = HexapodEnv(**SHORT)
    first, _ = env.reset(seed=0)
    zero = np.zeros(18, np.float32)
    for k in range(1, SHORT_STEPS + 1):
        obs, _, terminated, truncated, info = env.step(zero)
        assert not terminated
        assert truncated == (k == SHORT_STEPS)
    # The returned observation is the ended episode's last, not the next one's first.
    assert not np.array_equal(obs, first)
    assert info["distance"] == pytest.approx(info["x_position"], abs=1e-3)
    again, start = env.reset()
    np.testing.assert_array_equal(again, first)
    assert start["distance"] == 0.0


def test_seeded_resets_are_reproducible_when_noise_is_on() -> None:
    env = HexapodEnv(**NOISY)
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=1)
    c, _ = env.reset(seed=2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # Unseeded resets continue the stream: different starts, reproducible after a seed.
    env.reset(seed=3)
    d, _ = env.reset()
    env.reset(seed=3)
    e, _ = env.reset()
    np.testing.assert_array_equal(d, e)


def test_an_unseeded_first_reset_draws_a_seed() -> None:
    a, _ = HexapodEnv(**NOISY).reset()
    b, _ = HexapodEnv(**NOISY).reset()
    assert not np.array_equal(a, b)


def test_overrides_reach_the_config() -> None:
    env = HexapodEnv(
        task="stairs",
        **{"task.terrain.step_rise_m": 0.03, "robot.servo.stiffness_nm_per_rad": 25},
    )
    values = env.unwrapped.config.to_dict()
    assert values["task"]["terrain"]["step_rise_m"] == 0.03
    assert values["robot"]["servo"]["stiffness_nm_per_rad"] == 25.0
    assert HexapodEnv(duration_s=2.0).max_episode_steps == 50


def test_pickles_by_its_arguments_and_closes_twice() -> None:
    env = HexapodEnv("turn", duration_s=1.0)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.task == "turn" and clone.max_episode_steps == 25
    np.testing.assert_array_equal(clone.reset(seed=0)[0], env.reset(seed=0)[0])
    env.close()
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.step(np.zeros(18, np.float32))


# ---- the env's docstring agrees with the exported layout, the configs and __init__ ----

DOC = inspect.getdoc(HexapodEnv) or ""


def doc_section(title: str) -> str:
    match = re.search(rf"^## {title}\n(.*?)(?=^## |\Z)", DOC, flags=re.S | re.M)
    assert match, title
    return match.group(1)


def table_rows(text: str) -> list[list[str]]:
    rows = [
        [cell.strip() for cell in line.strip().strip("|").split("|")]
        for line in text.splitlines()
        if line.startswith("|") and not line.startswith("|---")
    ]
    return rows


def test_doc_observation_table_matches_the_layout() -> None:
    rows = table_rows(doc_section("Observation Space"))
    entries = [r for r in rows if r[0].isdigit()]
    assert [int(r[0]) for r in entries] == list(range(74))
    assert [r[1].strip("`") for r in entries] == Config().obs_names
    groups = {name: (start, stop) for name, start, stop, _ in Config().obs_groups}
    for num, _, group, *_ in entries:
        assert groups[group][0] <= int(num) < groups[group][1]
    scan = Config(
        "straight",
        {"include_route_offset_in_observation": True, "include_height_scan_in_observation": True},
    )
    assert [g[0] for g in scan.obs_groups[-2:]] == ["route_offset", "height_scan"]
    assert scan.obs_groups[-2][1:3] == (74, 76)
    assert {r[2] for r in rows if r[0] == "74.."} == {"route_offset", "height_scan"}
    group_rows = [r for r in rows if r[0].startswith("`")]
    assert [r[0].strip("`") for r in group_rows] == [g[0] for g in scan.obs_groups]
    for row, (_, start, stop, _) in zip(group_rows, scan.obs_groups, strict=True):
        assert int(row[1]) == stop - start


def test_doc_reward_table_matches_the_terms_and_each_tasks_weights() -> None:
    rows = table_rows(doc_section("Rewards"))
    header, *terms = rows
    assert header[2:] == list(hexapod_gym.TASKS)
    assert [r[0].strip("`") for r in terms] == list(REWARD_TERMS)
    for col, task in enumerate(hexapod_gym.TASKS, start=2):
        weights = Config(task).to_dict()["task"]["reward"]
        for row in terms:
            assert float(row[col]) == weights[row[0].strip("`")], (task, row[0])


def test_doc_action_tables_cover_every_mode() -> None:
    section = doc_section("Action Space")
    modes = re.findall(r"^### `(\w+)`", section, flags=re.M)
    assert modes == ["joint_residual", "foot_residual", "joint_absolute"]
    for mode in modes:
        assert HexapodEnv(**{"task.action.mode": mode}).config.action_mode == mode
    entries = [r for r in table_rows(section) if r[0].isdigit()]
    assert [int(r[0]) for r in entries] == list(range(18)) * 3 + [18, 19, 20, 21]
    limits = Config().to_dict()["robot"]["joint_limits"]
    for row in entries[36:54]:
        low, high = limits[f"{row[2]}_rad"]
        assert row[3] == f"-1 = {low:.4f}" and row[4] == f"1 = {high:.4f}"
    # Gait modulation: four more entries, each with its config key's bounds.
    bounds = Config().to_dict()["task"]["action"]["modulation"]
    for row, key in zip(
        entries[54:], ["stride_scale", "step_height_scale", "period_scale", "turn"], strict=True
    ):
        value = bounds[key]
        low, high = value if isinstance(value, list) else [-value, value]
        assert f"`{key}`" in row[3], row
        assert row[3].startswith(f"{'x' if key != 'turn' else ''}{low:g}"), row
        assert f".. {'x' if key != 'turn' else ''}{high:g} (" in row[3], row
    modulating = Config("straight", {"task.action.modulation.enabled": True})
    assert (Config().action_dim, modulating.action_dim) == (18, 22)
    assert modulating.obs_dim == Config().obs_dim + 8  # previous action and factors in use
    assert modulating.obs_groups[-1][0] == "gait_modulation"


def test_the_tracked_speed_is_observed_as_the_speed_metric() -> None:
    env = HexapodEnv(task="straight_random")
    obs, _ = env.reset(seed=3)
    tracked = env.unwrapped.obs_slices["tracked_speed"]
    assert obs[tracked][0] == 0.0
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(150):
        obs, *_, info = env.step(zero)
        assert obs[tracked][0] == pytest.approx(info["speed"], abs=1e-7)
    # Past the first gait period: the walk's own speed, within the floor's randomisation.
    assert 0.025 < info["speed"] < 0.07, info["speed"]
    assert list(Config("straight_random").obs_groups[-1][:1]) == ["tracked_speed"]


def test_the_time_left_in_the_phase_counts_down_each_phase_of_the_plan() -> None:
    env = HexapodEnv(task="course_random")
    obs, _ = env.reset(seed=5)
    left = env.unwrapped.obs_slices["phase_time_left"]
    assert list(Config("course_random").obs_groups[-1][:1]) == ["phase_time_left"]
    # Table 2's plan: 24 s straight, 12 s turn, 44 s climb; 25 Hz control.
    seen = {0: obs[left][0]}
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for step in range(1, 951):
        obs, *_ = env.step(zero)
        seen[step] = obs[left][0]
    assert seen[0] == pytest.approx(24.0)
    assert seen[300] == pytest.approx(12.0, abs=1e-4)
    assert seen[600] == pytest.approx(12.0, abs=1e-4)  # the turn begins
    assert seen[601] == pytest.approx(12.0 - env.unwrapped.dt, abs=1e-4)
    assert seen[900] == pytest.approx(44.0, abs=1e-4)  # the climb begins
    assert seen[950] == pytest.approx(42.0, abs=1e-4)
    # One phase (the straight task's gait, for ever): it ends with the episode.
    straight = HexapodEnv(task="straight", **{"task.observation.phase_time_left": True})
    obs, _ = straight.reset(seed=0)
    assert obs[straight.unwrapped.obs_slices["phase_time_left"]][0] == pytest.approx(24.0)


def test_doc_arguments_tables_match_the_signature_and_the_shorthands() -> None:
    rows = table_rows(doc_section("Arguments"))
    split = next(i for i, row in enumerate(rows) if row[0] == "Keyword")
    arguments, knobs = rows[1:split], rows[split + 1 :]
    params = inspect.signature(HexapodEnv.__init__).parameters
    names = [
        ("**" + p.name) if p.kind is p.VAR_KEYWORD else p.name
        for p in params.values()
        if p.name != "self"
    ]
    assert [row[0].strip("`") for row in arguments] == [n for n in names if n not in SHORTHANDS]
    for row in arguments:
        name = row[0].strip("`")
        if not name.startswith("**"):
            assert row[2].strip("`") == repr(params[name].default).replace("'", '"')
    # The knobs: the core's shorthands, in its order, each with the paths it sets.
    assert [row[0].strip("`") for row in knobs] == list(SHORTHANDS)
    for name, _, sets in knobs:
        name = name.strip("`")
        assert all(f"`{path}" in sets for path in SHORTHANDS[name]), (name, sets)


@pytest.mark.parametrize("face", ["HexapodEnv", "HexapodVectorEnv", "HexapodVecEnv"])
def test_every_face_takes_the_knobs_as_keywords_and_pickles_them(face: str) -> None:
    make = {
        "HexapodEnv": HexapodEnv,
        "HexapodVectorEnv": lambda **kw: HexapodVectorEnv(2, seed=0, **kw),
        "HexapodVecEnv": lambda **kw: pytest.importorskip("hexapod_gym.sb3").HexapodVecEnv(
            2, seed=0, **kw
        ),
    }[face]
    cls = HexapodEnv if face == "HexapodEnv" else type(make())
    params = inspect.signature(cls.__init__).parameters
    for name in SHORTHANDS:
        assert params[name].kind is inspect.Parameter.KEYWORD_ONLY, name
        assert params[name].default is None, name
    env = make(
        task="stairs",
        duration_s=2.0,
        action_mode="foot_residual",
        reset_noise_scale=0.07,
        reward_weights={"lateral": 2.5},
        include_height_scan_in_observation=True,
        include_route_offset_in_observation=True,
        **{"task.terrain.step_rise_m": 0.025},
    )
    for copy in (env, pickle.loads(pickle.dumps(env))):
        task = copy.config.to_dict()["task"]
        assert copy.max_episode_steps == 50 and copy.config.action_mode == "foot_residual"
        assert task["reset"] == {"joint_noise_rad": 0.07, "yaw_noise_rad": 0.07}
        assert task["reward"]["lateral"] == 2.5 and task["reward"]["heading"] == 1.0
        assert task["terrain"]["step_rise_m"] == 0.025
        assert copy.config.obs_dim == 88  # 74 + route offset (2) + height scan (12)
    env.close()


def test_doc_durations_match_the_registered_episode_lengths() -> None:
    section = doc_section("Episode End")
    steps = [Config(task).max_episode_steps for task in hexapod_gym.TASKS]
    assert steps == [600, 300, 1100, 2000, 600, 2000]
    durations = (
        "(600, 300, 1100 and\n2000 steps of 0.04 s; `straight_random` 24 s, `course_random` 80 s)"
    )
    assert durations in section


def test_a_task_file_of_ones_own_is_read_at_run_time_by_every_face(tmp_path) -> None:
    from hexapod_gym.sb3 import HexapodVecEnv

    shipped = (REPO / "configs" / "tasks" / "straight.toml").read_text()
    # A copy of the shipped task with the progress weight raised tenfold (base.toml: 10).
    mine = tmp_path / "my_straight.toml"
    mine.write_text(shipped.replace("[reward]\n", "[reward]\nprogress = 100.0\n", 1))
    zeros = np.zeros(18, np.float32)

    def progress_rewards(task: str) -> list[float]:
        single = HexapodEnv(task=task, **SHORT)
        single.reset(seed=0)
        vector = HexapodVectorEnv(1, task=task, seed=0, **SHORT)
        vector.reset(seed=0)
        sb3 = HexapodVecEnv(1, task=task, seed=0, **SHORT)
        sb3.reset()
        return [
            single.step(zeros)[4]["reward_progress"],
            float(vector.step(zeros[None])[4]["reward_progress"][0]),
            sb3.step(zeros[None])[3][0]["reward_progress"],
        ]

    shipped_terms, my_terms = progress_rewards("straight"), progress_rewards(str(mine))
    assert shipped_terms[0] > 0 and len(set(shipped_terms)) == 1, shipped_terms
    np.testing.assert_allclose(my_terms, [10 * shipped_terms[0]] * 3, rtol=1e-5)
    assert HexapodEnv(task=str(mine)).task == "straight"
    with pytest.raises(hexapod_gym.ConfigReadError, match=r"no_such\.toml"):
        HexapodEnv(task=str(tmp_path / "no_such.toml"))
    typo = tmp_path / "typo.toml"
    typo.write_text('extends = "straight"\n[reward]\nprogres = 1.0\n')
    with pytest.raises(ValueError, match=r"typo\.toml.*progres"):
        HexapodEnv(task=str(typo))


def test_straight_random_modulates_the_gait_and_commands_a_speed_in_every_face() -> None:
    sb3 = pytest.importorskip("hexapod_gym.sb3")
    env = gym.make(ENV_IDS["straight_random"])
    venv = HexapodVectorEnv(2, task="straight_random", seed=0)
    vec = sb3.HexapodVecEnv(2, task="straight_random", seed=0)
    assert env.action_space.shape == venv.single_action_space.shape == (22,)
    assert vec.action_space.shape == (22,) and venv.action_space.shape == (2, 22)
    obs, info = env.reset(seed=3)
    command = env.unwrapped.obs_slices["command"].start
    assert 0.02375 <= info["command_speed"] <= 0.095
    assert obs[command] == np.float32(info["command_speed"])
    with pytest.raises(hexapod_gym.ActionError, match=r"\(22,\)"):
        env.step(np.zeros(18, dtype=np.float32))
    # The zero action is the paper's gait, its command another episode's matter.
    *_, info = env.step(np.zeros(22, dtype=np.float32))
    assert info["reward_progress"] == 0.0 and info["reward_speed"] >= 0.0
    commands = {
        float(HexapodEnv(task="straight_random").reset(seed=s)[1]["command_speed"])
        for s in range(4)
    }
    assert len(commands) == 4, "each seed its own command"
    for face in (env, venv, vec):
        face.close()


def test_course_random_modulates_the_gait_and_draws_each_episodes_course() -> None:
    venv = HexapodVectorEnv(4, task="course_random", seed=10_000)
    assert venv.single_action_space.shape == (22,)
    assert "route_offset" in venv.obs_slices
    obs, info = venv.reset(seed=10_000)
    heading_error = venv.obs_slices["command"].start + 1
    # All walk along +x first (their headings differ by the reset noise alone).
    np.testing.assert_allclose(obs[:, heading_error] + info["yaw"], 0.0, atol=1e-6)
    actions = np.zeros((4, 22), dtype=np.float32)
    for _ in range(601):  # into the turn: its target heading is each episode's draw
        obs, *_, info = venv.step(actions)
    targets = obs[:, heading_error] + info["yaw"]
    assert np.all((np.radians(70) <= targets) & (targets <= np.radians(110))), targets
    assert len(set(np.round(targets, 4))) == 4, targets
    venv.close()
