"""SB3 PPO training throughput on ``HexapodVecEnv`` against a VecEnv that does no work.

The null VecEnv has the same spaces and number of environments and returns
preallocated zeros (episodes end at the task's length, as ours do), so PPO on
it measures the ceiling the learner itself sets: policy inference in the
rollout, GAE, and the gradient epochs. The ratio ours / null is the share of
that ceiling our environment leaves. Both run the same PPO settings, those of
``configs/train/<task>.toml`` (torch threads included), alternated in every
repeat so machine noise hits both alike; the figure is PPO's own ``time/fps``
(env steps per wall second of ``learn``, updates included) over whole
rollouts after one warm-up rollout, median over repeats.

Where the time goes: a clock around the VecEnv's ``step_wait`` splits PPO's
time per env step into the environment's part E and the rest L (inference,
buffers, updates); ours / null = L / (L + E) when L is the same on both. The
same VecEnv stepped alone (no PPO, the policy's initial action spread) shows
whether PPO's loop makes the environment slower than it is by itself.

Usage::

    python -m baselines.bench.ppo                       # straight, 3 repeats of 5 rollouts
    python -m baselines.bench.ppo --task stairs --config configs/train/stairs_hard.toml
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import tyro
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecMonitor

from baselines.config import TrainArgs, task_defaults
from baselines.train.ppo import UpdateThreads, make_venv, new_model
from hexapod_gym.sb3 import HexapodVecEnv


class NullVecEnv(VecEnv):
    """The spaces of a ``HexapodVecEnv``, no work: zero observations and rewards.

    Every environment's episode ends after ``episode_steps`` steps (truncated,
    with a terminal observation), so PPO's bookkeeping sees what it sees on ours.
    """

    def __init__(self, like: HexapodVecEnv, episode_steps: int) -> None:
        super().__init__(like.num_envs, like.observation_space, like.action_space)
        self.episode_steps = episode_steps
        self.t = 0
        self.obs = np.zeros((like.num_envs, like.config.obs_dim), dtype=np.float32)
        self.rewards = np.zeros(like.num_envs, dtype=np.float32)

    def reset(self) -> np.ndarray:
        self.t = 0
        return self.obs

    def step_async(self, actions: np.ndarray) -> None:
        self.t += 1

    def step_wait(self) -> Any:
        done = self.t % self.episode_steps == 0
        dones = np.full(self.num_envs, done)
        end = {"terminal_observation": self.obs[0], "TimeLimit.truncated": True}
        infos = [dict(end) if done else {} for _ in range(self.num_envs)]
        return self.obs, self.rewards, dones, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * self.num_envs

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kw: Any) -> list:
        return [getattr(self, method_name)(*args, **kw)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: Any = None) -> list:
        return [False] * self.num_envs


class StepClock(VecEnvWrapper):
    """Sums the wall time of the wrapped VecEnv's ``step_wait``, where ours steps."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.seconds = 0.0

    def reset(self) -> Any:
        return self.venv.reset()

    def step_wait(self) -> Any:
        start = time.perf_counter()
        result = self.venv.step_wait()
        self.seconds += time.perf_counter() - start
        return result


def ppo_timing(venv: VecEnv, args: TrainArgs, rollouts: int) -> tuple[float, float]:
    """PPO's fps over `rollouts` rollouts (updates included) after a warm-up one,
    and the environment's seconds per env step within them."""
    clock = StepClock(venv)
    model, _ = new_model(args, VecMonitor(clock))
    # torch's threads as in training: torch_threads in the rollout, update_threads in the epochs.
    threads = UpdateThreads(args.torch_threads, args.update_threads or args.torch_threads)
    per_rollout = args.ppo.n_steps * args.num_envs
    model.learn(per_rollout, callback=threads)
    clock.seconds = 0.0
    start = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False, callback=threads)
    steps = rollouts * per_rollout
    return steps / (time.perf_counter() - start), clock.seconds / steps


