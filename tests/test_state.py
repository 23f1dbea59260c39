"""Saved states on every face: continuation bit for bit, copies, refusals, the planner."""

from __future__ import annotations

import copy
import pickle
import pydoc
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hexapod_gym import HexapodEnv, HexapodVectorEnv, StateError
from hexapod_gym._core import STATE_FORMAT_VERSION

REPO = Path(__file__).resolve().parent.parent


def random_actions(num_envs: int, steps: int, seed: int = 0, dim: int = 22) -> np.ndarray:
    """[steps, num_envs, dim] float32 actions in [-1, 1] (22: the tasks with gait modulation)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, size=(steps, num_envs, dim)).astype(np.float32)


def as_bits(value: Any) -> Any:
    """``value`` with every number as its bytes: equal means bit for bit (NaN, -0 too)."""
    if isinstance(value, dict):
        return {k: as_bits(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [as_bits(v) for v in value]
    if value is None or isinstance(value, str):
        return value
    array = np.asarray(value)
    if array.dtype == object:
        return [as_bits(v) for v in array.tolist()]
    return (array.dtype.str, array.shape, array.tobytes())


def run(env: Any, actions: np.ndarray) -> list[Any]:
    """Everything each step returns, as bits."""
    return [as_bits(env.step(a)) for a in actions]


def stepped(env: HexapodEnv, seed: int, steps: int, scale: float = 0.3) -> HexapodEnv:
    env.last_obs = env.reset(seed=seed)[0]  # type: ignore[attr-defined]
    dim = env.action_space.shape[0]
    for a in random_actions(1, steps, seed=seed, dim=dim)[:, 0] * scale:
        env.last_obs = env.step(a)[0]  # type: ignore[attr-defined]
    return env


@pytest.mark.parametrize("k", [0, 30])
def test_every_task_continues_bit_for_bit(task: str, k: int) -> None:
    env = stepped(HexapodEnv(task), seed=3, steps=k)
    state = env.get_state()
    actions = random_actions(1, 20, seed=100 + k, dim=env.action_space.shape[0])[:, 0] * 0.3
    first = run(env, actions)
    env.set_state(state)
    assert run(env, actions) == first
    other = stepped(HexapodEnv(task), seed=99, steps=2)
    obs, info = other.reset(options={"state": state})
    assert obs.tobytes() == env.last_obs.tobytes()  # type: ignore[attr-defined]
    assert set(info) >= {"x_position", "distance", "success"}
    assert run(other, actions) == first
    assert first[0] != first[-1]


def first_fall(make: Any, actions: np.ndarray) -> int:
    env = make()
    env.reset(seed=1)
    for k, a in enumerate(actions):
        if env.step(a)[2]:
            return k
    raise AssertionError("no fall")


def test_the_step_before_a_fall_continues_into_the_same_fall() -> None:
    def make() -> HexapodEnv:
        return HexapodEnv("straight", **{"task.termination.max_tilt_rad": 0.1})

    actions = random_actions(1, 500, seed=5, dim=18)[:, 0]
    fall = first_fall(make, actions)
    env = make()
    env.reset(seed=1)
    for a in actions[:fall]:
        env.step(a)
    state = env.get_state()
    first = run(env, actions[fall : fall + 1])
    other = make()
    other.set_state(state)
    last = other.step(actions[fall])
    assert last[2] is True and last[4]["is_success"] is False
    assert [as_bits(last)] == first


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_a_vector_env_continues_across_an_autoreset(mode: str) -> None:
    venv = HexapodVectorEnv(2, "straight_random", seed=4, duration_s=0.4, autoreset_mode=mode)
    actions = random_actions(2, 25, seed=2) * 0.3
    venv.reset()
    for a in actions[:6]:
        venv.step(a)
    states = venv.get_state()
    steps = [venv.step(a) for a in actions[6:]]
    venv.set_state(None, states)
    assert run(venv, actions[6:]) == [as_bits(step) for step in steps]
    # The 19 steps cross both environments' 10-step episodes' ends.
    assert np.any([step[3] for step in steps], axis=0).all()


def test_a_restore_into_another_index_continues_there_and_leaves_the_others_alone() -> None:
    plain = HexapodVectorEnv(3, "course_random", seed=8, num_threads=1)
    restored = HexapodVectorEnv(3, "course_random", seed=8, num_threads=2)
    actions = random_actions(3, 30, seed=9) * 0.3
    for venv in (plain, restored):
        venv.reset()
        for a in actions[:10]:
            venv.step(a)
    restored.set_state([2], plain.get_state([0]))
    for a in actions[10:]:
        moved = a.copy()
        moved[2] = a[0]
        p = plain.step(a)
        r = restored.step(moved)
        for got, want in ((r[0][2], p[0][0]), (r[0][0], p[0][0]), (r[0][1], p[0][1])):
            assert got.tobytes() == want.tobytes()
        assert r[1][2] == p[1][0] and r[1][1] == p[1][1]
        assert {k: v[2] for k, v in r[4].items()}.keys() == {
            k: v[0] for k, v in p[4].items()
        }.keys()
        for key, column in p[4].items():
            assert as_bits(r[4][key][2]) == as_bits(column[0]), key
        assert r[0][2].tobytes() != p[0][2].tobytes()


CHILD = """
import pickle, sys
import numpy as np
from hexapod_gym import HexapodEnv
kind, path, actions_path, out = sys.argv[1:]
actions = np.load(actions_path)
if kind == "state":
    env = HexapodEnv("straight_random")
    env.set_state(open(path, "rb").read())
