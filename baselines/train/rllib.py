"""Residual PPO with Ray RLlib: env runners across a Ray cluster, each one native vector env.

Trains on a running cluster (``--address auto``, after ``ray start`` on each machine) or
on a local one started here, with ``hexapod_gym.rllib.ppo_config``: every env runner
steps ``--num-envs-per-env-runner`` environments in Rust on ``--num-threads`` threads.
Writes, under ``runs/<name>/``:

- ``checkpoints/iter_<k>`` every ``--checkpoint-every`` iterations and ``checkpoints/final``
  (RLlib's ``Algorithm.save_to_path``; ``Algorithm.from_checkpoint`` resumes one);
- ``tb/``: TensorBoard scalars per iteration (episode return and length, env steps,
  throughput, the learner's losses);
- ``train.json``: the command, the cluster's nodes and CPUs, wall time, env steps;
- ``evaluate.md``, ``evaluate.json``, ``evaluate.png``: the final policy (its mean
  action, observations through the runners' merged filter) against the analytic gait
  on the held-out seeds, by ``baselines/evaluate/policy.py``'s own code.

Usage::

    python -m baselines.train.rllib --config configs/train/straight.toml --iterations 40
    ray start --head --port=6379                      # on the head machine, then on others:
    ray start --address=<head>:6379                   # with the same hexapod_gym wheel
    python -m baselines.train.rllib --address auto --num-env-runners 8 --num-threads 2

``--config`` takes the task and the ``[env]`` overrides of a training config of
``baselines/train/ppo.py`` (its PPO settings are SB3's and are not read). Ray's usage
statistics and dashboard are off.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import numpy as np
import ray
import torch
import tyro
from ray.rllib.core import (
    COMPONENT_ENV_RUNNER,
    COMPONENT_ENV_TO_MODULE_CONNECTOR,
    COMPONENT_LEARNER,
    COMPONENT_LEARNER_GROUP,
    COMPONENT_RL_MODULE,
    DEFAULT_MODULE_ID,
)
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.rl_module import RLModule
from ray.rllib.utils.filter import MeanStdFilter, RunningStat
from torch.utils.tensorboard import SummaryWriter

from baselines.config import TrainArgs, command_line, load
from baselines.evaluate.policy import Judged, report_against_the_gait
from baselines.rollout import Predictor
from hexapod_gym.rllib import ppo_config

#: Scalars of an iteration's result written to TensorBoard (path in the result -> tag).
SCALARS = {
    ("env_runners", "episode_return_mean"): "rollout/ep_rew_mean",
    ("env_runners", "episode_len_mean"): "rollout/ep_len_mean",
    ("env_runners", "num_env_steps_sampled_lifetime"): "time/env_steps",
    ("env_runners", "num_env_steps_sampled_lifetime_throughput"): "time/env_steps_per_s",
    ("learners", "default_policy", "policy_loss"): "train/policy_loss",
    ("learners", "default_policy", "vf_loss"): "train/value_loss",
    ("learners", "default_policy", "entropy"): "train/entropy",
    ("learners", "default_policy", "mean_kl_loss"): "train/approx_kl",
}


class CheckpointPolicy:
    """An RLlib checkpoint as SB3's ``predict``: the runners' merged observation filter
    (RLlib's own ``MeanStdFilter`` with the saved statistics, not updated), then the
    module's deterministic (mean) action."""

    def __init__(self, checkpoint: Path):
        self.module = RLModule.from_checkpoint(
            checkpoint
            / COMPONENT_LEARNER_GROUP
            / COMPONENT_LEARNER
            / COMPONENT_RL_MODULE
            / DEFAULT_MODULE_ID
        )
        # The env-to-module pipeline's one piece, MeanStdFilter: its state per agent id.
        connector = checkpoint / COMPONENT_ENV_RUNNER / COMPONENT_ENV_TO_MODULE_CONNECTOR
        saved = (connector / "MeanStdFilter" / "state.pkl").read_bytes()
        (state,) = ray.cloudpickle.loads(saved).values()
        self.obs_filter = MeanStdFilter(
            state["shape"], state["de_mean_to_zero"], state["de_std_to_one"], state["clip_by_value"]
        )
        (stats,) = state["running_stats"]
        self.obs_filter.running_stats = RunningStat.from_state(stats)
        self.dist = self.module.get_inference_action_dist_cls()

    def predict(self, observation: Any, deterministic: bool = True) -> tuple[np.ndarray, None]:
        seen = self.obs_filter(np.asarray(observation, dtype=np.float32), update=False)
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.as_tensor(seen).float()})
        action = self.dist.from_logits(out[Columns.ACTION_DIST_INPUTS])
        chosen = action.to_deterministic() if deterministic else action
        sample = cast(torch.Tensor, chosen.sample())
        return sample.numpy().astype(np.float32), None


@dataclass
class Args:
    """Residual PPO with Ray RLlib: env runners across a Ray cluster, each one native vector env."""

    task: str = "straight"
    """a task (hexapod_gym.TASKS) or a .toml task file; --config's task wins."""
    config: Path | None = None
    """a training recipe (configs/train/*.toml): its task and episodes ([env] to train on,
    the judged ones to report); its PPO settings are SB3's and are not read."""
    address: str | None = None
    """a running cluster ('auto'); default: start one here."""
    num_env_runners: int = 2
    """remote env runners."""
    num_envs_per_env_runner: int = 8
    """environments per runner."""
    num_threads: int = 1
    """rayon threads (and CPUs) per runner."""
    iterations: int = 40
    """training iterations."""
    train_batch: int = 4096
    """env steps per iteration."""
    minibatch: int = 1024
    """SGD minibatch."""
    epochs: int = 5
    """SGD epochs per iteration."""
    lr: float = 1e-4
    """learning rate."""
    log_std_init: float = -1.0
    """the policy's initial log std."""
    torch_threads: int = 1
    """the learner's torch threads."""
    seed: int = 0
    """training seed."""
    checkpoint_every: int = 10
    """iterations between checkpoints."""
    episodes: int = 20
    """held-out evaluation episodes."""
    eval_seed: int = 10_000
    """the first held-out seed."""
    duration_s: float | None = None
    """cut every episode to this many seconds (tests)."""
    name: str = "train_rllib"
    """the run's folder under --runs."""
    runs: Path = Path("runs")
    """where run folders go."""


