"""The README's screenshot of the viewer: an episode at one step, in headless chromium.

    python -m baselines.evaluate.screenshot --task stairs --step 700 --out docs/frames/viewer.png
    python -m baselines.evaluate.screenshot --policy stairs_hard --seed 10000 --step 300
    python -m baselines.evaluate.screenshot --task stairs --policy runs/train/best_model.zip \\
        --vecnormalize runs/train/best_vecnormalize.pkl --seed 10000 --step 700

Records the episode (the zero action, or --policy as `python -m hexapod_gym.view` takes
it; a policy that ships runs on the environment it was trained for, whatever --task
says), serves the viewer on 127.0.0.1, seeks to --step in Debian's chromium (Playwright)
and saves the whole page.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import tyro

from hexapod_gym import HexapodEnv
from hexapod_gym.policies import Policy
from hexapod_gym.view import episode as episodes
from hexapod_gym.view.__main__ import load_policy, serve


@dataclass
class Args:
    """The README's screenshot of the viewer: an episode at one step, in headless chromium."""

    task: str = "stairs"
    policy: str | None = None
    """an SB3 PPO .zip or a shipped policy's name, as python -m hexapod_gym.view takes it
    (default: the zero action)."""
    vecnormalize: str | None = None
    """its VecNormalize statistics."""
    seed: int = 0
    step: int = 700
    """the step the page shows."""
    out: Path = Path("docs/frames/viewer.png")
    """the PNG to write."""


def main(args: Args) -> None:
    chromium = shutil.which("chromium")
    if chromium is None:
        raise SystemExit("no chromium: apt-get install chromium")
    from playwright.sync_api import sync_playwright  # the test extra's; chromium drives it

    policy = (
        None if args.policy is None else load_policy(args.policy, vecnormalize=args.vecnormalize)
    )
    # A shipped policy's observation has its training's layout (policy.make_env()).
    env = policy.make_env() if isinstance(policy, Policy) else HexapodEnv(args.task)
    description = "zero action (the paper's gait)" if policy is None else f"policy {args.policy}"
    recorded = episodes.record(env, policy, seed=args.seed, description=description)
    env.close()
    server = serve(recorded)
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1330, "height": 1180})
        page.goto(server.url)
        page.wait_for_function(
            "() => window.Bokeh && Bokeh.documents.length > 0"
            " && Bokeh.documents[0].get_model_by_name('frame')",
            timeout=120_000,
        )
        step = min(args.step, recorded.steps)
        page.evaluate(f"() => {{ Bokeh.documents[0].get_model_by_name('seek').value = {step}; }}")
        page.wait_for_function(
            f"() => Bokeh.documents[0].get_model_by_name('frame').data.step[0] === {step}",
            timeout=120_000,
        )
        page.wait_for_timeout(1500)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(args.out), full_page=True)
        browser.close()
    server.stop()
    task = recorded.meta["task"]
    print(f"{args.out}: {task} seed {args.seed} at step {step} of {recorded.steps}")


if __name__ == "__main__":
    main(tyro.cli(Args))
