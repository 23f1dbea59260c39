"""Rendering: rgb_array frames on every face, what they show, videos; drawing changes nothing."""

from __future__ import annotations

import itertools
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import imageio_ffmpeg
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hexapod_gym
from conftest import DOCUMENTED_CHECK_ENV_WARNINGS, NOISY, SHORT, SHORT_STEPS, random_actions
from hexapod_gym import Config, ConfigError, HexapodEnv, HexapodVectorEnv, UnknownKeyError, VecCore
from hexapod_gym._core import Renderer
from hexapod_gym.sb3 import HexapodVecEnv

ROOT = Path(__file__).resolve().parents[1]
#: A small image: enough pixels for the checks, cheap to draw.
SMALL = {"width_px": 160, "height_px": 120}
SMALL_IMAGE = {"width": 160, "height": 120}


def is_robot(pixels: np.ndarray) -> np.ndarray:
    """The body's orange: red well above blue (the sky is blue-grey, the ground grey, steps tan)."""
    pixels = pixels.astype(np.int32)
    return (pixels[..., 0] - pixels[..., 2]) > 120


def is_step(pixels: np.ndarray) -> np.ndarray:
    """The steps' warm tan (and the robot's orange): red above blue."""
    pixels = pixels.astype(np.int32)
    return (pixels[..., 0] - pixels[..., 2]) > 30


# ---- Gymnasium's checker and the frame's format ----


@pytest.mark.parametrize("env_id", list(hexapod_gym.ENV_IDS.values()))
def test_check_env_render_checks_pass_for_every_id(env_id: str) -> None:
    env = gym.make(env_id)
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array", "human"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # Re-makes the env through env.spec in each render mode ("rgb_array", "human":
        # a page served on 127.0.0.1, closed with the env) and renders it.
        check_env(env.unwrapped)
        # With a render mode set, the checker also renders this env itself.
        check_env(gym.make(env_id, render_mode="rgb_array", width=64, height=48).unwrapped)
        human = gym.make(env_id, render_mode="human", width=64, height=48)
        check_env(human.unwrapped)
        human.close()
    messages = {str(w.message).replace("\x1b[33mWARN: ", "").replace("\x1b[0m", "") for w in caught}
    assert messages <= set(DOCUMENTED_CHECK_ENV_WARNINGS), messages
    env.close()


def test_frame_is_uint8_of_the_requested_size() -> None:
    env = gym.make("hexapod_gym/Stairs-v2", render_mode="rgb_array", width=200, height=100)
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.dtype == np.uint8
    assert frame.shape == (100, 200, 3)
    assert frame.flags.c_contiguous
    assert env.render() is not frame  # a fresh array each call
    env.close()
    env.close()  # twice is fine


def test_render_fps_is_one_frame_per_step() -> None:
    assert HexapodEnv().metadata["render_fps"] == 25 == round(1 / HexapodEnv().dt)
    fast = HexapodEnv(**{"task.action_repeat": 1})  # one 20 ms physics step: dt = 0.02 s
    assert fast.dt == pytest.approx(0.02)
    assert fast.metadata["render_fps"] == 50
    assert isinstance(fast.metadata["render_fps"], int)
    assert HexapodVectorEnv(2, **{"task.action_repeat": 1}).metadata["render_fps"] == 50
    # 1 / 0.06 s is not a whole number: the nearest integer.
    assert HexapodEnv(**{"task.action_repeat": 3}).metadata["render_fps"] == 17
    # The class's list is not shared with instances (RecordVideo-style wrappers append to it).
    fast.metadata["render_modes"].append("rgb_array_list")
    assert HexapodEnv.metadata["render_modes"] == ["rgb_array", "human"]


def test_the_frame_after_an_episode_ends_shows_its_last_state() -> None:
    env = HexapodEnv(render_mode="rgb_array", **SMALL_IMAGE, **SHORT)
    env.reset(seed=0)
    start = env.render()
    for _ in range(SHORT_STEPS):
        _, _, terminated, truncated, _ = env.step(np.zeros(18, np.float32))
    assert truncated and not terminated
    last = env.render()
    assert not np.array_equal(last, start), "the ended episode's last state, not a new start"
    np.testing.assert_array_equal(env.render(), last)  # it stays there until reset()
    env.reset(seed=0)
    np.testing.assert_array_equal(env.render(), start)


def test_sb3_videos_play_at_one_frame_per_step() -> None:
    venv = HexapodVecEnv(1, render_mode="rgb_array", **SMALL_IMAGE, **{"task.action_repeat": 1})
    assert venv.metadata["render_fps"] == 50  # VecVideoRecorder's rate
    assert HexapodVecEnv(1).metadata["render_fps"] == 25


def test_no_render_mode_means_no_renderer_and_no_frame() -> None:
    env = HexapodEnv()
    assert env.render_mode is None
    assert env._renderer is None  # nothing to draw on the step path
    env.reset(seed=0)
    assert env.render() is None
    assert HexapodVectorEnv(2).render() is None
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.render()