def start_ray(address: str | None) -> None:
    """Joins ``address``, or starts a local cluster on loopback with the dashboard off."""
    if address is not None:
        ray.init(address=address)
        return
    os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # loopback addresses
    ray.init(include_dashboard=False, _node_ip_address="127.0.0.1")


def build(args: Args, overrides: dict[str, Any]) -> Any:
    """The PPO algorithm of `args` on `args.task` with the task keywords `overrides`."""
    config = ppo_config(
        args.task,
        num_env_runners=args.num_env_runners,
        num_envs_per_env_runner=args.num_envs_per_env_runner,
        num_threads=args.num_threads,
        seed=args.seed,
        **overrides,
    ).training(
        lr=args.lr,
        train_batch_size_per_learner=args.train_batch,
        minibatch_size=args.minibatch,
        num_epochs=args.epochs,
        gamma=0.99,
        lambda_=0.95,
        clip_param=0.2,
        vf_clip_param=float("inf"),
        grad_clip=0.5,
    )
    # A state-independent log std, as SB3's and cleanrl's PPO have.
    config = config.rl_module(model_config={"fcnet_hiddens": [128, 128], "free_log_std": True})
    algo = config.build_algo()
    start_with_a_small_std(algo, args.log_std_init)
    return algo


def start_with_a_small_std(algo: Any, log_std: float) -> None:
    """Sets the policy's log std (RLlib starts it at 0, std 1) and sends it to the runners.

    The residual must start small: a std of 1 on the [-1, 1] action would wreck the gait
    it rides on (train_ppo.py's log_std_init, -1.0, is std 0.37).
    """

    def set_log_std(learner: Any) -> None:
        with torch.no_grad():
            learner.module[DEFAULT_MODULE_ID].pi.log_std.fill_(log_std)

    algo.learner_group.foreach_learner(set_log_std)
    algo.env_runner_group.sync_weights(
        from_worker_or_learner_group=algo.learner_group, inference_only=True
    )


def nested(result: dict[str, Any], path: tuple[str, ...]) -> Any:
    for key in path:
        if not isinstance(result, dict) or key not in result:
            return None
        result = result[key]
    return result


def train(args: Args, overrides: dict[str, Any], out: Path) -> tuple[Path, dict[str, Any]]:
    algo = build(args, overrides)
    writer = SummaryWriter(str(out / "tb"))
    start, steps = time.perf_counter(), 0
    for iteration in range(1, args.iterations + 1):
        result = algo.train()
        steps = int(nested(result, ("env_runners", "num_env_steps_sampled_lifetime")) or 0)
        for path, tag in SCALARS.items():
            value = nested(result, path)
            if isinstance(value, int | float | np.number) and np.isfinite(value):
                writer.add_scalar(tag, float(value), steps)
        ret = nested(result, ("env_runners", "episode_return_mean"))
        print(f"iteration {iteration}: {steps} env steps, episode return mean {ret}", flush=True)
        if iteration % args.checkpoint_every == 0:
            algo.save_to_path(str((out / "checkpoints" / f"iter_{iteration}").resolve()))
    wall_s = time.perf_counter() - start
    final = (out / "checkpoints" / "final").resolve()
    algo.save_to_path(str(final))
    algo.stop()
    writer.close()
    return final, {"wall_s": wall_s, "env_steps": steps, "iterations": args.iterations}


def main(args: Args) -> None:
    recipe = TrainArgs(task=args.task) if args.config is None else load(args.config)
    args.task = recipe.task
    duration = {} if args.duration_s is None else {"duration_s": args.duration_s}
    overrides = {**recipe.training_env(), **duration}
    torch.set_num_threads(args.torch_threads)
    out = args.runs / args.name
    out.mkdir(parents=True, exist_ok=True)
    start_ray(args.address)
    nodes = [n for n in ray.nodes() if n["Alive"]]
    final, stats = train(args, overrides, out)
    ray.shutdown()
    record = {
        "command": command_line(),
        "task": args.task,
        "overrides": overrides,
        "nodes": [
            {"address": n["NodeManagerAddress"], "cpus": n["Resources"].get("CPU")} for n in nodes
        ],
        **stats,
        "env_steps_per_s": stats["env_steps"] / stats["wall_s"],
        "checkpoint": str(final),
    }
    (out / "train.json").write_text(json.dumps(record, indent=2))
    print(f"trained: {stats['env_steps']} env steps in {stats['wall_s']:.0f} s; {final}")
    # The judged episodes, the gait beside the policy, as baselines.evaluate.policy does it.
    judged = Judged(args.task, recipe.judged_env(duration), args.eval_seed, args.episodes)
    policies: dict[str, Predictor | None] = {
        "analytic gait": None,
        "residual PPO (RLlib)": CheckpointPolicy(final),
    }
    report_against_the_gait(policies, judged, out)


if __name__ == "__main__":
    main(tyro.cli(Args))
