"""PPO training throughput: RLlib with 2 env runners against SB3, same settings, alternated.

RLlib: ``train_rllib.py``'s algorithm (2 runners x ``--num-envs-per-env-runner``
environments, one rayon thread and one CPU each; the learner in the driver, torch on
one thread) on a local Ray cluster on loopback. SB3: ``train_ppo.py``'s PPO on one
``HexapodVecEnv`` of 16 environments on 2 rayon threads; both on the episodes of
``configs/train/straight.toml`` (its ``[env]`` overrides).
Both collect 4096 env steps per iteration and run 5 epochs of minibatches of 1024 on a
[128, 128] MLP. Each repeat times ``--iterations`` iterations of each (after one warm-up
iteration), updates included: env steps per wall second. RLlib's own timers split its
iteration into sampling (the runners, in parallel) and the learner's update (in the
driver), which is what the scaling arithmetic for N machines needs.

Usage::

    python -m baselines.bench.rllib --repeats 3 --iterations 5 --markdown runs/bench_rllib.md
"""

from __future__ import annotations

import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ray
import torch
import tyro

from baselines.bench.ppo import ppo_timing
from baselines.config import task_defaults
from baselines.train.ppo import make_venv
from baselines.train.rllib import Args as RllibArgs
from baselines.train.rllib import build, nested, start_ray

#: RLlib's timers of one iteration (seconds), under result["timers"].
SAMPLE_TIMER = "env_runner_sampling_timer"
LEARN_TIMER = "learner_update_timer"


@dataclass
class Args:
    """PPO training throughput: RLlib with 2 env runners against SB3, same settings."""

    repeats: int = 3
    iterations: int = 5
    """timed iterations per repeat."""
    num_envs_per_env_runner: int = 8
    markdown: Path | None = None
    """also write the table here."""


def rllib_args(cli: Args) -> RllibArgs:
    """baselines.train.rllib's options for the benchmark's settings."""
    return RllibArgs(
        task="straight",
        num_env_runners=2,
        num_envs_per_env_runner=cli.num_envs_per_env_runner,
        num_threads=1,
        seed=0,
        lr=1e-4,
        train_batch=4096,
        minibatch=1024,
        epochs=5,
        log_std_init=-1.0,
    )


def rllib_timing(algo: Any, iterations: int) -> tuple[float, float, float]:
    """Env steps per second over ``iterations`` iterations, and the median sampling and
    learner seconds per iteration from RLlib's timers."""
    before = nested(algo.train(), ("env_runners", "num_env_steps_sampled_lifetime"))
    start = time.perf_counter()
    samples, learns = [], []
    for _ in range(iterations):
        result = algo.train()
        samples.append(float(nested(result, ("timers", SAMPLE_TIMER)) or float("nan")))
        learns.append(float(nested(result, ("timers", LEARN_TIMER)) or float("nan")))
    steps = nested(result, ("env_runners", "num_env_steps_sampled_lifetime")) - before
    return (
        steps / (time.perf_counter() - start),
        statistics.median(samples),
        statistics.median(learns),
    )


def main(cli: Args) -> None:
    sb3_args, _ = task_defaults("straight", None)
    torch.set_num_threads(1)
    start_ray(None)
    # The same episodes for both: the recipe's [env].
    algo = build(rllib_args(cli), sb3_args.training_env())
    venv = make_venv(sb3_args, sb3_args.num_envs, seed=0)
    fps: dict[str, list[float]] = {"RLlib PPO, 2 runners": [], "SB3 PPO": []}
    sample_s, learn_s = [], []
    for _ in range(cli.repeats):
        rate, sample, learn = rllib_timing(algo, cli.iterations)
        fps["RLlib PPO, 2 runners"].append(rate)
        sample_s.append(sample)
        learn_s.append(learn)
        # 4096 env steps per SB3 rollout too: 16 environments x 256 steps.
        fps["SB3 PPO"].append(ppo_timing(venv, sb3_args, cli.iterations)[0])
        print({k: round(v[-1]) for k, v in fps.items()}, flush=True)
    algo.stop()
    ray.shutdown()
    median = {k: statistics.median(v) for k, v in fps.items()}
    sample, learn = statistics.median(sample_s), statistics.median(learn_s)
    rows = [
        f"Load average at the end: {os.getloadavg()[0]:.1f}. Median of {cli.repeats} repeats x "
        f"{cli.iterations} iterations of 4096 env steps (5 epochs, minibatch 1024, [128, 128]).",
        "",
        "| trainer | env steps / s (median) | runs |",
        "|---|---|---|",
        *(
            f"| {k} | {median[k]:.0f} | {', '.join(f'{x:.0f}' for x in v)} |"
            for k, v in fps.items()
        ),
        f"| RLlib / SB3 | {median['RLlib PPO, 2 runners'] / median['SB3 PPO']:.2f} | |",
        "",
        f"RLlib's iteration: sampling {sample:.2f} s (2 runners in parallel), learner update "
        f"{learn:.2f} s (driver, 1 torch thread).",
    ]
    table = "\n".join(rows)
    print(table)
    if cli.markdown is not None:
        cli.markdown.parent.mkdir(parents=True, exist_ok=True)
        cli.markdown.write_text(table + "\n")


if __name__ == "__main__":
    main(tyro.cli(Args))