else:
    env = pickle.loads(open(path, "rb").read())
steps = [env.step(a) for a in actions]
np.savez(out, obs=np.stack([s[0] for s in steps]), rewards=np.array([s[1] for s in steps]),
         flags=np.array([[s[2], s[3]] for s in steps]),
         x=np.array([s[4]["x_position"] for s in steps]))
"""


@pytest.mark.parametrize("kind", ["state", "pickle"])
def test_another_process_continues_bit_for_bit(kind: str, tmp_path: Path) -> None:
    env = stepped(HexapodEnv("straight_random"), seed=6, steps=70)
    blob = env.get_state() if kind == "state" else pickle.dumps(env)
    actions = random_actions(1, 15, seed=7)[:, 0] * 0.3  # straight_random: 22 actions
    (tmp_path / "blob").write_bytes(blob)
    np.save(tmp_path / "actions.npy", actions)
    out = tmp_path / "out.npz"
    subprocess.run(
        [sys.executable, "-c", CHILD, kind, tmp_path / "blob", tmp_path / "actions.npy", out],
        check=True,
        timeout=120,
    )
    theirs = np.load(out)
    steps = [env.step(a) for a in actions]
    assert np.stack([s[0] for s in steps]).tobytes() == theirs["obs"].tobytes()
    assert np.array([s[1] for s in steps]).tobytes() == theirs["rewards"].tobytes()
    assert np.array([[s[2], s[3]] for s in steps]).tobytes() == theirs["flags"].tobytes()
    assert np.array([s[4]["x_position"] for s in steps]).tobytes() == theirs["x"].tobytes()


def test_deepcopy_and_pickle_give_an_environment_at_the_same_state() -> None:
    env = stepped(HexapodEnv("course_random"), seed=2, steps=40)
    copies = [copy.deepcopy(env), pickle.loads(pickle.dumps(env)), copy.copy(env)]
    actions = random_actions(1, 10, seed=3)[:, 0] * 0.3  # course_random: 22 actions
    first = run(env, actions)
    for clone in copies:
        assert run(clone, actions) == first
    # The next episodes too: the random stream is part of the state.
    assert as_bits(copies[0].reset()) == as_bits(env.reset())


@pytest.mark.parametrize("face", ["vector", "sb3"])
def test_vector_faces_pickle_at_the_same_state(face: str) -> None:
    if face == "vector":
        venv = HexapodVectorEnv(2, "stairs", seed=1)
        venv.reset()
    else:
        venv = pytest.importorskip("hexapod_gym.sb3").HexapodVecEnv(2, "stairs", seed=1)
        venv.reset()
    actions = random_actions(2, 10, seed=1, dim=18) * 0.3
    for a in actions:
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv))
    assert as_bits([venv.step(a)[:4] for a in actions]) == as_bits(
        [clone.step(a)[:4] for a in actions]
    )


def test_the_sb3_vecenv_saves_and_restores_through_env_method() -> None:
    sb3 = pytest.importorskip("hexapod_gym.sb3")
    venv = sb3.HexapodVecEnv(3, "straight", seed=5)
    venv.reset()
    actions = random_actions(3, 20, seed=4, dim=18) * 0.3
    for a in actions[:5]:
        venv.step(a)
    (state,) = venv.env_method("get_state", indices=[1])
    assert isinstance(state, bytes) and venv.env_method("get_state", indices=[0, 2])[1] != state
    assert venv.env_method("set_state", state, indices=[0, 2]) == [None, None]
    # The restored environments' reset_infos are the state's pose and metrics.
    assert venv.reset_infos[0] == venv.reset_infos[2] != venv.reset_infos[1]
    assert venv.reset_infos[0]["x_position"] != 0.0
    for a in actions[5:]:
        same = np.repeat(a[1:2], 3, axis=0)
        obs, rewards, _, _ = venv.step(same)
        assert obs[0].tobytes() == obs[1].tobytes() == obs[2].tobytes()
        assert rewards[0] == rewards[1] == rewards[2]


def test_bad_states_are_refused_with_their_reason_and_change_nothing() -> None:
    env = stepped(HexapodEnv("stairs"), seed=1, steps=5)
    state = env.get_state()
    env.step(np.zeros(18, np.float32))
    before = env.get_state()
    other = HexapodEnv("stairs", **{"task.terrain.step_rise_m": 0.028}).get_state()
    wrong_format = bytearray(state)
    wrong_format[8:10] = (STATE_FORMAT_VERSION + 1).to_bytes(2, "little")
    flipped = bytearray(state)
    flipped[len(state) // 2] ^= 1
    cases = [
        (other, r"state was saved under a different config \(hash [0-9a-f]{16}\), this env's is"),
        (bytes(wrong_format), f"state format version {STATE_FORMAT_VERSION + 1}, this build reads"),
        (state[:5000], f"state truncated: 5000 bytes, its header says {len(state)}"),
        (bytes(flipped), "state corrupted: its checksum"),
        (b"not a state at all", "not a hexapod-gym state"),
    ]
    for bad, message in cases:
        with pytest.raises(StateError, match=message):
            env.set_state(bad)
        with pytest.raises(ValueError, match=message):
            env.reset(options={"state": bad})
        assert env.get_state() == before
    with pytest.raises(TypeError, match="state must be bytes"):
        env.set_state("a string")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="the state holds the random generator"):
        env.reset(seed=1, options={"state": state})
    venv = HexapodVectorEnv(2, "stairs", seed=0)
    with pytest.raises(StateError, match="out of range: this vector env has 2"):
        venv.get_state([2])
    with pytest.raises(StateError, match="named twice"):
        venv.set_state([0, 0], [state, state])
    with pytest.raises(StateError, match=r"state 1 \(for environment 1\): state truncated"):
        venv.set_state([0, 1], [state, state[:100]])


def test_help_says_what_a_state_holds_and_what_it_does_not() -> None:
    text = pydoc.render_doc(HexapodEnv, renderer=pydoc.plaintext)
    for phrase in ("Saved states", "warm starts", "random generator", "renderer's camera"):
        assert phrase in text, phrase
    assert "bit for bit" in (HexapodEnv.get_state.__doc__ or "")


def test_the_planners_rollouts_are_the_real_steps_and_beat_the_gait() -> None:
    from baselines.evaluate import plan_mpc

    args = plan_mpc.Args(
        candidates=6,
        cem_iterations=1,
        horizon_steps=25,
        replan_steps=25,
        gait=False,
        overrides={"duration_s": 6.0},
    )
    keys = plan_mpc.env_keys(args.overrides)
    env = HexapodEnv("stairs", **keys)
    planner = plan_mpc.Planner(args, keys)
    env.reset(seed=50000)
    factors = np.linspace(-1, 1, 24).reshape(6, 4)
    returns = planner.returns(env.get_state(), factors)
    for k in (0, 5):
        real = copy.deepcopy(env)
        action = np.zeros(22, np.float32)
        action[plan_mpc.MODULATION] = factors[k]
        assert sum(real.step(action)[1] for _ in range(25)) == pytest.approx(returns[k], abs=1e-9)
    planned = plan_mpc.run_episode(env, 50000, planner, args.replan_steps)
    gait = plan_mpc.run_episode(env, 50000, None, args.replan_steps)
    assert planned["return"] > gait["return"] + 0.5, (planned, gait)
    planner.close()