def step_alone_s(venv: HexapodVecEnv, args: TrainArgs, steps: int) -> float:
    """Seconds per env step of `venv` stepped by itself, with actions spread as the
    policy's at the start (std exp(log_std_init), clipped to the action bounds)."""
    rng = np.random.default_rng(0)
    std = float(np.exp(args.ppo.log_std_init))
    shape = (venv.num_envs, venv.config.action_dim)
    actions = [np.clip(rng.normal(0.0, std, shape), -1, 1).astype(np.float32) for _ in range(64)]
    venv.reset()
    start = time.perf_counter()
    for k in range(steps // venv.num_envs):
        venv.step(actions[k % len(actions)])
    return (time.perf_counter() - start) / (steps // venv.num_envs * venv.num_envs)


@dataclass
class Args:
    """SB3 PPO training throughput on HexapodVecEnv against a VecEnv that does no work."""

    task: str = "straight"
    """a task or a recipe (baselines.config.find_recipe): its PPO settings and [env]."""
    config: Path | None = None
    """a training recipe instead (default: --task's)."""
    repeats: int = 3
    rollouts: int = 5
    """timed rollouts per measurement."""
    markdown: Path | None = None
    """also write the table here."""


def main(cli: Args) -> None:
    args, _ = task_defaults(cli.task, cli.config)
    torch.set_num_threads(args.torch_threads)
    ours = make_venv(args, args.num_envs, seed=0)
    null = NullVecEnv(ours, ours.max_episode_steps)
    fps: dict[str, list[float]] = {"HexapodVecEnv": [], "null VecEnv": []}
    env_s: dict[str, list[float]] = {k: [] for k in fps}
    alone_s: list[float] = []
    per_repeat = cli.rollouts * args.ppo.n_steps * args.num_envs
    for _ in range(cli.repeats):
        for name, venv in (("null VecEnv", null), ("HexapodVecEnv", ours)):
            rate, seconds = ppo_timing(venv, args, cli.rollouts)
            fps[name].append(rate)
            env_s[name].append(seconds)
        alone_s.append(step_alone_s(ours, args, per_repeat // 2))
        print({k: round(v[-1]) for k, v in fps.items()}, flush=True)
    median = {k: statistics.median(v) for k, v in fps.items()}
    ratio = median["HexapodVecEnv"] / median["null VecEnv"]
    us = 1e6
    rows = [
        f"PPO on `{args.task}`: {args.num_envs} envs x {args.ppo.n_steps} steps, "
        f"{args.ppo.n_epochs} epochs, batch {args.ppo.batch_size}, net {list(args.ppo.net_arch)}, "
        f"torch threads {args.torch_threads} ({args.update_threads or args.torch_threads} in "
        f"the updates), rayon threads {args.num_threads}; "
        f"median of {cli.repeats} x {cli.rollouts} rollouts.",
        "",
        "| VecEnv | PPO fps (median) | runs | us per env step | in step_wait (E) | rest (L) |",
        "|---|---|---|---|---|---|",
        *(
            f"| {k} | {median[k]:.0f} | {', '.join(f'{x:.0f}' for x in v)} "
            f"| {us / median[k]:.1f} | {us * statistics.median(env_s[k]):.1f} "
            f"| {us / median[k] - us * statistics.median(env_s[k]):.1f} |"
            for k, v in fps.items()
        ),
        f"| ratio ours / null | {ratio:.1%} | | | | |",
        "",
        f"The same HexapodVecEnv stepped alone (no PPO): "
        f"{us * statistics.median(alone_s):.1f} us per env step "
        f"(runs {', '.join(f'{us * x:.1f}' for x in alone_s)}).",
    ]
    table = "\n".join(rows)
    print(table)
    if cli.markdown is not None:
        cli.markdown.write_text(table + "\n")


if __name__ == "__main__":
    main(tyro.cli(Args))