# ---- what the frames show ----


def test_robot_is_where_the_projection_puts_its_body() -> None:
    core = VecCore(Config("straight"), num_envs=1, num_threads=1, seed=0)
    renderer = Renderer(core, SMALL)
    frame = renderer.render(0)
    body = core.current_pose()[0, :3].astype(float)
    projected = renderer.project(tuple(body))
    assert projected is not None
    x, y = projected
    # The camera follows the body: its centre lands on the image's centre, on the robot.
    assert (x, y) == pytest.approx((80.0, 60.0), abs=0.01)
    assert is_robot(frame[int(y), int(x)])
    # 0.2 m above the body is background, and so is the image's border.
    above = renderer.project(tuple(body + np.array([0.0, 0.0, 0.2])))
    assert above is not None
    assert 0 <= above[1] < y - 10
    assert not is_robot(frame[int(above[1]), int(above[0])])
    assert not is_robot(frame[[0, -1]]).any()
    assert not is_robot(frame[:, [0, -1]]).any()
    # The robot covers a blob around its centre, not the whole image.
    assert 0.005 < is_robot(frame).mean() < 0.2


def test_stairs_are_visible_on_stairs_only() -> None:
    def start_frame(task: str) -> np.ndarray:
        core = VecCore(Config(task), num_envs=1, num_threads=1, seed=0)
        return Renderer(core, SMALL).render(0)

    flat, stairs = start_frame("straight"), start_frame("stairs")
    steps = is_step(stairs) & ~is_robot(stairs)
    assert steps.mean() > 0.1, steps.mean()
    assert (is_step(flat) & ~is_robot(flat)).mean() < 0.01


def test_consecutive_frames_of_a_walking_robot_differ() -> None:
    env = HexapodEnv(task="straight", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    zero = np.zeros(18, np.float32)
    frames = []
    for _ in range(3):
        env.step(zero)
        frames.append(env.render())
    for a, b in itertools.pairwise(frames):
        changed = (a != b).any(axis=2)
        assert changed.mean() > 0.001, changed.mean()
    env.close()


def test_rendering_is_deterministic_and_reuses_out() -> None:
    quiet = Config("course", {"reset_noise_scale": 0.0})
    core = VecCore(quiet, num_envs=2, num_threads=1, seed=0)
    renderer = Renderer(core, SMALL)
    out = np.zeros((120, 160, 3), np.uint8)
    same = renderer.render(1, out)
    assert same is out
    assert np.array_equal(out, renderer.render(1))
    assert np.array_equal(renderer.render(0), renderer.render(1))  # same start, same frame
    assert renderer.width == 160
    assert renderer.height == 120
    assert renderer.camera["width_px"] == 160
    assert renderer.core is core


def test_rendering_does_not_change_the_trajectory() -> None:
    config = Config("straight", NOISY)
    actions = random_actions(3, 15, seed=4)
    drawn, plain = VecCore(config, 3, 2, seed=11), VecCore(config, 3, 2, seed=11)
    renderer = Renderer(drawn, SMALL)
    for step in actions:
        for i in range(3):
            renderer.render(i)
        a, b = drawn.step(step), plain.step(step)
        assert np.array_equal(a.obs, b.obs)
        assert np.array_equal(a.rewards, b.rewards)
    assert np.array_equal(drawn.observations(), plain.observations())


# ---- vector faces ----


def test_vector_env_renders_one_frame_per_env() -> None:
    venv = gym.make_vec(
        "hexapod_gym/Turn-v2",
        num_envs=3,
        vectorization_mode="vector_entry_point",
        render_mode="rgb_array",
        width=96,
        height=64,
    )
    assert venv.render_mode == "rgb_array"
    assert venv.metadata["render_fps"] == 25
    venv.reset(seed=0)
    frames = venv.render()
    assert isinstance(frames, tuple)
    assert len(frames) == 3
    assert all(f.shape == (64, 96, 3) and f.dtype == np.uint8 for f in frames)
    venv.close()


def test_sb3_get_images_returns_one_frame_per_env() -> None:
    venv = HexapodVecEnv(
        num_envs=4, task="stairs", seed=0, render_mode="rgb_array", width=80, height=60
    )
    assert venv.render_mode == "rgb_array"
    assert venv.get_attr("render_mode") == ["rgb_array"] * 4
    venv.reset()
    venv.step(np.zeros((4, 18), np.float32))
    images = venv.get_images()
    assert len(images) == 4
    assert all(i is not None and i.shape == (60, 80, 3) and i.dtype == np.uint8 for i in images)
    tiled = venv.render("rgb_array")  # SB3 tiles the frames: 2 x 2 here
    assert tiled is not None
    assert tiled.shape == (120, 160, 3)
    venv.close()
    venv.close()


def test_sb3_get_images_without_a_render_mode_warns() -> None:
    venv = HexapodVecEnv(num_envs=2, seed=0)
    with pytest.warns(UserWarning, match="rgb_array"):
        assert venv.get_images() == [None, None]


# ---- videos ----


def test_record_video_writes_an_mp4(tmp_path: Path) -> None:
    env = gym.make(
        "hexapod_gym/Straight-v2", render_mode="rgb_array", width=160, height=128, **SHORT
    )
    env = gym.wrappers.RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda _: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(18, np.float32))
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    assert videos[0].stat().st_size > 1000


