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

Usage::

    python baselines/bench_ppo.py                       # straight, 3 repeats of 5 rollouts
    python baselines/bench_ppo.py --task stairs --config configs/train/stairs_hard.toml
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.vec_env import VecEnv, VecMonitor

from hexapod_gym.sb3 import HexapodVecEnv
from train_ppo import Args, config_path, load_config, make_venv, new_model


class NullVecEnv(VecEnv):
    """The spaces of a ``HexapodVecEnv``, no work: zero observations and rewards.

    Every environment's episode ends after ``episode_steps`` steps (truncated,
    with a terminal observation), so PPO's bookkeeping sees what it sees on ours.
    """

    def __init__(self, like: HexapodVecEnv, episode_steps: int) -> None:
        super().__init__(like.num_envs, like.observation_space, like.action_space)
        self.episode_steps = episode_steps
        self.t = 0
        self.obs = np.zeros((like.num_envs, *like.observation_space.shape), dtype=np.float32)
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


def ppo_fps(venv: VecEnv, args: Args, rollouts: int) -> float:
    """PPO's ``time/fps`` over `rollouts` rollouts (and their updates) after a warm-up one."""
    model, _ = new_model(args, VecMonitor(venv))
    per_rollout = args.ppo.n_steps * args.num_envs
    model.learn(per_rollout)
    start = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False)
    return rollouts * per_rollout / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="straight")
    parser.add_argument("--config", type=Path, default=None, help="default configs/train/<task>")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rollouts", type=int, default=5, help="timed rollouts per measurement")
    parser.add_argument("--markdown", type=Path, default=None, help="also write the table here")
    cli = parser.parse_args()
    args = Args(**load_config(config_path(cli.task, cli.config)))
    torch.set_num_threads(args.torch_threads)
    ours = make_venv(args, args.num_envs, seed=0)
    null = NullVecEnv(ours, ours.max_episode_steps)
    fps: dict[str, list[float]] = {"HexapodVecEnv": [], "null VecEnv": []}
    for _ in range(cli.repeats):
        fps["null VecEnv"].append(ppo_fps(null, args, cli.rollouts))
        fps["HexapodVecEnv"].append(ppo_fps(ours, args, cli.rollouts))
        print({k: round(v[-1]) for k, v in fps.items()}, flush=True)
    median = {k: statistics.median(v) for k, v in fps.items()}
    ratio = median["HexapodVecEnv"] / median["null VecEnv"]
    rows = [
        f"PPO on `{args.task}`: {args.num_envs} envs x {args.ppo.n_steps} steps, "
        f"{args.ppo.n_epochs} epochs, batch {args.ppo.batch_size}, net {list(args.ppo.net_arch)}, "
        f"torch threads {args.torch_threads}, rayon threads {args.num_threads}; "
        f"median of {cli.repeats} x {cli.rollouts} rollouts.",
        "",
        "| VecEnv | PPO fps (median) | runs |",
        "|---|---|---|",
        *(
            f"| {k} | {median[k]:.0f} | {', '.join(f'{x:.0f}' for x in v)} |"
            for k, v in fps.items()
        ),
        f"| ratio ours / null | {ratio:.1%} | |",
    ]
    table = "\n".join(rows)
    print(table)
    if cli.markdown is not None:
        cli.markdown.write_text(table + "\n")


if __name__ == "__main__":
    main()
