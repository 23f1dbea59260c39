"""Reliability from Python (docs/RELIABILITY.md): bad input at every door, physics
faults, caught panics, determinism, soak, memory, pickling, and property tests.

Each bad input raises an exception naming what was wrong and leaves the
environment usable; nothing aborts the interpreter or returns a non-finite value.
The 2-million-step soak is marked ``slow`` and runs only with ``HEXAPOD_SLOW=1``;
the 200k-step soak runs by default (under a minute on 2 cores).
"""

from __future__ import annotations

import copy
import gc
import os
import pickle
import subprocess
import sys
import time
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hexapod_gym
from conftest import NOISY, random_actions
from hexapod_gym import (
    ActionError,
    Config,
    ConfigError,
    EnvPanicError,
    HexapodEnv,
    HexapodError,
    HexapodVectorEnv,
    UnknownKeyError,
    VecCore,
)

SAME_STEP = AutoresetMode.SAME_STEP

sb3 = pytest.importorskip("hexapod_gym.sb3")

SLOW = os.environ.get("HEXAPOD_SLOW") == "1"
slow = pytest.mark.skipif(not SLOW, reason="slow soak: set HEXAPOD_SLOW=1 to run it")

#: Property tests: few examples (each builds environments), no deadline, no database
#: files in the work tree.
PROPERTY = settings(
    max_examples=25,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def rss_mb() -> float:
    """Resident memory of this process in MB (Linux /proc)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def assert_finite(*arrays: Any) -> None:
    for a in arrays:
        assert np.isfinite(np.asarray(a, dtype=np.float64)).all(), a


# ---- reset: seeds and options ----

BAD_SEEDS: list[tuple[Any, type[Exception]]] = [
    ("1", Exception),
    (1.5, Exception),
    (-1, Exception),
    (2**64, Exception),
    (object(), Exception),
]


@pytest.mark.parametrize(("seed", "error"), BAD_SEEDS, ids=[repr(s[0])[:12] for s in BAD_SEEDS])
def test_bad_seeds_raise_a_clear_error_and_the_env_resets_fine_after(seed: Any, error: Any) -> None:
    single, vector = HexapodEnv(**NOISY), HexapodVectorEnv(2, seed=0, **NOISY)
    venv = sb3.HexapodVecEnv(2, seed=0, **NOISY)
    for reset in (
        lambda: single.reset(seed=seed),
        lambda: vector.reset(seed=seed),
        lambda: (venv.seed(seed), venv.reset()),
    ):
        with pytest.raises(error) as info:
            reset()
        assert "seed" in str(info.value).lower(), info.value
    # Usable, and a good seed after a bad one gives the seed's trajectory.
    np.testing.assert_array_equal(single.reset(seed=3)[0], HexapodEnv(**NOISY).reset(seed=3)[0])
    twin = HexapodVectorEnv(2, seed=0, **NOISY)
    np.testing.assert_array_equal(vector.reset(seed=3)[0], twin.reset(seed=3)[0])
    venv.seed(3)
    np.testing.assert_array_equal(venv.reset(), vector.reset(seed=3)[0])


def test_unknown_reset_options_are_named_and_the_env_resets_fine_after() -> None:
    single, vector = HexapodEnv(), HexapodVectorEnv(2, seed=0)
    venv = sb3.HexapodVecEnv(2, seed=0)
    with pytest.raises(
        ValueError, match=r"reset options \['speed'\] are not supported \(supported: state\)"
    ):
        single.reset(options={"speed": 1})
    with pytest.raises(
        ValueError, match=r"\['speed'\] are not supported \(supported: reset_mask\)"
    ):
        vector.reset(options={"speed": 1, "reset_mask": np.ones(2, bool)})
    with pytest.raises(ValueError, match="expected a bool array of shape \\(2,\\)"):
        vector.reset(options={"reset_mask": [1, 0]})
    venv.set_options({"speed": 1})
    with pytest.raises(ValueError, match=r"\['speed'\] are not supported"):
        venv.reset()
    venv.set_options(None)
    assert single.reset(seed=0)[0].shape == (74,)
    assert vector.reset(seed=0)[0].shape == (2, 74)
    assert venv.reset().shape == (2, 74)


# ---- actions: far out of bounds, every dtype and layout ----


@pytest.mark.parametrize("face", ["single", "vector", "sb3"])
def test_far_out_of_bounds_actions_are_clipped_and_counted_in_info(face: str) -> None:
    actions = random_actions(2, 1, seed=4)[0]
    wild = actions.copy()
    wild[0, [0, 5, 17]] = [1e30, -7.0, 1.0001]
    wild[1, 3] = np.finfo(np.float32).max
    clipped = np.clip(wild, -1.0, 1.0)
    if face == "single":
        env, twin = HexapodEnv(), HexapodEnv()
        env.reset(seed=0)
        twin.reset(seed=0)
        obs, _, _, _, info = env.step(wild[0])
        obs_twin, _, _, _, info_twin = twin.step(clipped[0])
        assert info["action_clipped"] == 3 and info_twin["action_clipped"] == 0
        assert type(info["action_clipped"]) is int
    elif face == "vector":
        env, twin = HexapodVectorEnv(2, seed=0), HexapodVectorEnv(2, seed=0)
        obs, _, _, _, info = env.step(wild)
        obs_twin, _, _, _, _ = twin.step(clipped)
        np.testing.assert_array_equal(info["action_clipped"], [3, 1])
        assert info["_action_clipped"].all()
    else:
        env, twin = sb3.HexapodVecEnv(2, seed=0), sb3.HexapodVecEnv(2, seed=0)
        env.reset()
        twin.reset()
        obs, _, _, infos = env.step(wild)
        obs_twin, _, _, _ = twin.step(clipped)
        assert [i["action_clipped"] for i in infos] == [3, 1]
    np.testing.assert_array_equal(obs, obs_twin)


def test_float64_beyond_float32_is_inf_and_rejected_naming_the_entry() -> None:
    env = HexapodEnv()
    env.reset(seed=0)
    a = np.zeros(18)
    a[9] = 1e300
    with pytest.raises(
        ActionError, match=r"action: environment 0: entry 9 is inf \(actions must be finite\)"
    ):
        env.step(a)
    # The message does not repeat its prefix.
    with pytest.raises(ActionError) as info:
        env.step(np.full(18, np.nan, np.float32))
    assert str(info.value).count("action:") == 1, info.value
    assert env.step(np.zeros(18, np.float32))[0].shape == (74,)


@pytest.mark.parametrize(
    "convert",
    [
        lambda a: a.astype(">f4"),  # byte-swapped
        lambda a: a.astype(np.float16),
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],  # strided view
        lambda a: np.require(a, requirements="F"),
        lambda a: _readonly(a),
    ],
    ids=["big-endian", "float16", "strided", "fortran", "read-only"],
)
def test_other_layouts_and_dtypes_step_as_float32(convert: Any) -> None:
    actions = random_actions(2, 1, seed=5)[0]
    env, twin = HexapodVectorEnv(2, seed=1), HexapodVectorEnv(2, seed=1)
    expected = np.asarray(convert(actions), dtype=np.float32)
    np.testing.assert_array_equal(env.step(convert(actions))[0], twin.step(expected)[0])


def _readonly(a: np.ndarray) -> np.ndarray:
    b = a.copy()
    b.flags.writeable = False
    return b


# ---- configuration: every key, wrong type ----


@pytest.mark.parametrize("task", hexapod_gym.TASKS)
def test_every_override_key_with_a_wrong_type_names_the_key(task: str) -> None:
    keys = Config(task).override_keys()
    assert len(keys) > 60
    for key in keys:
        value: Any = Config(task).to_dict()
        for part in key.split("."):
            value = value.get(part)  # None: an optional field that is unset
            if value is None:
                break
        wrong = 1.5 if isinstance(value, str) else "oops"
        with pytest.raises(ConfigError) as info:
            Config(task, {key: wrong})
        assert key in str(info.value), (key, str(info.value))
    # An unknown key is a TypeError that lists the valid keys.
    with pytest.raises(UnknownKeyError, match="valid keys: "):
        Config(task, {"no_such_key_m": 1.0})


def test_physics_values_that_blow_up_are_rejected_with_a_reason() -> None:
    cases = {
        "robot.links.coxa_mass_kg": (1e-9, "must be >= 0.001 kg"),
        "robot.body.mass_kg": (1e-12, "must be >= 0.01 kg"),
        "robot.links.radius_m": (1e-5, "too little inertia"),
        "robot.physics.dt_s": (0.5, "physics.dt_s: must be in [0.0001, "),
        "robot.physics.length_unit_m": (10.0, "must be in [0.001, 1]"),
        "robot.contact.static_friction": (3.0, "must be in [0, 2]"),
        "robot.gait.straight.foot_nominal_m": ([0.3, 0.0, -0.077], "outside the leg's workspace"),
    }
    for key, (value, reason) in cases.items():
        with pytest.raises(ConfigError) as info:
            HexapodEnv(**{key: value})
        assert reason in str(info.value), (key, str(info.value))
    # Absurd but stable gains are accepted and run finite (implicit springs).
    env = HexapodEnv(
        **{"robot.servo.stiffness_nm_per_rad": 1e9, "robot.servo.torque_limit_nm": 1e6}
    )
    env.reset(seed=0)
    for a in random_actions(1, 20)[:, 0]:
        obs, reward, *_ = env.step(a)
        assert_finite(obs, reward)


# ---- physics faults and panics ----


def test_a_physics_fault_truncates_that_episode_resets_it_and_is_counted() -> None:
    # SAME_STEP: the faulted episode's last observation and info come in final_obs/final_info.
    env, twin = (HexapodVectorEnv(3, seed=2, autoreset_mode=SAME_STEP, **NOISY) for _ in range(2))
    actions = random_actions(3, 3, seed=1)
    env.step(actions[0])
    twin.step(actions[0])
    env._live_core()._corrupt_state(1)
    obs, rewards, terminated, truncated, infos = env.step(actions[1])
    obs_twin, rewards_twin, *_ = twin.step(actions[1])
    # Truncated, not terminated: the simulator failed, not the robot.
    assert truncated.tolist() == [False, True, False]
    assert not terminated.any()
    assert infos["_final_info"].tolist() == [False, True, False]
    assert infos["final_info"]["physics_error"].tolist() == [False, True, False]
    assert rewards[1] == 0.0
    assert_finite(obs, rewards, infos["final_obs"][1])
    np.testing.assert_array_equal(obs[[0, 2]], obs_twin[[0, 2]])
    np.testing.assert_array_equal(rewards[[0, 2]], rewards_twin[[0, 2]])
    assert env.physics_error_count == 1 and twin.physics_error_count == 0
    assert env._live_core().episode_steps().tolist() == [2, 0, 2]
    env.step(actions[2])  # env 1 runs its new episode

    single = HexapodEnv()
    single.reset(seed=0)
    *_, sound = single.step(np.zeros(18, np.float32))
    single._live_core()._corrupt_state(0)
    obs, reward, terminated, truncated, info = single.step(np.zeros(18, np.float32))
    assert truncated and not terminated and info["physics_error"] and reward == 0.0
    assert_finite(obs)
    # The info of the faulted step keeps the last sound pose and forces: no jump to 0.
    assert sound["z_position"] > 0.05
    for key in ("x_position", "y_position", "z_position", "distance"):
        assert info[key] == sound[key], key
    np.testing.assert_array_equal(info["foot_forces"], sound["foot_forces"])
    assert single.physics_error_count == 1
    assert single.reset(seed=0)[0].shape == (74,)

    venv = sb3.HexapodVecEnv(2, seed=0)
    venv.reset()
    venv._live_core()._corrupt_state(0)
    obs, rewards, dones, infos = venv.step(np.zeros((2, 18), np.float32))
    assert dones.tolist() == [True, False] and infos[0]["physics_error"]
    # SB3's convention for a truncation: PPO bootstraps from the terminal observation.
    assert infos[0]["TimeLimit.truncated"] is True
    assert_finite(obs, infos[0]["terminal_observation"])
    assert venv.physics_error_count == 1


@pytest.mark.parametrize("face", ["single", "vector", "sb3"])
def test_a_rust_panic_is_a_python_exception_naming_the_env(face: str) -> None:
    index = 0 if face == "single" else 2
    if face == "single":
        env: Any = HexapodEnv()
        env.reset(seed=0)

        def step() -> Any:
            return env.step(np.zeros(18, np.float32))
    elif face == "vector":
        env = HexapodVectorEnv(4, seed=0, num_threads=2)

        def step() -> Any:
            return env.step(np.zeros((4, 18), np.float32))
    else:
        env = sb3.HexapodVecEnv(4, seed=0, num_threads=2)
        env.reset()

        def step() -> Any:
            return env.step(np.zeros((4, 18), np.float32))

    step()
    env._live_core()._panic_at_next_step(index)
    with pytest.raises(EnvPanicError) as info:
        step()
    message = str(info.value)
    assert message.startswith(f"environment {index}: the simulation panicked"), message
    assert "that environment was reset" in message
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, HexapodError)
    assert env.panic_count == 1
    # The interpreter is alive and the env steps on, the panicked one from a new episode.
    for _ in range(3):
        assert_finite(step()[0])
    assert env._live_core().episode_steps()[index] == 3
    with pytest.raises(IndexError, match="environment 9 does not exist"):
        env._live_core()._panic_at_next_step(9)


# ---- determinism ----

TRAJECTORY = """
import hashlib, sys
import numpy as np
from hexapod_gym import HexapodVectorEnv
threads = int(sys.argv[1])
env = HexapodVectorEnv(4, task="stairs", seed=11, num_threads=threads, duration_s=0.4,
                       **{"task.reset.joint_noise_rad": 0.02, "task.reset.yaw_noise_rad": 0.05,
                          "task.observation.joint_angle_noise_rad": 0.01})
rng = np.random.default_rng(0)
h = hashlib.sha256(env.reset(seed=11)[0].tobytes())
for _ in range(30):
    obs, rewards, terminated, truncated, infos = env.step(
        rng.uniform(-1.2, 1.2, (4, 18)).astype(np.float32))
    for a in (obs, rewards, terminated, truncated):
        h.update(np.ascontiguousarray(a).tobytes())
print(h.hexdigest())
"""


def trajectory_hash(threads: int) -> str:
    namespace: dict[str, Any] = {}
    out: list[str] = []
    namespace["print"] = out.append
    sys_argv, sys.argv = sys.argv, ["-", str(threads)]
    try:
        exec(TRAJECTORY, namespace)
    finally:
        sys.argv = sys_argv
    return out[0]


def test_trajectories_are_bit_identical_across_runs_and_thread_counts() -> None:
    here = {threads: trajectory_hash(threads) for threads in (1, 2, 4)}
    assert len(set(here.values())) == 1, here
    # A fresh interpreter (another run of the program) gives the same bits.
    run = subprocess.run(
        [sys.executable, "-c", TRAJECTORY, "2"], capture_output=True, text=True, check=True
    )
    assert run.stdout.strip() == here[1]


def test_the_single_env_is_bit_identical_to_slot_i_of_the_vector_env() -> None:
    vector = HexapodVectorEnv(3, seed=20, duration_s=0.4, autoreset_mode=SAME_STEP, **NOISY)
    single = HexapodEnv(duration_s=0.4, **NOISY)
    obs_v, _ = vector.reset(seed=20)
    obs_s, _ = single.reset(seed=22)
    assert obs_s.tobytes() == obs_v[2].tobytes()
    for actions in random_actions(3, 25, seed=9):
        obs_v, rewards, terminated, truncated, infos = vector.step(actions)
        obs_s, reward, term, trunc, _ = single.step(actions[2])
        ended = term or trunc
        expected = infos["final_obs"][2] if ended else obs_v[2]
        assert obs_s.tobytes() == expected.tobytes()
        assert np.float32(reward).tobytes() == np.float32(rewards[2]).tobytes()
        assert (term, trunc) == (bool(terminated[2]), bool(truncated[2]))
        if ended:
            obs_s, _ = single.reset()
            assert obs_s.tobytes() == obs_v[2].tobytes()


# ---- soak and memory ----


def soak(total_steps: int, num_envs: int = 64) -> dict[str, float]:
    """Random actions (some out of bounds) on num_envs stairs envs; checks every value."""
    env = sb3.HexapodVecEnv(num_envs, task="stairs", seed=0, **NOISY)
    env.reset()
    rng = np.random.default_rng(0)
    steps = total_steps // num_envs
    warm_up = max(1, steps // 10)
    rss_start = 0.0
    start = time.perf_counter()
    episodes = 0
    for k in range(steps):
        if k == warm_up:
            gc.collect()
            rss_start, start = rss_mb(), time.perf_counter()
        actions = rng.uniform(-1.1, 1.1, (num_envs, 18)).astype(np.float32)
        obs, rewards, dones, infos = env.step(actions)
        if not (np.isfinite(obs).all() and np.isfinite(rewards).all()):
            raise AssertionError(f"non-finite output at step {k}")
        for i in np.flatnonzero(dones):
            episodes += 1
            assert np.isfinite(infos[i]["terminal_observation"]).all()
    elapsed = time.perf_counter() - start
    gc.collect()
    growth = rss_mb() - rss_start
    result = {
        "steps_per_s": (steps - warm_up) * num_envs / elapsed,
        "rss_growth_mb": growth,
        "episodes": episodes,
        "physics_errors": env.physics_error_count,
        "panics": env.panic_count,
    }
    env.close()
    print(f"soak of {total_steps} steps: {result}")
    return result


def test_soak_200k_steps_on_64_envs() -> None:
    result = soak(200_000)
    assert result["panics"] == 0
    assert result["rss_growth_mb"] < 5.0, result


@slow
@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_soak_2m_steps_on_64_envs() -> None:
    result = soak(2_000_000)
    assert result["panics"] == 0
    assert result["rss_growth_mb"] < 5.0, result


def test_closing_frees_the_worlds() -> None:
    def churn(n: int) -> None:
        for _ in range(n):
            env = HexapodEnv(task="stairs")
            env.reset(seed=0)
            env.step(np.zeros(18, np.float32))
            env.close()

    churn(100)  # warm-up: allocator pools, caches
    gc.collect()
    before = rss_mb()
    churn(1000)
    gc.collect()
    growth = rss_mb() - before
    print(f"1000 HexapodEnv created and closed: RSS growth {growth:.2f} MB")
    assert growth < 5.0
    # Vector envs too (16 worlds each).
    before = rss_mb()
    for _ in range(100):
        HexapodVectorEnv(16, seed=0).close()
    gc.collect()
    assert rss_mb() - before < 5.0


# ---- pickling and copying ----


def test_every_face_pickles_and_copies_by_its_arguments() -> None:
    faces = [
        HexapodEnv("turn", duration_s=1.0, **NOISY),
        HexapodVectorEnv(2, "turn", duration_s=1.0, **NOISY),
        sb3.HexapodVecEnv(2, "turn", duration_s=1.0, **NOISY),
        gym.make("hexapod_gym/Stairs-v2", **{"task.terrain.step_rise_m": 0.01}),
    ]
    for env in faces:
        clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
        if not isinstance(env, gym.Wrapper):  # a shallow copy of a wrapper shares its env
            clones.append(copy.copy(env))
        for clone in clones:
            assert clone is not env
            assert clone.unwrapped.config == env.unwrapped.config
            if isinstance(env, sb3.HexapodVecEnv):
                env.seed(5)
                clone.seed(5)
                np.testing.assert_array_equal(clone.reset(), env.reset())
            else:
                np.testing.assert_array_equal(clone.reset(seed=5)[0], env.reset(seed=5)[0])
            clone.close()
    # A copy is at the same state (saved states): a vector env with a drawn seed,
    # copied mid-episode, steps on as the original does.
    drawn = HexapodVectorEnv(2, seed=None, **NOISY)
    drawn.reset()
    actions = np.full(drawn.action_space.shape, 0.2, dtype=np.float32)
    drawn.step(actions)
    twin = copy.deepcopy(drawn)
    np.testing.assert_array_equal(twin.step(actions)[0], drawn.step(actions)[0])


def test_the_rust_objects_refuse_to_be_pickled_with_a_clear_message() -> None:
    core = VecCore(Config(), 2)
    for attempt in (pickle.dumps, copy.copy, copy.deepcopy):
        with pytest.raises(TypeError, match="VecCore cannot be pickled or copied"):
            attempt(core)
    renderer = HexapodEnv(render_mode="rgb_array", width=32, height=24)._renderer
    with pytest.raises(TypeError, match="Renderer cannot be pickled or copied"):
        pickle.dumps(renderer)
    config = Config("stairs", {"task.terrain.step_rise_m": 0.03, "action_mode": "foot_residual"})
    assert pickle.loads(pickle.dumps(config)) == config
    assert copy.deepcopy(config) is config  # immutable
    core.step(np.zeros((2, 18), np.float32))  # still usable


# ---- property tests (hypothesis) ----

KEYS = {task: Config(task).override_keys() for task in hexapod_gym.TASKS}

values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-3, 3),
    st.integers(-10, 300),
    st.integers(-(2**70), 2**70),
    st.booleans(),
    st.text(max_size=6),
    st.lists(st.floats(-1, 1), max_size=4),
    st.none(),
)

action_entries = st.one_of(
    st.floats(-1, 1, width=32),
    st.sampled_from([1e30, -1e30, 5.0, -5.0, np.nan, np.inf, -np.inf]),
)


@PROPERTY
@given(
    task=st.sampled_from(hexapod_gym.TASKS),
    data=st.data(),
    num_threads=st.integers(1, 2),
)
def test_random_configs_and_actions_never_crash_or_go_non_finite(
    task: str, data: st.DataObject, num_threads: int
) -> None:
    keys = st.sampled_from(KEYS[task])
    overrides = data.draw(st.dictionaries(keys, values, max_size=3))
    overrides["task.action_repeat"] = 2  # keep each step short
    try:
        env = HexapodVectorEnv(
            2, task, seed=0, num_threads=num_threads, autoreset_mode=SAME_STEP, **overrides
        )
    except (HexapodError, TypeError, ValueError) as e:
        rejected = str(e)
    else:
        rejected = None
    if rejected is not None:
        assert rejected, overrides  # an error that says something
        return
    obs, _ = env.reset(seed=data.draw(st.integers(0, 2**64 - 1)))
    assert_finite(obs)
    dim = env.single_action_space.shape[0]  # 18, or 22 with gait modulation
    for _ in range(data.draw(st.integers(1, 6))):
        entries = st.lists(action_entries, min_size=2 * dim, max_size=2 * dim)
        actions = np.array(data.draw(entries)).reshape(2, dim)
        with np.errstate(over="ignore"):
            finite = bool(np.isfinite(actions.astype(np.float32)).all())
        if not finite:
            with pytest.raises(ActionError, match="actions must be finite"):
                env.step(actions)
            continue
        obs, rewards, _, _, infos = env.step(actions)
        assert_finite(obs, rewards)
        if "final_obs" in infos:
            for i in np.flatnonzero(infos["_final_obs"]):
                assert_finite(infos["final_obs"][i])
    env.close()


#: One env for every example of the next test: each example must leave it usable.
ENV_FOR_ACTIONS = HexapodVectorEnv(2, seed=0)


@PROPERTY
@given(
    actions=st.one_of(
        st.none(),
        st.integers(),
        st.text(max_size=3),
        st.lists(st.floats(), max_size=40),
        st.lists(st.lists(st.floats(-2, 2), min_size=18, max_size=18), min_size=0, max_size=3),
        st.builds(
            lambda shape, dtype: np.zeros(shape, dtype=dtype),
            st.lists(st.integers(0, 20), max_size=3).map(tuple),
            st.sampled_from(["f4", "f8", "f2", "i1", "u8", "c8", "?", "U1", "O"]),
        ),
    )
)
def test_random_action_objects_step_or_raise_a_clear_error(actions: Any) -> None:
    env = ENV_FOR_ACTIONS
    try:
        obs, *_ = env.step(actions)
    except (TypeError, ValueError) as e:
        message = str(e)
    else:
        message = None
        assert_finite(obs)
    assert message is None or "action" in message, message
    # Whatever came before, a good action steps.
    assert_finite(env.step(np.zeros((2, 18), np.float32))[0])
