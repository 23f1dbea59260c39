"""The viewer and render_mode="human", in a real headless Chromium (Debian's), on 127.0.0.1.

Playwright drives the system's chromium by its path (Playwright's own browser
download is not used). Without a chromium the browser tests are skipped, saying
so; the rest (the file format, the replay, the bound address) still run.
"""

from __future__ import annotations

import io
import re
import shutil
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("bokeh", reason="the viewer extra is not installed")
pytest.importorskip("PIL", reason="the viewer extra is not installed")

from hexapod_gym import HexapodEnv, HexapodVectorEnv
from hexapod_gym.view import episode as episodes
from hexapod_gym.view.__main__ import load_policy, main, serve

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_browser = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no chromium installed (Debian: apt-get install chromium; `make install` does it "
    "as root): the viewer's browser tests need a real browser",
)
#: A short stairs episode at a small picture size: cheap to record and to send.
STEPS = 80
SIZE = {"width_px": 320, "height_px": 240}
#: How long a page may take to show something, s (the machine may be busy).
WAIT_MS = 60_000


@pytest.fixture(scope="module")
def episode() -> episodes.Episode:
    env = HexapodEnv("stairs")
    recorded = episodes.record(env, seed=3, max_steps=STEPS, frames=True, camera=SIZE)
    env.close()
    return recorded


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    if CHROMIUM is None:
        pytest.skip("no chromium installed (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield chromium
        chromium.close()


def open_page(browser: Any, url: str) -> Any:
    page = browser.new_page(viewport={"width": 1400, "height": 1300})
    page.goto(url)
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0"
        " && Bokeh.documents[0].get_model_by_name('frame')"
        " && Bokeh.documents[0].get_model_by_name('frame').data.url[0].startsWith('data:')",
        timeout=WAIT_MS,
    )
    return page


def model(page: Any, name: str, attribute: str) -> Any:
    return page.evaluate(f"() => Bokeh.documents[0].get_model_by_name('{name}').{attribute}")


def shown_step(page: Any) -> int:
    return int(model(page, "frame", "data.step[0]"))


def wait_step(page: Any, condition: str) -> None:
    """Waits until the shown step ``s`` satisfies ``condition`` (a JS expression of ``s``)."""
    page.wait_for_function(
        f"() => {{ const s = Bokeh.documents[0].get_model_by_name('frame').data.step[0];"
        f" return {condition}; }}",
        timeout=WAIT_MS,
    )


def play_then_pause(page: Any) -> int:
    """Plays from where the page is, pauses after 3 steps; returns the step it stopped at.

    On a loaded machine a click can take seconds to arrive: the episode may have
    ended first (the step is then ``STEPS``), or the click may land on the button
    after it turned back into Play (which plays again: the wait for the pause then
    lasts until the end).
    """
    page.get_by_role("button", name="Play").click()
    page.wait_for_function(
        "() => Bokeh.documents[0].get_model_by_name('play').label.includes('Pause')",
        timeout=WAIT_MS,
    )
    # Not the end's picture (playing from the end starts over at 0).
    wait_step(page, f"s >= 3 && s < {STEPS}")
    # The play button by its role, whatever its label is by the time the click arrives.
    page.get_by_role("button", name=re.compile("Pause|Play")).click()
    # Paused as the page and the server see it: the toggle up, the label the server's.
    page.wait_for_function(
        "() => { const play = Bokeh.documents[0].get_model_by_name('play');"
        " return !play.active && play.label.includes('Play'); }",
        timeout=WAIT_MS,
    )
    time.sleep(0.5)
    return shown_step(page)


