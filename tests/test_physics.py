"""What a learned policy cannot exploit, through the Python face: the servos'
torque-speed envelope (Rust: env-core/tests/credibility.rs)."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_gym import Config, ConfigError, HexapodVectorEnv


def test_bang_bang_actions_keep_the_joints_within_1_1_x_the_no_load_speed() -> None:
    # Joint-absolute actions at the joints' limits, each sign drawn afresh every
    # 3 steps, on Stairs-v2: in v0, 18.5 rad/s at most and 25 % of joint-steps
    # above 1.1 x the 6 rad/s no-load speed.
    overrides = {"task.action.mode": "joint_absolute"}
    no_load = Config("stairs").to_dict()["robot"]["servo"]["speed_limit_rad_s"]
    venv = HexapodVectorEnv(num_envs=4, task="stairs", seed=5, **overrides)
    names = venv.obs_names
    speed = [i for i, name in enumerate(names) if name.startswith("joint_velocity_")]
    assert len(speed) == 18
    venv.reset(seed=5)
    rng = np.random.default_rng(0)
    speeds = []
    for step in range(1200):
        if step % 3 == 0:
            actions = rng.choice([-1.0, 1.0], size=(4, 18)).astype(np.float32)
        obs, *_, infos = venv.step(actions)
        # Each step's own state: where an episode ended, its last observation.
        for i in np.flatnonzero(infos.get("_final_obs", np.zeros(4, bool))):
            obs[i] = infos["final_obs"][i]
        speeds.append(np.abs(obs[:, speed].astype(np.float64)))
    speeds = np.concatenate(speeds)
    # 4 x 1200 steps drive the joints to the cap (the float32 observation
    # rounds it) and none past it.
    assert speeds.max() <= 1.1 * no_load + 1e-4, speeds.max()
    assert speeds.max() > no_load, speeds.max()


def test_joint_torques_are_the_servos_within_their_stall_torque() -> None:
    # The binding's joint_torques (what the viewer's torque-speed plot shows): the
    # gait's walk bears the body on small torques; bang-bang actions drive the
    # servos to their 2 N m stall torque and not past it (motor strength 1 here).
    stall = Config("stairs").to_dict()["robot"]["servo"]["torque_limit_nm"]
    drawn = {}
    for label, overrides in (("gait", {}), ("bang-bang", {"task.action.mode": "joint_absolute"})):
        venv = HexapodVectorEnv(num_envs=4, task="stairs", seed=5, **overrides)
        venv.reset(seed=5)
        core = venv._live_core()
        rng = np.random.default_rng(0)
        actions = np.zeros((4, 18), dtype=np.float32)
        torques = []
        for step in range(300):
            if overrides and step % 3 == 0:
                actions = rng.choice([-1.0, 1.0], size=(4, 18)).astype(np.float32)
            venv.step(actions)
            now = core.joint_torques()
            assert now.shape == (4, 18) and now.dtype == np.float32
            torques.append(np.abs(now))
        venv.close()
        drawn[label] = np.stack(torques)
        assert np.isfinite(drawn[label]).all(), label
        assert drawn[label].max() <= stall * (1 + 1e-6), (label, drawn[label].max())
    gait, bang = drawn["gait"], drawn["bang-bang"]
    # Measured: the gait's median 0.02 N m and max 0.39; bang-bang's p99 1.53 and max 1.88.
    assert np.median(gait) > 0.005 and gait.max() < 0.25 * stall, (np.median(gait), gait.max())
    assert np.percentile(bang, 99) > 0.5 * stall, np.percentile(bang, 99)


def test_a_physics_step_drawn_per_episode_keeps_the_control_period() -> None:
    # Worlds that drew the robot's 20 ms run as without the option, bit for bit;
    # those that drew 5 ms take four physics steps per action and walk otherwise.
    kwargs = {"task": "straight", "num_envs": 8}
    drawn = HexapodVectorEnv(**kwargs, **{"task.randomization.physics_dt_s": [0.005, 0.02]})
    fixed = HexapodVectorEnv(**kwargs)
    assert drawn.dt == fixed.dt == pytest.approx(0.04)
    assert drawn.max_episode_steps == fixed.max_episode_steps
    obs = [env.reset(seed=7)[0] for env in (drawn, fixed)]
    action = np.full((8, 18), 0.3, dtype=np.float32)
    for _ in range(25):
        obs = [env.step(action)[0] for env in (drawn, fixed)]
    same = np.all(obs[0] == obs[1], axis=1)
    assert same.any() and not same.all(), same
    with pytest.raises(ConfigError, match=r"physics_dt_s: 0\.015 s does not divide"):
        HexapodVectorEnv(**kwargs, **{"task.randomization.physics_dt_s": [0.015]})