def test_eval_gait_video_writes_a_nonempty_mp4(tmp_path: Path) -> None:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "baselines.evaluate.gait",
            "--video",
            "--duration-s",
            "1",
            "--runs",
            str(tmp_path),
        ],
        check=True,
        capture_output=True,
        timeout=120,
        cwd=ROOT,
    )
    video = tmp_path / "eval_gait" / "course.mp4"
    assert video.stat().st_size > 10_000
    assert "course.mp4" in (tmp_path / "eval_gait" / "report.md").read_text()
    # The start and 24 steps (the 25th ended the episode), at 25 fps. (imageio's own
    # reader leaves its ffmpeg pipes open: ResourceWarning; this one only counts.)
    assert imageio_ffmpeg.count_frames_and_secs(str(video)) == (25, pytest.approx(1.0))


# ---- bad input ----


def test_bad_render_arguments_are_rejected() -> None:
    with pytest.raises(ValueError, match="render_mode 'rgb' is not supported"):
        HexapodEnv(render_mode="rgb")
    with pytest.raises(ValueError, match=r"render_mode 'human' is not supported.*OpenCV"):
        HexapodVecEnv(1, render_mode="human")
    with pytest.raises(TypeError, match="human_port must be None or an int"):
        HexapodEnv(render_mode="human", human_port="8000")
    with pytest.raises(ValueError, match=r"human_envs: \[5\] out of range"):
        HexapodVectorEnv(2, render_mode="human", human_envs=[0, 5])
    with pytest.raises(UnknownKeyError, match='"zoom" is not a camera setting'):
        HexapodEnv(render_mode="rgb_array", camera_config={"zoom": 2.0})
    with pytest.raises(TypeError, match="zoom"):
        HexapodVectorEnv(2, render_mode="rgb_array", camera_config={"zoom": 2.0})
    with pytest.raises(ConfigError, match=r"camera\.distance_m: must be in \[0\.1, 50\]"):
        HexapodEnv(render_mode="rgb_array", camera_config={"distance_m": -1.0})
    with pytest.raises(ValueError, match=r"camera\.elevation_rad"):
        HexapodVecEnv(1, render_mode="rgb_array", camera_config={"elevation_rad": "low"})
    with pytest.raises(ValueError, match=r"camera\.width_px"):
        HexapodEnv(render_mode="rgb_array", width=0)
    with pytest.raises(TypeError, match=r"task\.reward\.height"):
        HexapodEnv(height=40.0)  # the image height, not the reward weight
    with pytest.raises(ValueError, match="width= and height="):
        HexapodEnv(render_mode="rgb_array", camera_config={"width_px": 10})


@pytest.mark.parametrize("face", ["single", "vector", "sb3"])
def test_bad_camera_settings_are_rejected_without_a_render_mode_too(face: str) -> None:
    def make(**kwargs: Any) -> Any:
        if face == "single":
            return HexapodEnv(**kwargs)
        return (HexapodVectorEnv if face == "vector" else HexapodVecEnv)(2, **kwargs)

    with pytest.raises(UnknownKeyError, match='"zoom" is not a camera setting'):
        make(camera_config={"zoom": 2.0})
    with pytest.raises(ConfigError, match=r"camera\.distance_m: must be in \[0\.1, 50\]"):
        make(camera_config={"distance_m": -5.0})
    with pytest.raises(ConfigError, match=r"camera\.width_px: must be in \[1, 8192\] \(got 0\)"):
        make(width=0)
    with pytest.raises(ConfigError, match=r"camera\.height_px: must be in \[1, 8192\]"):
        make(height=9000)
    env = make(width=320, height=240, camera_config={"distance_m": 2.0})
    assert env.render_mode is None
    env.close()


def test_bad_out_arrays_and_indices_are_rejected() -> None:
    core = VecCore(Config("straight"), num_envs=2, num_threads=1, seed=0)
    renderer = Renderer(core, SMALL)
    with pytest.raises(TypeError, match="uint8"):
        renderer.render(0, np.zeros((120, 160, 3), np.float32))
    with pytest.raises(ValueError, match=r"shape \(120, 160, 3\), got \(60, 80, 3\)"):
        renderer.render(0, np.zeros((60, 80, 3), np.uint8))
    with pytest.raises(ValueError, match="C-contiguous"):
        renderer.render(0, np.zeros((120, 160, 3), np.uint8)[:, ::-1])
    with pytest.raises(IndexError, match="index 2"):
        renderer.render(2)
