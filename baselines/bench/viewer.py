"""What render_mode="human" costs: a step with no page open against no rendering, and
the frames per second a page receives (docs/BENCHMARKS.md, "Watching").

    python -m baselines.bench.viewer --repeats 7 --steps 400 --fps-seconds 10

Step cost: HexapodEnv("stairs") with render_mode=None and with "human" (its server
started by a first render(), no page open), run in alternation, `--repeats` times
each, `--steps` zero-action steps a run; the median microseconds per step of each,
and their ratio. Frames per second: a human-mode env stepping as fast as it may
(paced to render_fps, 25), with a page open in Debian's headless chromium (through
Playwright) at 640 x 480; the page counts the frames it receives over
`--fps-seconds`. Also the viewer (`python -m hexapod_gym.view`) playing a replayed
stairs episode at 4x: its frames per second in the page.
"""

from __future__ import annotations

import shutil
import statistics
import threading
import time
from dataclasses import dataclass

import numpy as np
import tyro

from hexapod_gym import HexapodEnv

COUNT_FRAMES = """(seconds) => new Promise(resolve => {
    const source = Bokeh.documents[0].get_model_by_name('frame');
    const seen = new Set();
    source.change.connect(() => seen.add(source.data.step[0]));
    setTimeout(() => resolve(seen.size), seconds * 1000);
})"""


def step_cost_us(env: HexapodEnv, steps: int) -> tuple[float, float]:
    """Microseconds per step: wall clock, and CPU time of the whole process (every thread)."""
    env.reset(seed=0)
    action = np.zeros(18, dtype=np.float32)
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return (
        (time.perf_counter() - wall) / steps * 1e6,
        (time.process_time() - cpu) / steps * 1e6,
    )


def frame_cpu_ms(env: HexapodEnv, frames: int = 30) -> dict[str, float]:
    """CPU ms of what one human-mode frame costs the server: draw, JPEG, data URL."""
    from hexapod_gym.view._picture import Camera, Picture, jpeg_data_url

    picture = Picture(env._live_core(), Camera({}, 640, 480))
    costs: dict[str, list[float]] = {"draw": [], "jpeg + base64": []}
    for _ in range(frames):
        t0 = time.process_time()
        frame = picture.draw(0)
        t1 = time.process_time()
        jpeg_data_url(frame)
        t2 = time.process_time()
        costs["draw"].append(t1 - t0)
        costs["jpeg + base64"].append(t2 - t1)
    return {name: statistics.median(values) * 1e3 for name, values in costs.items()}


def page_fps(browser: object, url: str, seconds: float) -> float:
    page = browser.new_page(viewport={"width": 1400, "height": 1300})  # type: ignore[attr-defined]
    page.goto(url)
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0"
        " && Bokeh.documents[0].get_model_by_name('frame')",
        timeout=120_000,
    )
    time.sleep(1.0)
    frames = page.evaluate(COUNT_FRAMES, seconds)
    page.close()
    return frames / seconds


@dataclass
class Args:
    """What render_mode="human" costs, and the frames per second a page receives."""

    repeats: int = 7
    """runs of each mode, alternated."""
    steps: int = 400
    """zero-action steps a run."""
    fps_seconds: float = 10.0
    """seconds the page counts frames over (0: the step cost only)."""


def main(args: Args) -> None:

    plain = HexapodEnv("stairs")
    human = HexapodEnv("stairs", render_mode="human")
    human.reset(seed=0)  # serves the page (no page opens)
    step_cost_us(plain, 50)
    step_cost_us(human, 50)
    runs: dict[str, list[tuple[float, float]]] = {"none": [], "human": []}
    for _ in range(args.repeats):
        runs["none"].append(step_cost_us(plain, args.steps))
        runs["human"].append(step_cost_us(human, args.steps))
    for k, clock in enumerate(("wall", "cpu")):
        none = statistics.median(r[k] for r in runs["none"])
        watched = statistics.median(r[k] for r in runs["human"])
        print(
            f"step ({clock}): None median {none:.0f} us {[round(r[k]) for r in runs['none']]}; "
            f"human, no page, median {watched:.0f} us {[round(r[k]) for r in runs['human']]}; "
            f"ratio {watched / none:.3f}"
        )
    # The human mode's own work in a step with no page open is one render() call: timed
    # alone (CPU), it is what the step ratio above hides in the noise of a shared machine.
    calls = 20_000
    cpu = time.process_time()
    for _ in range(calls):
        human.render()
    own = (time.process_time() - cpu) / calls * 1e6
    none_cpu = statistics.median(r[1] for r in runs["none"])
    print(
        f"render() with no page open: {own:.2f} us CPU a call, "
        f"{100 * own / none_cpu:.2f} % of a step's {none_cpu:.0f} us"
    )
    print(f"frames drawn with no page open: {human._human.frames_drawn}")
    print(f"one 640 x 480 frame, CPU ms (median): {frame_cpu_ms(plain)}")
    plain.close()

    chromium = shutil.which("chromium")
    if args.fps_seconds <= 0:
        return
    if chromium is None:
        print("no chromium: frames per second not measured")
        return
    from playwright.sync_api import sync_playwright

    stop = threading.Event()

    def run() -> None:
        action = np.zeros(18, dtype=np.float32)
        while not stop.is_set():
            _, _, terminated, truncated, _ = human.step(action)
            if terminated or truncated:
                human.reset()

    thread = threading.Thread(target=run)
    thread.start()
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        fps = page_fps(browser, human._human.server.url, args.fps_seconds)
        stop.set()
        thread.join()
        print(f"human mode, 640 x 480: {fps:.1f} frames/s in the page (target render_fps 25)")
        human.close()

        from hexapod_gym.view import episode as episodes
        from hexapod_gym.view.__main__ import serve

        env = HexapodEnv("stairs")
        recorded = episodes.record(env, seed=0, max_steps=600)
        env.close()
        server = serve(recorded)
        page = browser.new_page(viewport={"width": 1400, "height": 1300})
        page.goto(server.url)
        page.wait_for_function(
            "() => window.Bokeh && Bokeh.documents.length > 0"
            " && Bokeh.documents[0].get_model_by_name('frame')",
            timeout=120_000,
        )
        page.evaluate("() => { Bokeh.documents[0].get_model_by_name('speed').value = '4'; }")
        page.get_by_role("button", name="Play").click()
        frames = page.evaluate(COUNT_FRAMES, args.fps_seconds)
        print(
            f"viewer, replay at 4x, 640 x 480: {frames / args.fps_seconds:.1f} frames/s "
            "in the page (its tick: 25/s)"
        )
        page.close()
        server.stop()
        browser.close()


if __name__ == "__main__":
    main(tyro.cli(Args))
