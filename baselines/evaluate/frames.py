"""One picture per task for the README: the start pose and a moment mid-walk.

For each task, runs the analytic gait (zero residual) through
:class:`hexapod_gym.HexapodEnv` with ``render_mode="rgb_array"`` and writes
``docs/frames/<task>.png``: two 640 x 480 frames side by side, the start pose
(left) and a frame mid-walk (right), at the time ``WALK_S`` gives for the task
(12 s on the road, 6 s into the turn, 30 s and 60 s on the stairs).

With ``--video``, it instead picks frames out of a recorded episode (an MP4 of
``baselines/evaluate/policy.py --video``) at the times ``--at`` gives and writes them
side by side to ``--png``: how the figures of a trained policy in docs/RESULTS.md
are made.

Usage::

    python -m baselines.evaluate.frames                 # docs/frames/*.png
    python -m baselines.evaluate.frames --out /tmp/frames --task stairs
    python -m baselines.evaluate.frames --video runs/train_stairs/residual_PPO.mp4 \\
        --at 0 2 4 6 --png docs/frames/stairs_v1_policy.png

Needs imageio (the ``video`` extra) to write PNGs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import tyro

import hexapod_gym

#: Seconds into each task's episode of its mid-walk frame: on the road, in the
#: turn, on the stairs, and (course) on the stairs after the straight and the turn.
WALK_S = {"straight": 12.0, "turn": 6.0, "stairs": 30.0, "course": 60.0}
#: Pixels of sky-coloured gap between the two frames.
GAP_PX = 8


def frames(task: str, walk_s: float, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """The start frame and the frame after `walk_s` s of the analytic gait."""
    env = hexapod_gym.HexapodEnv(task=task, render_mode="rgb_array", width=width, height=height)
    env.reset(seed=0)
    start = env.render()
    zero = np.zeros(env.config.action_dim, dtype=np.float32)
    for _ in range(round(walk_s / env.dt)):
        _, _, terminated, truncated, _ = env.step(zero)
        if terminated or truncated:
            raise SystemExit(f"{task}: the episode ended before {walk_s} s")
    walk = env.render()
    env.close()
    assert start is not None
    assert walk is not None
    return start, walk


def video_frames(video: Path, at_s: list[float], scale: int) -> np.ndarray:
    """The video's frames at `at_s` seconds, shrunk `scale` times, side by side."""
    reader = imageio.get_reader(video)
    fps = reader.get_meta_data()["fps"]
    picked = [reader.get_data(round(t * fps))[::scale, ::scale] for t in at_s]
    reader.close()
    gap = np.full((picked[0].shape[0], GAP_PX, 3), 255, dtype=np.uint8)
    row = [part for frame in picked for part in (frame, gap)][:-1]
    return np.concatenate(row, axis=1)


@dataclass
class Args:
    """One picture per task for the README: the start pose and a moment mid-walk."""

    out: Path = Path("docs/frames")
    """the output folder."""
    task: str | None = None
    """one task only (hexapod_gym.TASKS)."""
    width: int = 640
    """frame width in pixels."""
    height: int = 480
    """frame height in pixels."""
    video: Path | None = None
    """pick frames out of this MP4 instead."""
    at: tuple[float, ...] = (0.0,)
    """seconds into --video of the frames."""
    scale: int = 2
    """shrink factor of the --video frames."""
    png: Path | None = None
    """where the --video frames go."""


def main(args: Args) -> None:
    if args.task is not None and args.task not in hexapod_gym.TASKS:
        raise SystemExit(f"--task {args.task!r}: not a task ({', '.join(hexapod_gym.TASKS)})")
    if args.video is not None:
        if args.png is None:
            raise SystemExit("--video needs --png")
        imageio.imwrite(
            args.png, video_frames(args.video, list(args.at), args.scale), optimize=True
        )
        print(f"{args.png} ({args.png.stat().st_size // 1024} KB)")
        return
    args.out.mkdir(parents=True, exist_ok=True)
    for task in [args.task] if args.task else hexapod_gym.TASKS:
        start, walk = frames(task, WALK_S[task], args.width, args.height)
        gap = np.full((args.height, GAP_PX, 3), 255, dtype=np.uint8)
        path = args.out / f"{task}.png"
        imageio.imwrite(path, np.concatenate((start, gap, walk), axis=1), optimize=True)
        print(f"{path} ({path.stat().st_size // 1024} KB)")


if __name__ == "__main__":
    main(tyro.cli(Args))