def listening_addresses(port: int) -> list[str]:
    """The local addresses the kernel has listening on ``port`` (IPv4 and IPv6)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        path = Path(table)
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            address, hex_port = fields[1].rsplit(":", 1)
            if int(hex_port, 16) == port and fields[3] == "0A":  # 0A: LISTEN
                found.append(address)
    return found


# ---- the file and the replay (no browser) ----


def test_an_episode_round_trips_through_its_file(episode: episodes.Episode, tmp_path) -> None:
    path = episode.save(tmp_path / "stairs.npz")
    loaded = episodes.load(path)
    assert loaded.steps == episode.steps == STEPS
    assert loaded.meta == episode.meta
    assert set(loaded.series) == set(episode.series)
    for name, values in episode.series.items():
        np.testing.assert_array_equal(loaded.series[name], values, err_msg=name)
    np.testing.assert_array_equal(loaded.actions, episode.actions)
    assert loaded.keyframes == episode.keyframes and loaded.frames == episode.frames
    assert len(loaded.frames) == STEPS + 1
    assert loaded.stored_frame(5).shape == (240, 320, 3)
    # Every series has one row per index, the reset's included.
    assert all(len(v) == STEPS + 1 for v in loaded.series.values())
    assert loaded.series["reward"][1:].sum() == pytest.approx(loaded.meta["return"])
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ValueError, match="not a hexapod_gym episode"):
        episodes.load(tmp_path / "other.npz")


def test_the_replay_reaches_each_index_as_recorded(episode: episodes.Episode) -> None:
    replay = episodes.Replay(episode)
    slices = HexapodEnv("stairs").obs_slices
    for index in (37, 3, 80, 26, 0, 51):  # forward, back across keyframes, to the end
        replay.seek(index)
        obs = replay.core.observations()[0]
        np.testing.assert_array_equal(
            obs[slices["joint_angles"]].astype(np.float64),
            episode.series["joint_angles"][index],
        )
        pose = replay.core.current_pose()[0].astype(np.float64)
        np.testing.assert_array_equal(pose, episode.series["pose"][index])


def constant_policy() -> Any:
    """A policy factory for ``--policy test_viewer:constant_policy``."""
    return lambda obs: np.full(18, 0.1, dtype=np.float32)


def test_the_command_line_records_an_episode_with_overrides_and_a_policy(tmp_path) -> None:
    out = tmp_path / "turn.npz"
    argv = ["turn", "--max-steps", "12", "--record", str(out), "--no-serve"]
    argv += ["--width", "64", "--height", "48", "--set", "task.reset.yaw_noise_rad=0.0"]
    assert main([*argv, "--policy", "test_viewer:constant_policy"]) == 0
    recorded = episodes.load(out)
    assert recorded.meta["task"] == "turn" and recorded.steps == 12
    assert recorded.stored_frame(12).shape == (48, 64, 3)
    np.testing.assert_array_equal(recorded.actions, np.full((12, 18), 0.1, dtype=np.float32))
    assert recorded.config().to_dict()["task"]["reset"]["yaw_noise_rad"] == 0.0
    with pytest.raises(SystemExit):
        main(["turn", "--episode", str(out)])  # one or the other


def test_a_shipped_policy_plays_on_the_environment_it_was_trained_for(tmp_path) -> None:
    from hexapod_gym import policies

    out = tmp_path / "climb.npz"
    argv = ["--policy", "stairs_hard", "--max-steps", "6", "--record", str(out), "--no-serve"]
    assert main([*argv, "--no-frames", "--seed", "10000"]) == 0
    recorded = episodes.load(out)
    shipped = policies.load("stairs_hard")
    assert recorded.meta["task"] == shipped.task and recorded.steps == 6
    # Its 88 observations (height scan, route offset) and foot-residual actions, not the
    # plain stairs task's 74 and joint residuals: the first action is the policy's.
    env = shipped.make_env()
    obs, _ = env.reset(seed=10000)
    np.testing.assert_allclose(recorded.actions[0], shipped(obs), atol=1e-6)
    env.close()
    with pytest.raises(SystemExit):
        main(["turn", *argv])  # trained on the stairs, not on the turn


def test_a_recorded_episode_has_the_servos_torques() -> None:
    env = HexapodEnv("stairs")
    recorded = episodes.record(env, None, seed=1, max_steps=20, description="gait")
    env.close()
    torques = recorded.series["joint_torques"]
    assert recorded.has_torques and torques.shape == (recorded.steps + 1, 18)
    # From the first step on (the reset's row has none yet): the servos bear the body.
    assert np.isfinite(torques[1:]).all() and np.abs(torques[1:]).max() > 0.01


def test_an_sb3_policy_file_drives_the_recorded_episode(tmp_path) -> None:
    sb3 = pytest.importorskip("stable_baselines3")
    env = HexapodEnv("straight", duration_s=0.4)
    model = sb3.PPO("MlpPolicy", env, n_steps=8, batch_size=8, device="cpu", seed=0)
    model.save(tmp_path / "ppo.zip")
    policy = load_policy(str(tmp_path / "ppo.zip"))
    recorded = episodes.record(env, policy, seed=1, description="ppo")
    assert recorded.steps == 10 and recorded.meta["policy"] == "ppo"
    assert np.abs(recorded.actions).max() > 0  # not the zero action
    with pytest.raises(FileNotFoundError, match="no such file"):
        load_policy(str(tmp_path / "missing.zip"))
    env.close()


# ---- 127.0.0.1 only ----


def test_servers_bind_the_loopback_address_only(episode: episodes.Episode) -> None:
    server = serve(episode, width=320, height=240)
    try:
        host, port = server.address
        assert host == "127.0.0.1" and server.url == f"http://127.0.0.1:{port}/"
        assert server.bound_addresses == [("127.0.0.1", port)]
        assert listening_addresses(port) == ["0100007F"]  # 127.0.0.1, little-endian hex
    finally:
        server.stop()
    env = HexapodEnv("straight", render_mode="human", width=64, height=48)
    env.reset(seed=0)
    human = env.unwrapped._human.server
    assert human.bound_addresses == [("127.0.0.1", human.address[1])]
    assert listening_addresses(human.address[1]) == ["0100007F"]
    env.close()
    assert not human.is_running


# ---- human mode ----


def test_human_mode_draws_nothing_and_waits_for_nothing_without_a_page(capsys, monkeypatch) -> None:
    from hexapod_gym.view import live

    waits: list[float] = []
    monkeypatch.setattr(live.time, "sleep", waits.append)
    env = HexapodEnv("straight", render_mode="human", width=64, height=48)
    assert env.render_mode == "human" and "human" in env.metadata["render_modes"]
    env.reset(seed=0)
    assert env.render() is None
    url = env._human.server.url
    for _ in range(50):
        env.step(np.zeros(18, dtype=np.float32))
    # Not paced to render_fps (no wait) and nothing drawn.
    assert env._human.frames_drawn == 0 and env._human.viewers == 0
    assert waits == []
    env.close()
    env.close()
    assert capsys.readouterr().out.count(url) == 1  # the address, printed once


@needs_browser
def test_human_mode_shows_the_steps_live(browser: Any) -> None:
    env = HexapodVectorEnv(
        4, "stairs", seed=0, render_mode="human", human_envs=[0, 3], width=160, height=120
    )
    env.reset()
    stop = threading.Event()

    def run() -> None:
        while not stop.is_set():
            env.step(np.zeros((4, 18), dtype=np.float32))

    thread = threading.Thread(target=run)
    thread.start()  # the page's first frame is the first step's after it opened
    page = None
    try:
        page = open_page(browser, env._human.server.url)
        wait_step(page, "s > 0")
        first = shown_step(page)
        wait_step(page, f"s >= {first + 3}")
        assert "env 3: step" in model(page, "status", "text")
        # Two environments tiled side by side.
        assert (model(page, "picture", "width"), model(page, "picture", "height")) == (320, 120)
        assert env._human.viewers == 1
    finally:
        stop.set()
        thread.join()
        if page is not None:
            page.close()
    deadline = time.perf_counter() + 30
    while env._human.viewers and time.perf_counter() < deadline:
        time.sleep(0.2)
    assert env._human.viewers == 0  # the closed page no longer costs a frame
    env.close()


# ---- the viewer in the browser ----


@needs_browser
def test_the_viewer_plays_pauses_seeks_and_plots_the_episode(
    browser: Any, episode: episodes.Episode, tmp_path
) -> None:
    server = serve(episode, width=320, height=240)
    page = open_page(browser, server.url)
    try:
        assert shown_step(page) == 0
        # Playing: the frames advance (at a quarter of real time: 80 steps take 12.8 s).
        page.evaluate("() => { Bokeh.documents[0].get_model_by_name('speed').value = '0.25'; }")
        # Paused: they stop, before the end (a busy machine may need another go at it).
        for _attempt in range(3):
            paused = play_then_pause(page)
            if paused < STEPS:
                break
        assert 3 <= paused < STEPS
        time.sleep(1.5)
        assert shown_step(page) == paused
        assert model(page, "play", "active") is False
        # Seek: the slider's step is the one shown, its picture the replay's of that step.
        # The page gets the picture last: with the step shown, its status is there too.
        page.evaluate("() => { Bokeh.documents[0].get_model_by_name('seek').value = 37; }")
        wait_step(page, "s === 37")
        assert "step <b>37</b>" in model(page, "status", "text")
        assert "Play" in model(page, "play", "label")  # a seek while paused stays paused
        page.get_by_role("button", name="Step \u25b6").click()
        wait_step(page, "s === 38")
        page.get_by_role("button", name="\u25c0 Step").click()
        wait_step(page, "s === 37")
        # The plots hold the recorded series.
        series = episode.series
        read = {
            name: np.asarray(model(page, "series", f"data.{name}"), dtype=np.float64)
            for name in ("t", "height", "speed", "command_speed", "reward", "joint_speed_4")
        }
        np.testing.assert_allclose(read["t"], series["t"])
        np.testing.assert_allclose(read["height"], series["height"])
        np.testing.assert_allclose(read["speed"], series["speed"])
        np.testing.assert_allclose(read["command_speed"], series["command_speed"])
        np.testing.assert_allclose(read["reward"], series["reward"])
        np.testing.assert_allclose(read["joint_speed_4"], np.abs(series["joint_velocities"][:, 4]))
        np.testing.assert_allclose(
            model(page, "series", "data.reward_progress"), series["reward_progress"]
        )
        # The gait diagram: one bar per run of a foot on the ground, and its time down.
        legs = np.asarray(model(page, "gait", "data.leg"))
        left = np.asarray(model(page, "gait", "data.left"))
        right = np.asarray(model(page, "gait", "data.right"))
        down = series["foot_contacts"] > 0.5
        for leg in range(6):
            time_down = (right - left)[legs == leg + 1].sum()
            assert time_down == pytest.approx(down[:, leg].sum() * episode.dt), leg
        # The picture is not blank: the sky, the ground, the steps and the robot.
        shot = page.screenshot(path=str(tmp_path / "viewer.png"), full_page=True)
        pixels = decode_png(shot)
        assert pixels.std() > 20 and len(np.unique(pixels.reshape(-1, 3), axis=0)) > 500
        picture = page.locator(".bk-Figure").first.screenshot()
        frame = decode_png(picture).astype(np.int32)
        assert ((frame[..., 0] - frame[..., 2]) > 120).sum() > 200  # the body's orange
        # Dragging orbits the camera: the same step, another picture.
        before = model(page, "frame", "data.url[0]")
        box = page.locator(".bk-Figure").first.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + 60, y + 10, steps=4)
        page.mouse.up()
        page.wait_for_function(
            "(before) => Bokeh.documents[0].get_model_by_name('frame').data.url[0] !== before",
            arg=before,
            timeout=WAIT_MS,
        )
        assert shown_step(page) == 37
    finally:
        page.close()
        server.stop()


@needs_browser
def test_a_recorded_file_plays_from_its_stored_frames(
    browser: Any, episode: episodes.Episode, tmp_path
) -> None:
    loaded = episodes.load(episode.save(tmp_path / "stairs.npz"))
    server = serve(loaded, width=320, height=240, stored_frames=True)
    page = open_page(browser, server.url)
    try:
        page.evaluate("() => { Bokeh.documents[0].get_model_by_name('seek').value = 60; }")
        wait_step(page, "s === 60")
        url = model(page, "frame", "data.url[0]")
        from hexapod_gym.view._picture import jpeg_data_url

        assert url == jpeg_data_url(loaded.frames[60])
    finally:
        page.close()
        server.stop()


def decode_png(png: bytes) -> np.ndarray:
    from PIL import Image

    with Image.open(io.BytesIO(png)) as image:
        return np.asarray(image.convert("RGB"))
